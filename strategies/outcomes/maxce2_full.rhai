// maxce2_full spelled out with `outcomes` (the shipped ../maxce2_full.rhai uses b.expected_kl):
//
//     argmax_j  E_ℓ1  max_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce with a max over a second `outcomes` call: the second action is chosen after seeing the
// first outcome.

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
            score += o1.p * second.max();                      // the best second action
        }
        scores.push(score);
    }
    ctx.argmax(scores)
}
