// maxce2_full — full two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  max_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce with a max over a second step: for each outcome o1 of acting on j, the second action j'
// is chosen after seeing it, so maxce's best score from there, the max of
// look::second_scores(b, o1.belief) (lib/lookahead.rhai), is taken. (maxce2.rhai averages
// instead.) The host tries untried joints first.

import "lookahead" as look;

fn score(ctx, j) {
    let b = ctx.belief;
    let score = 0.0;
    for o1 in b.outcomes(j) {
        score += o1.p * look::second_scores(b, o1.belief).max();   // the best j'
    }
    score
}
