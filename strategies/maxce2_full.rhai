// maxce2_full — full two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  max_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce with a max over a second step: for each outcome of acting on j, the second action j' is
// chosen after seeing it, so maxce's best score from there is taken (maxce2.rhai averages
// instead). `b.two_step_kl(j, "max")` is that expectation in one native call; lib/lookahead.rhai
// writes the same sum out in Rhai (`look::two_step(b, j, "max")`) and chooses exactly alike. The
// host tries untried joints first.

fn score(ctx, j) {
    ctx.belief.two_step_kl(j, "max")
}
