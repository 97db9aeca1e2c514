// maxce2 — pseudo two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  (1/N) Σ_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce's score taken one hypothetical step later: for each outcome o1 of acting on j, the
// second action j' (any joint, j included) is random, so maxce's scores from there,
// look::second_scores(b, o1.belief) (lib/lookahead.rhai), are averaged. (maxce2_full.rhai takes
// the max instead.) The host tries untried joints first.

import "lookahead" as look;

fn score(ctx, j) {
    let b = ctx.belief;
    let score = 0.0;
    for o1 in b.outcomes(j) {
        score += o1.p * (look::second_scores(b, o1.belief).sum() / b.n);   // mean over j'
    }
    score
}
