// maxce2 — pseudo two-step look-ahead (docs/model.md §3):
//
//     argmax_j  E_ℓ1  (1/N) Σ_j'  E_ℓ2 KL(b ‖ b'')
//
// maxce's score taken one hypothetical step later: for each outcome of acting on j, the second
// action j' (any joint, j included) is random, so maxce's scores from there are averaged
// (maxce2_full.rhai takes the max instead). `b.two_step_kl(j, "mean")` is that expectation in
// one native call; lib/lookahead.rhai writes the same sum out in Rhai (`look::two_step(b, j,
// "mean")`, over `b.outcomes` and `b.expected_kls`) and chooses exactly alike, more slowly.
// The host tries untried joints first.

fn score(ctx, j) {
    ctx.belief.two_step_kl(j, "mean")
}
