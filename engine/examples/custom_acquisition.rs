//! A custom acquisition function written in Rust, deciding through the engine's one decision rule.
//!
//! `Travelling` scores each joint by what acting on it is expected to teach — maxce's
//! `E_ℓ KL(b ‖ b')` over the two outcomes (docs/model.md §3) — divided by `1 + per_unit · d`,
//! `d` the distance from the joint acted on last: a robot arm that pays for travel. It only
//! scores; the decision rule built from the belief model puts untried joints first, applies the
//! model's tie rule, and the trial's generator breaks ties, as for every native strategy.
//!
//! The program checks itself: with `per_unit = 0` the acquisition is maxce's, so the trial
//! must choose the joints native `maxce` chooses and measure the same metrics, bit for bit;
//! then it compares how far the arm travels with and without the travel cost.

use lockbox::experiment::{run, run_custom, spec::LockboxSpec, TrialRecord, TrialSpec, Watch};
use lockbox::layout::Layout;
use lockbox::resolve;
use lockbox::rng::TrialRng;
use lockbox::strategy::UntriedScores;
use lockbox::strategy::{choose_uniform, DecisionContext, DecisionRule, Strategy, StrategyError};

/// Expected information per unit of travel.
struct Travelling {
    /// How much one unit of distance (the layout's, between joint locations) discounts a score.
    per_unit: f64,
}

impl Strategy for Travelling {
    fn name(&self) -> &str {
        "travelling"
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        rng: &mut TrialRng,
        scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        // An untried joint's expected divergence is 0, as maxce's: the model says what then.
        let rule = DecisionRule::new(ctx.belief.model(), UntriedScores::InfiniteWhenUninformative);
        if let Some(untried) = rule.before_scoring(ctx.belief) {
            return Ok(choose_uniform(&untried, rng));
        }
        let last = ctx.history.last().map(|step| step.joint);
        scores.clear();
        scores.extend((0..ctx.n_joints()).map(|j| {
            let gain = ctx.belief.expected_kl(ctx.belief, j, &ctx.config);
            let travel = last.map_or(0.0, |k| ctx.distance(k, j));
            gain / (1.0 + self.per_unit * travel)
        }));
        rule.adjust(scores);
        Ok(rule.choose(scores, rng))
    }
}

/// The distance the arm covers from joint to joint over the trial.
fn travel(layout: &Layout, record: &TrialRecord) -> f64 {
    let description = layout.box_description();
    let joints: Vec<usize> = record.rows.iter().filter_map(|row| row.joint).collect();
    joints
        .windows(2)
        .map(|w| description.distance(w[0], w[1]))
        .sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
    let layout = Layout::load(std::path::Path::new(path))?;
    let truth = layout.truth();
    let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, Some(path)), "maxce");
    spec.seeds.sim = 3;
    spec.seeds.strategy = 3;

    let trial = |strategy: &mut dyn Strategy| -> Result<TrialRecord, Box<dyn std::error::Error>> {
        let mut robot = spec.sim_robot(&layout)?;
        let mut prior = resolve::prior(&spec.belief.prior.spec)?;
        Ok(run_custom(
            &spec,
            &mut robot,
            Some(&truth),
            prior.as_mut(),
            strategy,
            Watch::default(),
        )?)
    };
    let native = run(
        &spec,
        &mut spec.sim_robot(&layout)?,
        Some(&truth),
        Watch::default(),
    )?;
    let by_hand = trial(&mut Travelling { per_unit: 0.0 })?;
    let joints = |r: &TrialRecord| {
        r.rows
            .iter()
            .filter_map(|row| row.joint)
            .collect::<Vec<_>>()
    };
    if joints(&native) != joints(&by_hand) {
        return Err(format!(
            "maxce by hand chose {:?}, native maxce {:?}",
            joints(&by_hand),
            joints(&native)
        )
        .into());
    }
    let metrics = |r: &TrialRecord| r.rows.iter().map(|row| row.metrics).collect::<Vec<_>>();
    if metrics(&native) != metrics(&by_hand) {
        return Err("maxce by hand chose alike but measured other metrics".into());
    }
    println!("maxce by hand = native maxce over {} steps", spec.steps);

    println!("policy\tper_unit\ttravel\tfinal kl_truth\tsteps to open");
    for per_unit in [0.0, 1.0, 10.0] {
        let record = trial(&mut Travelling { per_unit })?;
        let last = record.rows.last().expect("t = 0 is always a row").metrics;
        println!(
            "travelling\t{per_unit}\t{:.3}\t{:.4}\t{:?}",
            travel(&layout, &record),
            last.kl_truth.unwrap_or(f64::NAN),
            record.steps_to_open
        );
    }
    Ok(())
}
