// compare_priors — one strategy under each shipped prior: success rate, median steps to open
// and mean final KL from the truth, over seeded trials (`run_trial` runs each in the engine).
//
//     lockbox script scripts/compare_priors.rhai [LAYOUT] [STRATEGY] [TRIALS] [STEPS]
//
// Defaults: lockboxes/robot.toml, strategies/maxce.rhai, 10 trials, 30 steps. Trial k uses
// seed k for the robot and the strategy, so every prior meets the same robots.

let layout_path = if ARGS.len() > 0 { ARGS[0] } else { "lockboxes/robot.toml" };
let strategy = if ARGS.len() > 1 { ARGS[1] } else { "strategies/maxce.rhai" };
let trials = if ARGS.len() > 2 { parse_int(ARGS[2]) } else { 10 };
let steps = if ARGS.len() > 3 { parse_int(ARGS[3]) } else { 30 };
let priors = ["strategies/priors/uniform.rhai", "strategies/priors/adversarial.rhai", "strategies/priors/proximity.rhai"];

// The median steps to open of `trials` trials, `opened_at` (sorted) holding the solved ones:
// unsolved trials count as +∞, as in the report, so "-" when half or more did not open.
fn median(opened_at, trials) {
    let hi = trials / 2;
    let lo = if trials % 2 == 1 { hi } else { hi - 1 };
    if hi >= opened_at.len() { return "-"; }
    fixed((opened_at[lo] + opened_at[hi]) / 2.0, 1)
}

let layout = load_layout(layout_path);
print(`${layout.name}: strategy ${strategy}, ${trials} trials of ${steps} steps`);
print("prior         solved  median steps to open  mean final kl_truth   (median: unsolved = ∞)");
for prior in priors {
    let solved = 0;
    let opened_at = [];
    let kl = 0.0;
    for k in 0..trials {
        let trial = run_trial(layout, strategy, prior, steps, k);
        if trial.solved { solved += 1; opened_at.push(trial.steps_to_open); }
        kl += trial.last.kl_truth;
    }
    opened_at.sort();
    let median_steps = median(opened_at, trials);
    let name = prior.split("/")[-1].split(".")[0];
    print(name.padded(14) + `${solved}/${trials}`.padded(8) + median_steps.padded(22) + fixed(kl / trials, 4));
}
