// maxce2 — pseudo two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  (1/N) Σ_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce's score taken one hypothetical step later: for each outcome of acting on j, the second
// action j' (any joint, j included) is random, so maxce's scores from there are averaged
// (lib/lookahead.rhai; maxce2_full.rhai takes the max instead). The host tries untried joints
// first.

import "lookahead" as look;

fn score(ctx, j) {
    look::two_step(ctx.belief, j, "mean")
}
