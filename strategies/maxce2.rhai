// maxce2 — pseudo two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  (1/N) Σ_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce's score taken one hypothetical step later: for each outcome o1 of acting on j, the
// second action j' (any joint, j included) is random, so its score E_ℓ2 KL(b ‖ b'') =
// b.expected_kl(o1.belief, j') is averaged. (maxce2_full.rhai takes the max instead.)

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
            score += o1.p * (second.sum() / n);                                 // mean over j'
        }
        scores.push(score);
    }
    ctx.argmax(scores)
}
