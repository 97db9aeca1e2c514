// minent — minimum expected entropy of the whole belief after the action (docs/model.md §3):
//
//     argmin_j  E_ℓ H[b'(D)]  =  argmin_j  E_ℓ H[b'(D^j)] − H[b(D^j)]
//
// Only D^j changes when j is acted on, so the score is the expected change of joint j's entropy
// (the negative expected information gain about the structure).

fn select(ctx) {
    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }   // untried joints first

    let b = ctx.belief;
    let scores = [];
    for j in 0..ctx.n {
        let score = 0.0;
        for o in b.outcomes(j) { score += o.p * (o.belief.entropy(j) - b.entropy(j)); }
        scores.push(score);
    }
    ctx.argmin(scores)
}
