// infogain — information about the next observation itself (uncertainty sampling, docs/model.md §3 extra):
//
//     argmax_j  H_2(P(ℓ^j = 1 | c))
//
// For near-deterministic locks this is the information gain about the whole model (structure and
// cell parameters). An untried joint predicts 1/2, the most uncertain, so it scores highest on
// its own: the script switches the host's untried-first rule off.

fn untried_first() { false }

fn score(ctx, j) {
    binary_entropy(ctx.belief.predictive(j))
}
