// oracle — knows the true mechanism and acts along a shortest sequence that opens the goal
// (SPEC §3): the lower bound for opening. `ctx.oracle_actions()` is the breadth-first search of
// the native oracle: the first actions of every shortest opening sequence from here.

fn select(ctx) {
    let first = ctx.oracle_actions();
    if first.is_empty() { return ctx.choose(ctx.joints); }   // solved (or cannot be): any joint
    ctx.choose(first)
}
