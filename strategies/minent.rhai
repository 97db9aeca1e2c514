// minent — minimum expected entropy of the whole belief after the action (docs/model.md §3):
//
//     argmin_j  E_ℓ H[b'(D)]  =  argmax_j  H[b(D^j)] − E_ℓ H[b'(D^j)]
//
// Only D^j changes when j is acted on, so the score is the expected information gain about
// D^j: the entropy it is expected to remove. `b.expected_entropy_reduction(j)` computes
//
//     let gain = 0.0;
//     for o in b.outcomes(j) { gain += o.p * (b.entropy(j) - o.belief.entropy(j)); }
//
// in one native call, term for term. The host tries untried joints first.

fn score(ctx, j) {
    ctx.belief.expected_entropy_reduction(j)
}
