// maxce spelled out with `outcomes` (the shipped ../maxce.rhai does the inner sum in one call):
//
//     argmax_j  E_ℓ KL(b ‖ b')
//
// `b.outcomes(j)` are the two hypothetical steps of acting on j (moved, then locked), each with
// its probability `p` and the belief it would leave; `b.kl(b')` is the KL of the whole belief.

fn select(ctx) {
    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }   // untried joints first

    let b = ctx.belief;
    let scores = [];
    for j in 0..ctx.n {
        let score = 0.0;
        for o in b.outcomes(j) { score += o.p * b.kl(o.belief); }
        scores.push(score);
    }
    ctx.argmax(scores)
}
