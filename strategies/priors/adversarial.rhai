// adversarial — π_j(I) = 0.7; π_j(k) = 0.3/(N−1) for each k ≠ j; π_j(j) = 0 (docs/model.md §2).
// It wrongly says joints are probably independent.

fn prior(ctx, j) {
    let n = ctx.n;
    let w = []; w.pad(n + 1, 0.0);
    w[0] = 0.7;
    if n > 1 {
        for k in 0..n { if k != j { w[1 + k] = 0.3 / (n - 1); } }
    }
    w
}
