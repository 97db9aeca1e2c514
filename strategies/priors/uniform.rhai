// uniform — π_j(h) = 1/(N+1) for all N+1 hypotheses (docs/model.md §2).
// Weights: index 0 is I (independent), index 1 + k is "joint k locks j".

fn prior(ctx, j) {
    let w = [];
    w.pad(ctx.n + 1, 1.0 / (ctx.n + 1));
    w
}
