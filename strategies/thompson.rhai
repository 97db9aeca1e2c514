// thompson — posterior sampling for opening (docs/model.md §3 extra): sample a mechanism from the belief
// (a dependency D^j ~ b(D^j) for every joint, and its cells' locking parameters from their Beta
// posteriors), plan a shortest opening sequence under it, take its first action.

fn select(ctx) {
    let mechanism = ctx.belief.sample_mechanism(ctx);
    let plan = ctx.plan_first(mechanism);      // first actions of shortest openings under it
    if plan.is_empty() { return ctx.random_joint(); }   // it cannot be opened (or is open): explore
    ctx.choose(plan)
}
