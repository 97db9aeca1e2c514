// maxce2 spelled out with `outcomes` (the shipped ../maxce2.rhai uses b.expected_kl inside):
//
//     argmax_j  E_ℓ1  (1/N) Σ_j'  E_ℓ2 KL(b ‖ b'')
//
// The second action j' (any joint, j included) is random, taken in expectation, at the
// configuration the first outcome left.

fn select(ctx) {
    let untried = ctx.untried(); if !untried.is_empty() { return ctx.choose(untried); }   // untried joints first

    let b = ctx.belief;
    let n = ctx.n;
    let scores = [];
    for j in 0..n {
        let score = 0.0;
        for o1 in b.outcomes(j) {
            let second = [];                                   // E_ℓ2 KL(b ‖ b'') for each j'
            for j2 in 0..n {
                let value = 0.0;
                for o2 in o1.belief.outcomes(j2) { value += o2.p * b.kl(o2.belief); }
                second.push(value);
            }
            score += o1.p * (second.sum() / n);                // mean over j'
        }
        scores.push(score);
    }
    ctx.argmax(scores)
}
