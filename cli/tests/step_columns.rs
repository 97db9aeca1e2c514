//! The columns of `steps.csv` that say what each action did (`config_before`, `moved`,
//! `position`, `truly_locked`) and the MAP structure (`map`): hand-computed rows for a tiny box,
//! and invariants that tie consecutive rows together on every shipped layout.

use lockbox::belief::prior::Uniform;
use lockbox::belief::BetaPrior;
use lockbox::experiment::results::{schema::StepRow, step_rows, TrialKey};
use lockbox::experiment::{TrialRecord, TrialSeeds};
use lockbox::layout::Layout;
use lockbox::resolve;
use lockbox::rng::TrialRng;
use lockbox::script::{ScriptHost, ScriptLimits};
use lockbox::sim::DetectionMode;
use lockbox::strategy::{DecisionContext, Role, Strategy, StrategyError};

mod common;

/// Acts on the joints of a fixed list, one per step.
struct Scripted(Vec<usize>);

impl Strategy for Scripted {
    fn name(&self) -> &str {
        "scripted"
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        _rng: &mut TrialRng,
        _scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        Ok(self.0[ctx.step])
    }
}

fn setup(layout: &Layout, steps: usize, seed: u64) -> common::Setup<'_> {
    common::Setup {
        goals: layout.goals(),
        steps,
        beta: BetaPrior::default(),
        seeds: TrialSeeds {
            sim: seed,
            strategy: seed,
        },
        trace: false,
        parents: 1,
    }
}

fn rows_of(record: &TrialRecord) -> Vec<StepRow> {
    let key = TrialKey {
        lockbox: "box".into(),
        family: "test".into(),
        prior: "uniform".into(),
        model: None,
        strategy: "s".into(),
        role: Role::Strategy,
        trial: 0,
    };
    let seeds = TrialSeeds {
        sim: 0,
        strategy: 0,
    };
    step_rows(&key, seeds, record).collect()
}

/// Three doors (0–90°, open at 90, all closed): j1 is locked while j0 is closed, j2 while j1 is.
const TINY: &str = r#"
name = "tiny"
family = "test"
goals = ["j2"]

[[joint]]
name = "j0"
kind = "revolute"
location = [0, 0]
range = [0, 90]

[[joint]]
name = "j1"
kind = "revolute"
location = [1, 0]
range = [0, 90]

[[joint]]
name = "j2"
kind = "revolute"
location = [2, 0]
range = [0, 90]

[[rule]]
locker = "j0"
target = "j1"
interval = [0, 45]

[[rule]]
locker = "j1"
target = "j2"
interval = [0, 45]
"#;

#[test]
fn a_tiny_box_gives_the_hand_computed_action_columns() {
    let layout = Layout::parse(TINY, "tiny.toml").unwrap();
    // j1 (locked: j0 closed), j0 (opens), j1 (opens now), j2 (opens: j1 open), j0 (closes).
    let mut strategy = Scripted(vec![1, 0, 1, 2, 0]);
    let record = common::run_simulated(
        &layout,
        DetectionMode::default(),
        &setup(&layout, 5, 1),
        &mut Uniform,
        &mut strategy,
    )
    .unwrap();
    let rows = rows_of(&record);
    let columns = |r: &StepRow| {
        (
            r.joint,
            r.config_before.clone(),
            r.moved,
            r.position,
            r.truly_locked,
            r.observed,
        )
    };
    let got: Vec<_> = rows.iter().map(columns).collect();
    let s = |bits: &str| Some(bits.to_string());
    assert_eq!(
        got,
        [
            (None, None, None, None, None, None),
            (
                Some(1),
                s("000"),
                Some(false),
                Some(0.0),
                Some(true),
                Some(true)
            ),
            (
                Some(0),
                s("000"),
                Some(true),
                Some(90.0),
                Some(false),
                Some(false)
            ),
            (
                Some(1),
                s("100"),
                Some(true),
                Some(90.0),
                Some(false),
                Some(false)
            ),
            (
                Some(2),
                s("110"),
                Some(true),
                Some(90.0),
                Some(false),
                Some(false)
            ),
            (
                Some(0),
                s("111"),
                Some(true),
                Some(0.0),
                Some(false),
                Some(false)
            ),
        ]
    );
    // The MAP structure. Under the uniform prior every hypothesis ties and the tie goes to the
    // first listed, "no locker". One observation of a joint cannot tell hypotheses apart (each
    // predicts it with probability ½). After j1 was locked at 000 and free at 100, "j0 decides"
    // has the two outcomes in two cells (likelihood ½ · ½ = 0.25), while "no locker", "j1" and
    // "j2" put both in one cell (½ · α/(2α+1) = 0.0417 with α = 0.1): j1's MAP is j0.
    let maps: Vec<&str> = rows.iter().map(|r| r.map.as_deref().unwrap()).collect();
    assert_eq!(
        maps[..3],
        ["none;none;none", "none;none;none", "none;none;none"]
    );
    assert_eq!(maps[3], "none;j0;none");
}

#[test]
fn consecutive_rows_agree_on_every_shipped_layout() {
    let limits = ScriptLimits::default();
    for layout in common::shipped_layouts() {
        let n = layout.n_joints();
        let truth = layout.truth();
        for seed in 0..3 {
            let mut policy =
                resolve::policy("random", Some(&truth), &ScriptHost::new(limits)).unwrap();
            let record = common::run_simulated(
                &layout,
                DetectionMode::default(),
                &setup(&layout, 40, seed),
                &mut Uniform,
                policy.strategy.as_mut(),
            )
            .unwrap();
            let rows = rows_of(&record);
            let name = layout.name();
            let start = layout.initial_config().to_bits(n);
            // The configuration the next action starts from: the start, then each row's.
            let mut before = start;
            for (t, row) in rows.iter().enumerate().skip(1) {
                let at = format!("{name} seed {seed} t {t}");
                let j = row.joint.unwrap();
                let bits = row.config_before.clone().unwrap();
                assert_eq!(
                    bits, before,
                    "{at}: config_before is the previous config after"
                );
                assert_eq!(row.map.as_ref().unwrap().split(';').count(), n, "{at}");
                let after = match rows.get(t + 1) {
                    Some(next) => next.config_before.clone().unwrap(),
                    None => break,
                };
                let changed: Vec<usize> = (0..n)
                    .filter(|&k| bits.as_bytes()[k] != after.as_bytes()[k])
                    .collect();
                // Only the acted joint can change, and only if it moved.
                assert!(changed.iter().all(|&k| k == j), "{at}: {bits} → {after}");
                if row.moved == Some(false) {
                    assert!(
                        changed.is_empty(),
                        "{at}: did not move, yet {bits} → {after}"
                    );
                }
                // Free (no lock stopped it) and pushed: it reached its other limit.
                if row.truly_locked == Some(false) && row.observed.is_some() {
                    assert_eq!(changed, [j], "{at}: free, yet {bits} → {after}");
                    assert_eq!(row.moved, Some(true), "{at}");
                }
                // A layout without noise perceives what is true.
                if layout.noise().is_exact() {
                    assert_eq!(row.observed, row.truly_locked, "{at}");
                }
                before = after;
            }
        }
    }
}
