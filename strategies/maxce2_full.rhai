// maxce2_full — full two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  max_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce with a max over a second step: for each outcome o1 of acting on j, the second action j'
// is chosen after seeing it, so maxce's score from there, E_ℓ2 KL(b ‖ b'') =
// b.expected_kl(o1.belief, j'), is maximised. (maxce2.rhai averages instead.)

fn select(ctx) {
    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }   // untried joints first

    let b = ctx.belief;
    let n = ctx.n;
    let scores = [];
    for j in 0..n {
        let score = 0.0;
        for o1 in b.outcomes(j) {
            let second = [];
            for j2 in 0..n { second.push(b.expected_kl(o1.belief, j2)); }   // E_ℓ2 KL(b ‖ b'')
            score += o1.p * second.max();                                       // the best j'
        }
        scores.push(score);
    }
    ctx.argmax(scores)
}
