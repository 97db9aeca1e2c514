// maxce2_full — full two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  max_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce with a max over a second step: for each outcome of acting on j, the second action j' is
// chosen after seeing it, so maxce's best score from there is taken (lib/lookahead.rhai;
// maxce2.rhai averages instead). The host tries untried joints first.

import "lookahead" as look;

fn score(ctx, j) {
    look::two_step(ctx.belief, j, "max")
}
