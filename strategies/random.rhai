// random — uniform over joints (SPEC §3).

fn select(ctx) {
    ctx.random_joint()
}
