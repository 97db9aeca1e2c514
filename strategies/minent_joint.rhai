// minent_joint — the literal per-joint reading of the study's entropy formula (docs/model.md §3 extra):
//
//     argmin_j  E_ℓ H[b'(D^j)]   (the score is its negative, so the host's argmax is that argmin)
//
// It compares different joints' entropies, so it prefers joints it is already sure about; compare
// it with minent.rhai, which subtracts from H[b(D^j)] and so scores what the action would teach.

fn score(ctx, j) {
    let expected = 0.0;
    for o in ctx.belief.outcomes(j) { expected += o.p * o.belief.entropy(j); }
    -expected
}
