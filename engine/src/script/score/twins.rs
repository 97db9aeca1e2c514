//! Whole trials of the shipped score scripts against their native twins under every belief
//! model preset and switch: both decide through the one decision rule
//! ([`crate::strategy::DecisionRule`]), so they choose the same joints (and, where the script's
//! scores are the native ones, write the same scores).

use std::path::Path;
use std::sync::Arc;

use super::strategy::ScriptStrategy;
use crate::belief::model::{BeliefModel, SWITCHES};
use crate::belief::{Belief, BetaPrior, HypothesisSpace, PriorContext};
use crate::layout::Layout;
use crate::script::{ScriptHost, ScriptLimits};
use crate::strategy::{native, Strategy};
use crate::test_support::{play, Played};

/// The decisions `strategy` makes in 25 actions on `layout` under `model` (parent sets of up
/// to `parents`, prior `prior`), each outcome the truth's most likely one.
fn choices(
    layout: &Layout,
    model: &BeliefModel,
    parents: usize,
    prior: &str,
    strategy: &mut dyn Strategy,
    seed: u64,
) -> Vec<Played> {
    let description = layout.box_description();
    let n = description.n_joints();
    let ctx = PriorContext::new(description.clone()).with_parents(parents);
    let space = Arc::new(HypothesisSpace::with_parents(n, parents));
    let beta = BetaPrior::symmetric(model.alpha_in(BetaPrior::default().alpha)).unwrap();
    let mut prior = crate::belief::prior::builtin(prior).unwrap();
    let belief = Belief::new_with_model(space, beta, prior.as_mut(), &ctx, *model).unwrap();
    play(strategy, &layout.truth(), &description, belief, seed, 25)
}

#[test]
fn score_scripts_choose_as_their_native_twins_under_every_model_and_switch() {
    // Every preset, every switch flipped alone to the study's setting over `exact`, and the
    // decision rule's two switches together: the untried rule (`first`, or the study's +∞ for
    // maxce only) and the tie rule (tolerance, or bit-equal). Score scripts once ignored both.
    let mut models: Vec<(String, BeliefModel)> = ["exact", "study"]
        .iter()
        .map(|p| (p.to_string(), BeliefModel::preset(p).unwrap()))
        .collect();
    let settings = |s: &[&str]| s.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    for key in SWITCHES.iter().filter(|k| !matches!(**k, "alpha" | "rng")) {
        let text = format!("{key}=study");
        models.push((
            format!("exact+{text}"),
            BeliefModel::parse("exact", &settings(&[&text])).unwrap(),
        ));
    }
    for (preset, set) in [
        ("exact", &["untried=infinite", "ties=exact"][..]),
        ("study", &["ties=exact"][..]),
    ] {
        models.push((
            format!("{preset}+{}", set.join("+")),
            BeliefModel::parse(preset, &settings(set)).unwrap(),
        ));
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let layouts: Vec<Layout> = ["lockboxes/robot.toml", "lockboxes/zigzag-5-opened-one.toml"]
        .iter()
        .map(|p| Layout::load(&root.join(p)).unwrap())
        .collect();
    let limits = ScriptLimits::default();
    // Trials where the script now chooses other joints than the host that ignored the untried
    // and tie switches would have: under a model that differs from `exact` only in those two,
    // the belief and the scores are exact's, so that host chose what the script chooses under
    // `exact`.
    let mut fixed = 0;
    for (label, model) in &models {
        // The script's scores are the native ones wherever the model leaves the score forms
        // and the step exact (its one-call helpers take docs/model.md's forms; the native
        // strategies switch to the definitions): there the choices must be the same.
        let same_scores = model.exact_steps()
            && model.minent == BeliefModel::EXACT.minent
            && model.two_step_form == BeliefModel::EXACT.two_step_form
            && model.two_step_weights == BeliefModel::EXACT.two_step_weights;
        let twins: &[&str] = if same_scores {
            &["minent", "maxce", "maxce2", "maxce2_full"]
        } else {
            // maxce's score is `expected_kl`, which follows every model.
            &["maxce"]
        };
        let parents: &[usize] = if *model == BeliefModel::EXACT {
            &[1, 2]
        } else {
            &[1]
        };
        for layout in &layouts {
            for name in twins {
                for &k in parents {
                    for (seed, prior) in [(3, "uniform"), (8, "adversarial")] {
                        let script_path = root.join(format!("strategies/{name}.rhai"));
                        let mut native_strategy = native(name).unwrap();
                        let mut script =
                            ScriptStrategy::load(&script_path, &ScriptHost::new(limits)).unwrap();
                        let want = choices(layout, model, k, prior, native_strategy.as_mut(), seed);
                        let got = choices(layout, model, k, prior, &mut script, seed);
                        let at = format!(
                            "{label}, {}, {name}, parents {k}, seed {seed}",
                            layout.name()
                        );
                        assert_eq!(
                            got.iter().map(|c| c.0).collect::<Vec<_>>(),
                            want.iter().map(|c| c.0).collect::<Vec<_>>(),
                            "{at}"
                        );
                        if same_scores {
                            assert_eq!(got, want, "{at}: scores");
                        }
                        let mut only_rule = *model;
                        only_rule.untried = BeliefModel::EXACT.untried;
                        only_rule.ties = BeliefModel::EXACT.ties;
                        if only_rule == BeliefModel::EXACT && *model != BeliefModel::EXACT {
                            let mut script =
                                ScriptStrategy::load(&script_path, &ScriptHost::new(limits))
                                    .unwrap();
                            let exact = &BeliefModel::EXACT;
                            let old = choices(layout, exact, k, prior, &mut script, seed);
                            fixed +=
                                usize::from(old.iter().map(|c| c.0).ne(got.iter().map(|c| c.0)));
                        }
                    }
                }
            }
        }
    }
    eprintln!("{fixed} trials in which the script now follows the model's untried or tie rule");
    assert!(
        fixed > 0,
        "the untried and tie switches never changed a script's choice"
    );
}
