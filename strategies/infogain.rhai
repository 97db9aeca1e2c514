// infogain — information about the next observation itself (uncertainty sampling, docs/model.md §3 extra):
//
//     argmax_j  H_2(P(ℓ^j = 1 | c))
//
// For near-deterministic locks this is the information gain about the whole model (structure and
// cell parameters). An untried joint predicts 1/2, the most uncertain, so it needs no extra rule.

fn select(ctx) {
    let b = ctx.belief;
    let scores = [];
    for j in 0..ctx.n { scores.push(binary_entropy(b.predictive(j))); }
    ctx.argmax(scores)
}
