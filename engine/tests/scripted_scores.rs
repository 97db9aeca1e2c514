//! The shipped Rhai scripts (strategies/ and strategies/outcomes/) against the native strategies
//! on random beliefs: the same scores, bit for bit, and the same choice on the same seed. (An
//! integration test: it spans the strategy, script and resolve layers.)

use std::sync::Arc;

use lockbox::belief::prior::Uniform;
use lockbox::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext};
use lockbox::config::Config;
use lockbox::layout::{JointKind, Limit};
use lockbox::location::Location;
use lockbox::resolve;
use lockbox::rng::rng_from_seed;
use lockbox::robot::{BoxDescription, JointInfo};
use lockbox::script::ScriptLimits;
use lockbox::strategy::{native, DecisionContext};
use rand::Rng;

/// `n` revolute joints on a line, the last one the goal.
fn line(n: usize) -> BoxDescription {
    let joints = (0..n)
        .map(|j| JointInfo {
            name: format!("j{j}"),
            kind: JointKind::Revolute,
            location: Location::planar(j as f64, 0.0),
            limits: (0.0, 90.0),
            open: Limit::Hi,
        })
        .collect();
    BoxDescription {
        joints,
        goals: vec![n - 1],
    }
}

#[test]
fn shipped_scripts_score_exactly_as_the_native_strategies() {
    let limits = ScriptLimits::default();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies");
    let mut rng = rng_from_seed(7);
    for case in 0..12 {
        let n = rng.gen_range(2..=6);
        let description = line(n);
        let ctx = PriorContext::new(description.clone());
        let space = Arc::new(HypothesisSpace::one_to_one(n));
        let mut b = Belief::new(space, BetaPrior::default(), &mut Uniform, &ctx).unwrap();
        for j in 0..n {
            b.observe(
                j,
                &Config::from_word(rng.gen_range(0..1 << n)),
                rng.gen_bool(0.5),
            );
        }
        for _ in 0..rng.gen_range(0..12) {
            b.observe(
                rng.gen_range(0..n),
                &Config::from_word(rng.gen_range(0..1 << n)),
                rng.gen_bool(0.5),
            );
        }
        let config = Config::from_word(rng.gen_range(0..1 << n));
        let ctx = DecisionContext {
            belief: &b,
            config,
            step: 0,
            history: &[],
            description: &description,
        };
        for name in ["minent", "maxce", "maxce2", "maxce2_full"] {
            let mut scores = Vec::new();
            let native = native(name)
                .unwrap()
                .select(&ctx, &mut rng_from_seed(case), &mut scores)
                .unwrap();
            let mut paths = vec![root.join(format!("{name}.rhai"))];
            if name != "minent" {
                paths.push(root.join(format!("outcomes/{name}.rhai")));
            }
            for path in paths {
                let spec = path.display().to_string();
                let mut script = resolve::policy(&spec, None, &limits).unwrap().strategy;
                let mut script_scores = Vec::new();
                let chosen = script
                    .select(&ctx, &mut rng_from_seed(case), &mut script_scores)
                    .unwrap();
                assert_eq!(script_scores, scores, "case {case}: {spec}");
                assert_eq!(chosen, native, "case {case}: {spec}");
            }
        }
    }
}
