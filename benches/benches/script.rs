//! Script vs native: the time of one decision of `minent`, `maxce` and `maxce2_full` at N = 6, in
//! one run: the native strategy, the shipped script (a `fn score`, evaluated by the host as a
//! kernel), the same script through the interpreter, and the `fn select` spelled out with
//! `outcomes` only (strategies/outcomes/). `floor/interpreted` is the interpreter's own minimum
//! for a score decision: `fn score(ctx, j) { 0.0 }` (benches/scripts/constant.rhai) called for
//! every joint.
//!
//! The state is serial-6 after 8 actions (every joint once in a seeded random order, then two
//! random joints), so that no joint is untried and every decision scores all joints. Run with
//! `cargo bench -p lockbox-benches --bench script`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use lockbox::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext};
use lockbox::config::Config;
use lockbox::history::Step;
use lockbox::layout::Layout;
use lockbox::resolve;
use lockbox::rng::rng_from_seed;
use lockbox::script::{ScriptHost, ScriptLimits, ScriptStrategy};
use lockbox::sim::SimRobot;
use lockbox::strategy::{untried, DecisionContext, Strategy};
use rand::seq::SliceRandom;
use rand::Rng;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The belief, configuration and history of serial-6 after 8 actions.
struct State {
    layout: Layout,
    belief: Belief,
    config: Config,
    history: Vec<Step>,
}

fn state() -> State {
    let layout = Layout::load(&repo().join("lockboxes/serial-6.toml")).unwrap();
    let n = layout.n_joints();
    let ctx = PriorContext::new(layout.box_description());
    let mut prior = resolve::prior("uniform").unwrap();
    let mut belief = Belief::new(
        Arc::new(HypothesisSpace::one_to_one(n)),
        BetaPrior::default(),
        prior.as_mut(),
        &ctx,
    )
    .unwrap();
    let mut robot = SimRobot::new(&layout, rng_from_seed(1));
    let mut rng = rng_from_seed(2);
    let mut actions: Vec<usize> = (0..n).collect();
    actions.shuffle(&mut rng);
    actions.extend((0..2).map(|_| rng.gen_range(0..n)));
    let history = lockbox_benches::act(&mut robot, &mut belief, actions);
    assert!(untried(&belief).is_empty(), "every joint has been tried");
    State {
        config: robot.config(),
        layout,
        belief,
        history,
    }
}

fn decisions(c: &mut Criterion) {
    let s = state();
    let description = s.layout.box_description();
    let ctx = DecisionContext {
        belief: &s.belief,
        config: s.config,
        step: s.history.len(),
        history: &s.history,
        description: &description,
    };
    let limits = ScriptLimits::default();
    let strategy = |spec: &str| {
        resolve::policy(spec, None, &ScriptHost::new(limits))
            .unwrap()
            .strategy
    };
    let mut group = c.benchmark_group("decision serial-6 N=6");
    for name in ["minent", "maxce", "maxce2_full"] {
        // The shipped script (one-step expectations by `b.expected_kl`) and the same strategy
        // spelled out with `outcomes` only (strategies/outcomes/).
        let shipped = repo()
            .join(format!("strategies/{name}.rhai"))
            .display()
            .to_string();
        let spelled = repo()
            .join(format!("strategies/outcomes/{name}.rhai"))
            .display()
            .to_string();
        let interpreted = ScriptStrategy::load(Path::new(&shipped), &ScriptHost::new(limits))
            .unwrap()
            .interpreted();
        let mut strategies: [(&str, Box<dyn Strategy + Send>); 4] = [
            ("native", strategy(name)),
            ("script", strategy(&shipped)),
            ("script-interpreted", Box::new(interpreted)),
            ("script-outcomes", strategy(&spelled)),
        ];
        // They must agree, score for score, before their times mean anything.
        let mut reference = None;
        for (kind, strategy) in strategies.iter_mut() {
            let mut scores = Vec::new();
            let joint = strategy
                .select(&ctx, &mut rng_from_seed(3), &mut scores)
                .unwrap();
            let chosen = Some((joint, scores));
            match &reference {
                None => reference = chosen,
                Some(r) => assert_eq!(
                    Some(r),
                    chosen.as_ref(),
                    "{name}: {kind} disagrees with native"
                ),
            }
        }
        for (kind, strategy) in strategies.iter_mut() {
            let mut rng = rng_from_seed(4);
            let mut scores = Vec::with_capacity(6);
            group.bench_function(format!("{name}/{kind}"), |bench| {
                bench.iter(|| {
                    scores.clear();
                    black_box(
                        strategy
                            .select(black_box(&ctx), &mut rng, &mut scores)
                            .unwrap(),
                    )
                })
            });
        }
    }
    let floor = repo().join("benches/scripts/constant.rhai");
    let mut floor = ScriptStrategy::load(&floor, &ScriptHost::new(limits))
        .unwrap()
        .interpreted();
    let mut rng = rng_from_seed(4);
    let mut scores = Vec::with_capacity(6);
    group.bench_function("floor/interpreted", |bench| {
        bench.iter(|| {
            scores.clear();
            black_box(
                floor
                    .select(black_box(&ctx), &mut rng, &mut scores)
                    .unwrap(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, decisions);
criterion_main!(benches);
