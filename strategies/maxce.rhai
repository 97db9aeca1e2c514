// maxce — maximum expected cross entropy between the belief now and after (docs/model.md §3):
//
//     argmax_j  E_ℓ KL(b ‖ b')
//
// `b.expected_kl(j)` is that expectation over the two hypothetical steps of acting on j:
// Σ_o o.p * b.kl(o.belief) over b.outcomes(j), computed in one native call (outcomes/maxce.rhai
// spells the sum out; both choose exactly alike, the one-call form is about twice as fast).
// The host tries untried joints first, scores every joint with `score` and takes the best.

fn score(ctx, j) {
    ctx.belief.expected_kl(j)
}
