// proximity — π_j(I) = 0.7, the rest split in proportion to 1/‖p_j − p_k‖, k ≠ j (docs/model.md §2 extra).

fn prior(ctx, j) {
    let n = ctx.n;
    let w = []; w.pad(n + 1, 0.0);
    w[0] = 0.7;
    let total = 0.0;
    for k in 0..n {
        if k == j { continue; }
        let d = ctx.distance(j, k);
        if d <= 0.0 { throw `joints ${j} and ${k} share a location; give them distinct locations`; }
        w[1 + k] = 1.0 / d;
        total += 1.0 / d;
    }
    if total > 0.0 {
        for k in 1..=n { w[k] *= 0.3 / total; }
    }
    w
}
