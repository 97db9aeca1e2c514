//! Engine benchmarks: one belief update at N = 12, one decision of `maxce` and `maxce2_full` on
//! the robot lockbox and on serial chains of 6, 16 and 64 joints (to see how a decision grows
//! with N), one decision of the planner `plan` at N = 6, 16 and 64, a whole 30-step trial, the quick sweep, and decisions and a trial under the study's
//! belief model (which scores from the definitions).
//!
//! Run with `cargo bench -p lockbox-benches --bench engine`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use lockbox::belief::prior::Uniform;
use lockbox::belief::{Belief, BeliefModel, BetaPrior, HypothesisSpace, PriorContext};
use lockbox::config::Config;
use lockbox::experiment::spec::{LockboxSpec, ModelSpec};
use lockbox::experiment::{run, run_sweep, RunOptions, Sweep, TrialSeeds, TrialSpec, Watch};
use lockbox::history::Step;
use lockbox::layout::Layout;
use lockbox::location::Location;
use lockbox::rng::{rng_from_seed, TrialRng};
use lockbox::robot::{BoxDescription, JointInfo, JointKind, Limit};
use lockbox::sim::SimRobot;
use lockbox::strategy::{self, DecisionContext, Plan, PlanParams, Strategy};
use rand::seq::SliceRandom;
use rand::Rng;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A uniform belief over `n` joints after `observations` random observations.
fn belief_after(n: usize, observations: usize, seed: u64) -> Belief {
    belief_with_parents(n, 1, observations, seed)
}

/// A uniform belief over parent sets of up to `parents` of `n` joints after `observations`
/// random observations.
fn belief_with_parents(n: usize, parents: usize, observations: usize, seed: u64) -> Belief {
    let joints = (0..n)
        .map(|i| JointInfo {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            location: Location::planar(i as f64, 0.0),
            limits: (0.0, 90.0),
            open: Limit::Hi,
        })
        .collect();
    let ctx = PriorContext::new(BoxDescription {
        joints,
        goals: vec![n - 1],
    })
    .with_parents(parents);
    let mut b = Belief::new(
        Arc::new(HypothesisSpace::with_parents(n, parents)),
        BetaPrior::default(),
        &mut Uniform,
        &ctx,
    )
    .unwrap();
    let mut rng = rng_from_seed(seed);
    for _ in 0..observations {
        b.observe(
            rng.gen_range(0..n),
            &Config::from_word(rng.gen_range(0..1u64 << n)),
            rng.gen_bool(0.5),
        );
    }
    b
}

fn belief_update(c: &mut Criterion) {
    let b = belief_after(12, 60, 1);
    let space = b.space().clone();
    let beta = *b.beta();
    let mut joint = b.joint(5).clone();
    c.bench_function("belief update, one observation, N = 12", |bench| {
        bench.iter(|| {
            joint.observe(
                &space,
                &beta,
                black_box(&Config::from_word(0b1010_0110_0101)),
                black_box(true),
            )
        })
    });
    c.bench_function("hypothetical step (Belief::outcomes), N = 12", |bench| {
        bench.iter(|| black_box(b.outcomes(black_box(5), &Config::from_word(0b1010_0110_0101))))
    });
}

/// The multi-parent belief with pairs (K = 2; 1 + N + C(N, 2) hypotheses per joint): an update
/// and a decision of `maxce` and `maxce2_full`, every joint tried.
fn parent_pairs(c: &mut Criterion) {
    for n in [6, 12] {
        let b = belief_with_parents(n, 2, 5 * n, 4);
        assert!(strategy::untried(&b).is_empty(), "every joint tried");
        let config = Config::from_word(0b1010_0110_0101 & ((1 << n) - 1));
        let (space, beta) = (b.space().clone(), *b.beta());
        let mut joint = b.joint(n / 2).clone();
        c.bench_function(&format!("belief update, K = 2, N = {n}"), |bench| {
            bench.iter(|| joint.observe(&space, &beta, black_box(&config), black_box(true)))
        });
        let description = BoxDescription {
            joints: (0..n)
                .map(|i| JointInfo {
                    name: format!("j{i}"),
                    kind: JointKind::Revolute,
                    location: Location::planar(i as f64, 0.0),
                    limits: (0.0, 90.0),
                    open: Limit::Hi,
                })
                .collect(),
            goals: vec![n - 1],
        };
        for name in ["maxce", "maxce2_full"] {
            let label = format!("decision {name}, K = 2, N = {n}");
            time_decision(
                c,
                &label,
                name,
                &b,
                &config,
                5 * n,
                &description,
                rng_from_seed(3),
            );
        }
    }
}

fn decisions(c: &mut Criterion) {
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    // A belief after a typical opening: every joint tried at least once.
    let b = belief_after(layout.n_joints(), 12, 2);
    let description = layout.box_description();
    for name in ["maxce", "maxce2", "maxce2_full"] {
        let label = format!("decision {name}, robot.toml (N = 5)");
        let config = Config::from_word(0b00011);
        time_decision(
            c,
            &label,
            name,
            &b,
            &config,
            12,
            &description,
            rng_from_seed(3),
        );
    }
}

/// A serial chain of `n` joints on a line, all closed: joint i is locked while joint i−1 is
/// closed (the reference serial boxes, at any size).
fn serial(n: usize) -> Layout {
    let mut text = format!("name = \"serial-{n}\"\ngoals = [\"j{}\"]\n", n - 1);
    for i in 0..n {
        text += &format!(
            "[[joint]]\nname = \"j{i}\"\nkind = \"revolute\"\nlocation = [{i}, 0]\nrange = [0, 90]\n"
        );
    }
    for i in 1..n {
        text += &format!(
            "[[rule]]\nlocker = \"j{}\"\ntarget = \"j{i}\"\ninterval = [0, 45]\n",
            i - 1
        );
    }
    Layout::parse(&text, "serial.toml").unwrap()
}

/// The belief and configuration of a serial chain after a history that does not depend on any
/// strategy (so every version of the code is timed on the same state): every joint once in a
/// seeded random order, then the first half of the chain opened in order, then `n / 4` random
/// joints. Every joint has been tried, and the opened ones have been seen at two configurations.
fn serial_state(layout: &Layout) -> (Belief, Config) {
    let (belief, config, _) = serial_history(layout);
    (belief, config)
}

/// [`serial_state`] with the history behind it (what the planner replays into its planning
/// belief).
fn serial_history(layout: &Layout) -> (Belief, Config, Vec<Step>) {
    let n = layout.n_joints();
    let ctx = PriorContext::new(layout.box_description());
    let mut belief = Belief::new(
        Arc::new(HypothesisSpace::one_to_one(n)),
        BetaPrior::default(),
        &mut Uniform,
        &ctx,
    )
    .unwrap();
    let mut robot = SimRobot::new(layout, rng_from_seed(1));
    let mut rng = rng_from_seed(2);
    let mut actions: Vec<usize> = (0..n).collect();
    actions.shuffle(&mut rng);
    actions.extend(0..n / 2);
    actions.extend((0..n / 4).map(|_| rng.gen_range(0..n)));
    let history = lockbox_benches::act(&mut robot, &mut belief, actions);
    assert!(strategy::untried(&belief).is_empty(), "every joint tried");
    (belief, robot.config(), history)
}

/// One decision of `maxce` and `maxce2_full` on serial chains: the growth with N.
fn serial_decisions(c: &mut Criterion) {
    for n in [6, 16, 64, 200] {
        let layout = serial(n);
        let (b, config) = serial_state(&layout);
        let description = layout.box_description();
        for name in ["maxce", "maxce2_full"] {
            let label = format!("decision {name}, serial chain (N = {n})");
            time_decision(
                c,
                &label,
                name,
                &b,
                &config,
                2 * n,
                &description,
                rng_from_seed(3),
            );
        }
    }
}

/// One decision of the planner `plan` on serial chains of 6, 16 and 64 joints, goal unopened
/// (its planning belief replayed from the history at every decision), at its defaults (horizon 2
/// within a budget of 4000 nodes: depth 2 at N = 6 and 16, 1 at N = 64) and at horizon 3 (depth
/// 3 at N = 6).
fn plan_decisions(c: &mut Criterion) {
    for n in [6, 16, 64] {
        let layout = serial(n);
        let (belief, config, history) = serial_history(&layout);
        let description = layout.box_description();
        for horizon in [2, 3] {
            let mut plan = Plan::new(PlanParams {
                horizon,
                ..PlanParams::default()
            });
            let mut rng = rng_from_seed(3);
            let mut scores = Vec::new();
            let label = format!("decision plan (horizon {horizon}), serial chain (N = {n})");
            c.bench_function(&label, |bench| {
                bench.iter(|| {
                    let ctx = DecisionContext {
                        belief: &belief,
                        config: config.clone(),
                        step: history.len(),
                        history: &history,
                        description: &description,
                    };
                    black_box(plan.select(&ctx, &mut rng, &mut scores).unwrap())
                })
            });
        }
    }
}

/// Times one decision of the native strategy `name` on `belief` at `config` (every joint tried,
/// so the strategy scores rather than picks an untried joint), with its own generator `rng`.
#[allow(clippy::too_many_arguments)]
fn time_decision(
    c: &mut Criterion,
    label: &str,
    name: &str,
    belief: &Belief,
    config: &Config,
    step: usize,
    description: &BoxDescription,
    mut rng: TrialRng,
) {
    let mut s = strategy::native(name).unwrap();
    let mut scores = Vec::new();
    c.bench_function(label, |bench| {
        bench.iter(|| {
            let ctx = DecisionContext {
                belief,
                config: config.clone(),
                step,
                history: &[],
                description,
            };
            black_box(s.select(&ctx, &mut rng, &mut scores).unwrap())
        })
    });
}

/// The 30-step trial of `strategy` timed on a layout: seeds 1 (robot) and 2 (strategy).
fn thirty_steps(layout: &Layout, strategy: &str) -> TrialSpec {
    let mut spec = TrialSpec::new(LockboxSpec::of_layout(layout, None), strategy);
    spec.steps = 30;
    spec.seeds = TrialSeeds {
        sim: 1,
        strategy: 2,
    };
    spec
}

fn whole_trial(c: &mut Criterion) {
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    let truth = layout.truth();
    for name in ["maxce", "maxce2_full"] {
        c.bench_function(&format!("30-step trial {name}, robot.toml"), |bench| {
            let spec = thirty_steps(&layout, name);
            bench.iter(|| {
                let mut robot = spec.sim_robot(&layout).unwrap();
                black_box(run(&spec, &mut robot, Some(&truth), Watch::default()).unwrap())
            })
        });
    }
}

fn quick_sweep(c: &mut Criterion) {
    let sweep = Sweep::load(&repo().join("scripts/quick.toml")).unwrap();
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    for threads in [1, 2] {
        group.bench_function(format!("quick.toml, {threads} thread(s)"), |bench| {
            bench.iter_batched(
                || tempfile::tempdir().unwrap(),
                |dir| {
                    let options = RunOptions {
                        out_dir: dir.path().join("out"),
                        threads,
                        shard: None,
                        trace: false,
                        trace_belief: false,
                    };
                    black_box(run_sweep(&sweep, &options, &|_| {}).unwrap());
                    dir
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

/// Under the study's belief model (docs/reproducing-the-study.md), which scores from the
/// definitions rather than the closed forms: a decision and a whole trial, robot.toml.
fn study_model(c: &mut Criterion) {
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    let truth = layout.truth();
    let description = layout.box_description();
    let mut b = Belief::new_with_model(
        Arc::new(HypothesisSpace::one_to_one(layout.n_joints())),
        BetaPrior::default(),
        &mut Uniform,
        &PriorContext::new(description.clone()),
        BeliefModel::STUDY,
    )
    .unwrap();
    let mut rng = rng_from_seed(2);
    for _ in 0..12 {
        let n = layout.n_joints();
        b.observe(
            rng.gen_range(0..n),
            &Config::from_word(rng.gen_range(0..1u64 << n)),
            rng.gen_bool(0.5),
        );
    }
    for name in ["minent", "maxce", "maxce2"] {
        let label = format!("decision {name}, study model, robot.toml (N = 5)");
        let config = Config::from_word(0b00011);
        time_decision(c, &label, name, &b, &config, 12, &description, rng.clone());
    }
    c.bench_function("30-step trial maxce2, study model, robot.toml", |bench| {
        let mut spec = thirty_steps(&layout, "maxce2");
        spec.belief.model = ModelSpec::labelled(&BeliefModel::STUDY, None);
        bench.iter(|| {
            let mut robot = spec.sim_robot(&layout).unwrap();
            black_box(run(&spec, &mut robot, Some(&truth), Watch::default()).unwrap())
        })
    });
}

criterion_group!(
    benches,
    belief_update,
    parent_pairs,
    decisions,
    serial_decisions,
    plan_decisions,
    whole_trial,
    quick_sweep,
    study_model
);
criterion_main!(benches);
