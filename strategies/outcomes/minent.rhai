// minent spelled out with `outcomes` (the shipped ../minent.rhai is a score computed in one call
// by b.expected_entropy_reduction(j)):
//
//     argmax_j  H[b(D^j)] − E_ℓ H[b'(D^j)]
//
// the expected information gain about D^j, the entropy the action is expected to remove.

fn select(ctx) {
    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }   // untried joints first

    let b = ctx.belief;
    let scores = [];
    for j in 0..ctx.n {
        let gain = 0.0;
        for o in b.outcomes(j) { gain += o.p * (b.entropy(j) - o.belief.entropy(j)); }
        scores.push(gain);
    }
    ctx.argmax(scores)
}
