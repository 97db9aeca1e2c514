// minent_joint — the literal per-joint reading of the study's entropy formula (docs/model.md §3 extra):
//
//     argmin_j  E_ℓ H[b'(D^j)]
//
// It compares different joints' entropies, so it prefers joints it is already sure about; compare
// it with minent.rhai, which subtracts H[b(D^j)] and so scores what the action would teach.

fn select(ctx) {
    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }   // untried joints first

    let b = ctx.belief;
    let scores = [];
    for j in 0..ctx.n {
        let score = 0.0;
        for o in b.outcomes(j) { score += o.p * o.belief.entropy(j); }
        scores.push(score);
    }
    ctx.argmin(scores)
}
