//! The shipped Rhai scripts (strategies/ and strategies/outcomes/) against the native strategies
//! on random beliefs: the same scores, bit for bit, and the same choice on the same seed — the
//! shipped score scripts both as the host runs them (their one-expression scores evaluated by a
//! kernel) and through the interpreter, and the two-step look-ahead also as written out in
//! strategies/lib/lookahead.rhai. (An integration test: it spans the strategy, script and
//! resolve layers. Whole trials of the score scripts against their twins under every belief
//! model are in `script::score::twins`.)

use std::sync::Arc;

use lockbox::belief::prior::Uniform;
use lockbox::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext};
use lockbox::config::Config;
use lockbox::layout::{JointKind, Limit};
use lockbox::location::Location;
use lockbox::resolve;
use lockbox::rng::rng_from_seed;
use lockbox::robot::{BoxDescription, JointInfo};
use lockbox::script::{ScriptHost, ScriptLimits, ScriptStrategy};
use lockbox::strategy::{native, DecisionContext, Strategy};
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
    // maxce2 and maxce2_full as they were written before `two_step_kl`: importing the module.
    let lib = tempfile::tempdir().unwrap();
    std::fs::create_dir(lib.path().join("lib")).unwrap();
    std::fs::copy(
        root.join("lib/lookahead.rhai"),
        lib.path().join("lib/lookahead.rhai"),
    )
    .unwrap();
    for (name, second) in [("maxce2", "mean"), ("maxce2_full", "max")] {
        let text = format!(
            "import \"lookahead\" as look;\nfn score(ctx, j) {{ look::two_step(ctx.belief, j, \"{second}\") }}\n"
        );
        std::fs::write(lib.path().join(format!("{name}.rhai")), text).unwrap();
    }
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
            let shipped = root.join(format!("{name}.rhai"));
            let mut scripts: Vec<(String, Box<dyn Strategy>)> = Vec::new();
            let spec = shipped.display().to_string();
            let kernel = resolve::policy(&spec, None, &ScriptHost::new(limits))
                .unwrap()
                .strategy;
            scripts.push((spec.clone(), kernel));
            let interpreted = ScriptStrategy::load(&shipped, &ScriptHost::new(limits)).unwrap();
            assert!(interpreted.has_kernel(), "{spec} is one expression");
            scripts.push((
                format!("{spec} (interpreted)"),
                Box::new(interpreted.interpreted()),
            ));
            let mut paths = Vec::new();
            if name != "minent" {
                paths.push(root.join(format!("outcomes/{name}.rhai")));
            }
            if name.starts_with("maxce2") {
                paths.push(lib.path().join(format!("{name}.rhai")));
            }
            for path in paths {
                let spec = path.display().to_string();
                let script = resolve::policy(&spec, None, &ScriptHost::new(limits))
                    .unwrap()
                    .strategy;
                scripts.push((spec, script));
            }
            for (spec, mut script) in scripts {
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
