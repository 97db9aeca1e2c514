// plan — the belief-space planner of docs/model.md §3 (*the planner*), written on the planner's
// primitives; the native `plan` with the same parameters makes the same choices (a test compares
// them, engine/tests/plan.rs).
//
// Expectimax to `horizon` actions over the belief's hypothetical steps. A path is worth
//
//     KL(b0 ‖ b_leaf) − weight · (actions while the goal is unopened + mean distance at the leaf)
//
// where the mean distance is the relaxed opening distance of `samples` mechanisms drawn from the
// leaf's belief (a mechanism under which the goal never opens charged `unreachable · N`). While
// the goal is unopened the planner plans on its own planning belief (the readings under its own
// prior and Beta prior: `trust`, `stuck`, `locality`, `optimism`) and weighs outcomes with
// deterministic cells (`b.planned_locked(j)`); once every goal has been open it only learns, on
// the trial's belief, `learning_horizon` actions deep. The script has no node budget: its
// horizon is its tree's (the native planner's too at N ≤ 6 with its default budget).
//   lockbox run --lockbox lockboxes/robot.toml --strategy strategies/plan.rhai --param weight=3

fn params() {
    #{ horizon: 2, learning_horizon: 3, weight: 5.0, samples: 16, unreachable: 1.0, trust: 0.0,
       locality: 3.0, stuck: 0.1, optimism: 0.8 }
}

fn select(ctx) {
    let p = ctx.params;
    let opened = ctx.ever_open;
    let b = ctx.belief;
    let samples = ();
    if !ctx.solved(opened) && p.weight > 0.0 {
        if p.trust != 1.0 || p.locality > 0.0 || p.stuck != 1.0 || p.optimism != 0.0 {
            b = ctx.planning_belief(p);
        }
        samples = ctx.plan_samples(p.samples);
    }
    let horizon = if ctx.solved(opened) { p.learning_horizon } else { p.horizon };
    let scores = [];
    for j in 0..b.n { scores.push(value(ctx, p, samples, b, b, opened, j, horizon)); }
    ctx.argmax(scores)
}

// Q(j): the expected worth of acting on j from belief b (with the joints in `opened` ever open),
// then acting best for the d − 1 actions left.
fn value(ctx, p, samples, b0, b, opened, j, d) {
    let towards_goal = !ctx.solved(opened) && p.weight > 0.0;
    let cost = if ctx.solved(opened) { 0.0 } else { p.weight };
    let locked = if towards_goal { b.planned_locked(j) } else { () };
    let total = 0.0;
    for o in b.outcomes(j) {
        let weight = if towards_goal { if o.locked { locked } else { 1.0 - locked } } else { o.p };
        if weight <= 0.0 { continue; }
        let after = opened | o.config;
        let rest = if d <= 1 {
            b0.kl(o.belief) + leaf(ctx, p, samples, o.belief, after)
        } else {
            let best = [];
            for k in 0..b.n { best.push(value(ctx, p, samples, b0, o.belief, after, k, d - 1)); }
            best.max()
        };
        total += weight * (rest - cost);
    }
    total
}

// Beyond the horizon: −weight times the samples' mean relaxed distance (0 once solved).
fn leaf(ctx, p, samples, b, opened) {
    if ctx.solved(opened) || p.weight == 0.0 { return 0.0; }
    -p.weight * samples.mean_distance(b, opened, p.unreachable)
}
