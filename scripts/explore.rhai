// explore — one trial on a lockbox, printed step by step, by a loop this script runs itself
// with the robot action API: decide, actuate, observe, measure.
//
//     lockbox script scripts/explore.rhai [LAYOUT] [STRATEGY] [PRIOR] [STEPS] [SEED]
//
// Defaults: lockboxes/serial-4.toml, strategies/maxce.rhai, strategies/priors/uniform.rhai,
// 12 steps, seed 0. The robot and the strategy are seeded as `lockbox run --seed SEED` seeds
// them, so both print the same trial.

let layout_path = if ARGS.len() > 0 { ARGS[0] } else { "lockboxes/serial-4.toml" };
let strategy_spec = if ARGS.len() > 1 { ARGS[1] } else { "strategies/maxce.rhai" };
let prior_spec = if ARGS.len() > 2 { ARGS[2] } else { "strategies/priors/uniform.rhai" };
let steps = if ARGS.len() > 3 { parse_int(ARGS[3]) } else { 12 };
let seed = if ARGS.len() > 4 { parse_int(ARGS[4]) } else { 0 };

let layout = load_layout(layout_path);
let robot = sim_robot(layout, seed);                    // the simulated box, seeded
let strategy = new_strategy(strategy_spec, layout, seed);   // with its own seeded generator
let belief = new_belief(layout, prior_spec, 0.1);       // α = β = 0.1, at the start configuration
let history = [];
let ever_open = robot.config;
let opened_at = ();

print(`${layout.name}: ${layout.n} joints, strategy ${strategy.name}, prior ${prior_spec}, seed ${seed}; start ${robot.config}`);
print("step  joint             observed  config    kl_truth  entropy  not_opened");
for t in 0..steps {
    let j = strategy.select(belief, history);
    let obs = robot.actuate(j);
    belief.observe(obs);                                // adds what was perceived, moves to obs.config_after
    history.push(obs);
    ever_open = ever_open | obs.config_after;
    let m = metrics(belief, layout, obs.config_after, ever_open);
    let seen = if obs.locked == () { "failed" } else if obs.locked { "locked" } else { "free" };
    let joint = `${j} ${layout.names[j]}`;
    print(`${t + 1}`.padded(6) + joint.padded(18) + seen.padded(10) + `${obs.config_after}`.padded(10)
          + fixed(m.kl_truth, 4).padded(10) + fixed(m.entropy, 4).padded(9) + `${m.not_opened}`);
    if opened_at == () && layout.goals.all(|g| ever_open[g] == 1) { opened_at = t + 1; }
}
let joints = history.map(|o| o.joint);
print(`joints: ${joints}`);
print(if opened_at == () { "not opened" } else { `opened at step ${opened_at}` });
