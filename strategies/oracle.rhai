// oracle — a bound, not a strategy: it is given the true mechanism and acts along a shortest
// sequence that opens the goal (docs/model.md §3), the reference line for steps to open.
// `ctx.oracle_actions()` is the breadth-first search of the native oracle: the first actions of
// every shortest opening sequence from here. Only a script that declares itself a bound may
// call it; results label it "bound" and reports do not rank it.

fn bound() { true }

fn select(ctx) {
    let first = ctx.oracle_actions();
    if first.is_empty() { return ctx.choose(ctx.joints); }   // solved (or cannot be): any joint
    ctx.choose(first)
}
