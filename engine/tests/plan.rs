//! The planner never reads the truth: run against a robot that hides its mechanism (no truth
//! given to the trial, the robot not handed over as knowing its locks), it makes the very choices it makes when the
//! trial knows the truth, under the exact and the study model and with two lockers per joint.
//! (An integration test: it drives whole trials through the public API.)

use lockbox::belief::prior::{Adversarial, Uniform};
use lockbox::belief::{BeliefModel, Prior};
use lockbox::experiment::spec::{LockboxSpec, ModelSpec, TrialSpec};
use lockbox::experiment::{run_custom, TrialSeeds, Watch};
use lockbox::layout::Layout;
use lockbox::rng::rng_from_seed;
use lockbox::robot::{JointInfo, Perception, Robot, RobotError};
use lockbox::sim::SimRobot;
use lockbox::strategy::{Plan, PlanParams};

/// A robot whose mechanism is hidden: the simulator behind the seam, with only what a real
/// robot tells (it is no `KnowsTruth`).
struct Hidden(SimRobot);

impl Robot for Hidden {
    fn describe(&self) -> Vec<JointInfo> {
        self.0.describe()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.0.reset(seed)
    }
    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        self.0.actuate(joint)
    }
}

fn layout(file: &str) -> Layout {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../lockboxes")
        .join(file);
    Layout::load(&path).unwrap()
}

#[test]
fn the_planner_decides_alike_with_and_without_the_truth() {
    for (file, parents, model, prior) in [
        ("robot.toml", 1, BeliefModel::EXACT, "uniform"),
        ("serial-5.toml", 1, BeliefModel::EXACT, "adversarial"),
        (
            "robot.toml",
            1,
            BeliefModel::preset("study").unwrap(),
            "uniform",
        ),
        ("zigzag-4.toml", 2, BeliefModel::EXACT, "uniform"),
    ] {
        let layout = layout(file);
        let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "plan");
        spec.steps = 20;
        spec.seeds = TrialSeeds {
            sim: 5,
            strategy: 6,
        };
        spec.belief.parents = parents;
        spec.belief.model = ModelSpec::labelled(&model, None);
        let truth = layout.truth();
        let mut choices = Vec::new();
        for known in [true, false] {
            let mut robot = Hidden(SimRobot::new(&layout, rng_from_seed(spec.seeds.sim)));
            let mut prior: Box<dyn Prior> = match prior {
                "uniform" => Box::new(Uniform),
                _ => Box::new(Adversarial),
            };
            let mut plan = Plan::new(PlanParams::default());
            let watch = Watch {
                trace: true,
                ..Watch::default()
            };
            let record = run_custom(
                &spec,
                &mut robot,
                known.then_some(&truth),
                prior.as_mut(),
                &mut plan,
                watch,
            )
            .unwrap();
            let last = record.rows.last().unwrap();
            assert_eq!(last.metrics.kl_truth.is_some(), known, "{file}");
            choices.push((
                record.rows.iter().map(|r| r.joint).collect::<Vec<_>>(),
                record.decisions,
            ));
        }
        assert_eq!(choices[0], choices[1], "{file}, parents {parents}");
    }
}

/// The script planner `strategies/plan.rhai`, built on the planner's script primitives, and the
/// native `plan` make the same choices with the same scores (to rounding: the script adds the
/// divergence once per leaf where the native planner adds it step by step) on whole trials
/// against a robot that hides its mechanism, under both priors and with one and two lockers per
/// joint — the exact model, where both look ahead with the same steps (under a model whose steps
/// are not the exact ones the script's `b.outcomes` follow the model, the native planner the
/// exact closed forms).
#[test]
fn the_script_planner_chooses_as_the_native_one() {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../strategies/plan.rhai")
        .display()
        .to_string();
    // Trials that opened the box, so that both phases (opening, then learning) are compared.
    let (mut trials, mut solved) = (0, 0);
    for (file, prior, parents) in [
        ("serial-4.toml", "uniform", 1),
        ("robot.toml", "adversarial", 1),
        ("zigzag-4.toml", "uniform", 2),
    ] {
        let layout = layout(file);
        for seed in 0..2 {
            trials += 1;
            let mut runs = Vec::new();
            for policy in ["plan", script.as_str()] {
                let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), policy);
                spec.steps = 20;
                spec.seeds = TrialSeeds {
                    sim: seed,
                    strategy: 40 + seed,
                };
                spec.belief.parents = parents;
                spec.belief.prior.spec = prior.to_string();
                let mut robot = Hidden(SimRobot::new(&layout, rng_from_seed(seed)));
                let watch = Watch {
                    trace: true,
                    ..Watch::default()
                };
                let record = lockbox::experiment::run(&spec, &mut robot, None, watch)
                    .unwrap_or_else(|e| panic!("{file}, {policy}: {e}"));
                runs.push(record);
            }
            let joints = |r: &lockbox::experiment::TrialRecord| {
                r.rows.iter().map(|row| row.joint).collect::<Vec<_>>()
            };
            assert_eq!(joints(&runs[0]), joints(&runs[1]), "{file}, seed {seed}");
            solved += runs[0].solved as usize;
            for (t, (a, b)) in runs[0].decisions.iter().zip(&runs[1].decisions).enumerate() {
                for (j, (x, y)) in a.iter().zip(b).enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                        "{file}, seed {seed}, step {t}, joint {j}: native {x}, script {y}"
                    );
                }
            }
        }
    }
    assert!(
        2 * solved >= trials,
        "{solved} of {trials} trials opened the box"
    );
}
