// random — uniform over joints (docs/model.md §3).

fn select(ctx) {
    ctx.random_joint()
}
