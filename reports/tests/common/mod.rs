//! Deterministic synthetic results folders, in the exact format of docs/results-format.md:
//! the rows are the shared structs of `lockbox-results`, so the fixture cannot drift from it.
#![allow(dead_code)] // each test file uses a different part

use std::path::{Path, PathBuf};

use lockbox_results::{Role, Row, StepRow, TrialRow, MANIFEST_FILE, STEPS_FILE, TRIALS_FILE};

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lockbox-reports-test-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// splitmix64: a tiny, portable, deterministic hash for synthetic noise.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Uniform in [−1, 1) from a seed and a step.
fn noise(seed: u64, t: u32, channel: u64) -> f64 {
    let bits = mix(seed ^ mix(u64::from(t) ^ (channel << 40)));
    (bits >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

/// What the synthetic sweep contains.
pub struct Fixture {
    pub lockboxes: Vec<(&'static str, &'static str, u32)>,
    pub priors: Vec<&'static str>,
    pub strategies: Vec<&'static str>,
    /// The strategies whose trials are bounds (`role` `bound`).
    pub bounds: Vec<&'static str>,
    /// Lockboxes whose truth is unknown: their trials have empty truth metrics.
    pub without_truth: Vec<&'static str>,
    pub trials: u32,
    pub steps: u32,
    /// Make one trial report `kl_truth = inf` from step 25 on.
    pub with_infinite_kl: bool,
    /// Make one trial a failed one (error column set, no steps).
    pub with_failed_trial: bool,
}

impl Default for Fixture {
    /// 2 priors × 3 strategies (the oracle a bound) × 2 lockboxes × 5 trials × 31 steps.
    fn default() -> Self {
        Fixture {
            lockboxes: vec![("serial-4", "serial", 4), ("zigzag-5", "zigzag", 5)],
            priors: vec!["uniform", "adversarial"],
            strategies: vec!["random", "maxce", "oracle"],
            bounds: vec!["oracle"],
            without_truth: Vec::new(),
            trials: 5,
            steps: 30,
            with_infinite_kl: true,
            with_failed_trial: false,
        }
    }
}

/// A CSV writer of rows of `T`, its header (the struct's columns) already written, so that a
/// file without rows still has one.
fn writer<T: Row>() -> csv::Writer<Vec<u8>> {
    let mut out = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    out.write_record(T::columns(false)).unwrap();
    out
}

impl Fixture {
    /// Writes steps.csv, trials.csv and manifest.json into `dir`, the rows built from the
    /// shared row structs.
    pub fn write(&self, dir: &Path) {
        std::fs::create_dir_all(dir).unwrap();
        let mut steps = writer::<StepRow>();
        let mut trials = writer::<TrialRow>();
        // Trials are listed in a scrambled order, as a parallel sweep finishes them.
        let mut coords = Vec::new();
        for (li, lb) in self.lockboxes.iter().enumerate() {
            for (pi, prior) in self.priors.iter().enumerate() {
                for (si, strategy) in self.strategies.iter().enumerate() {
                    for trial in 0..self.trials {
                        coords.push((li, lb, pi, *prior, si, *strategy, trial));
                    }
                }
            }
        }
        coords.sort_by_key(|c| mix((c.0 * 1000 + c.2 * 100 + c.4 * 10) as u64 + u64::from(c.6)));
        for (li, &(lockbox, family, n), pi, prior, si, strategy, trial) in coords {
            let seed = mix(((li * 97 + pi) * 89 + si) as u64 * 1000 + u64::from(trial));
            let truth_known = !self.without_truth.contains(&lockbox);
            let truth = |v: f64| truth_known.then_some(v);
            let mut row = TrialRow {
                lockbox: lockbox.into(),
                family: family.into(),
                prior: prior.into(),
                model: None,
                strategy: strategy.into(),
                role: if self.bounds.contains(&strategy) {
                    Role::Bound
                } else {
                    Role::Strategy
                },
                trial: trial as usize,
                seed,
                sim_seed: mix(li as u64 * 1000 + u64::from(trial)),
                joints: n as usize,
                steps: self.steps as usize,
                solved: None,
                steps_to_open: None,
                final_kl_truth: None,
                final_correct: None,
                final_not_opened: None,
                final_entropy: None,
                final_classified: None,
                error: None,
            };
            if self.with_failed_trial
                && strategy == "maxce"
                && prior == "adversarial"
                && trial == 1
                && li == 0
            {
                row.error = Some("maxce.rhai:12:5: operations limit reached".into());
                trials.serialize(&row).unwrap();
                continue;
            }
            // Quality of the strategy and difficulty of the prior shape the curves.
            let q = match strategy {
                "random" => 0.35,
                "oracle" => 1.4,
                _ => 0.8 + 0.1 * si as f64,
            } * if pi == 0 { 1.0 } else { 0.75 };
            let nf = f64::from(n);
            let mut steps_to_open = None;
            let mut opened = 0.0_f64;
            for t in 0..=self.steps {
                let tf = f64::from(t);
                let decay = (-q * tf / 9.0).exp();
                let entropy =
                    (nf * (nf + 1.0).ln() * decay * (1.0 + 0.15 * noise(seed, t, 1))).max(0.0);
                let mut kl = (0.85 * entropy + 0.3 * decay * noise(seed, t, 2).abs()).max(0.0);
                if self.with_infinite_kl
                    && strategy == "random"
                    && prior == "adversarial"
                    && trial == 2
                    && li == 1
                    && t >= 25
                {
                    kl = f64::INFINITY;
                }
                let correct =
                    nf * (0.5 + 0.5 * (1.0 - decay)) * (1.0 - 0.05 * noise(seed, t, 3).abs());
                let classified =
                    (nf * (1.0 - (-q * tf / 12.0).exp()) + 0.4 * noise(seed, t, 4)).clamp(0.0, nf);
                opened = opened.max(
                    (q * tf / 5.0 + 1.5 * noise(seed, t, 5))
                        .floor()
                        .clamp(0.0, nf),
                );
                let not_opened = (nf - opened) as usize;
                if not_opened == 0 && steps_to_open.is_none() {
                    steps_to_open = Some(t as usize);
                }
                let (joint, observed) = if t == 0 {
                    (None, None)
                } else {
                    (
                        Some((mix(seed + u64::from(t)) % u64::from(n)) as usize),
                        Some(mix(seed ^ u64::from(t)) % 2 == 1),
                    )
                };
                steps
                    .serialize(StepRow {
                        lockbox: lockbox.into(),
                        family: family.into(),
                        prior: prior.into(),
                        model: None,
                        strategy: strategy.into(),
                        trial: trial as usize,
                        seed,
                        step: t as usize,
                        joint,
                        observed,
                        kl_truth: truth(kl),
                        correct: truth(correct),
                        not_opened,
                        entropy,
                        classified: truth(classified),
                        config_before: None,
                        moved: None,
                        position: None,
                        truly_locked: None,
                        map: None,
                    })
                    .unwrap();
                if t == self.steps {
                    row.final_kl_truth = truth(kl);
                    row.final_correct = truth(correct);
                    row.final_not_opened = Some(not_opened);
                    row.final_entropy = Some(entropy);
                    row.final_classified = truth(classified);
                }
            }
            row.solved = Some(steps_to_open.is_some());
            row.steps_to_open = steps_to_open;
            trials.serialize(&row).unwrap();
        }
        let lockboxes: Vec<serde_json::Value> = self
            .lockboxes
            .iter()
            .map(|(name, family, n)| {
                serde_json::json!({"name": name, "family": family, "path": format!("lockboxes/{name}.toml"), "joints": n})
            })
            .collect();
        let manifest = serde_json::json!({
            "name": "synthetic",
            "description": "Synthetic results for the report tests: curves shaped like a sweep's, not computed by the engine.",
            "engine_version": "0.1.0",
            "sweep_hash": "0123456789abcdef",
            "seed": 1,
            "trials": self.trials,
            "steps": self.steps,
            "alpha": 0.1,
            "beta": 0.1,
            "lockboxes": lockboxes,
            "priors": self.priors,
            "strategies": self.strategies,
            "seed_derivation": "splitmix64 of the coordinates",
            "shard": null,
        });
        std::fs::write(dir.join(STEPS_FILE), steps.into_inner().unwrap()).unwrap();
        std::fs::write(dir.join(TRIALS_FILE), trials.into_inner().unwrap()).unwrap();
        std::fs::write(
            dir.join(MANIFEST_FILE),
            serde_json::to_string_pretty(&manifest).unwrap(),
        )
        .unwrap();
    }
}

/// Writes a hand-made results folder: the given CSV bodies and a manifest naming the lists.
pub fn write_hand_made(
    dir: &Path,
    trials_csv: &str,
    steps_csv: &str,
    priors: &[&str],
    strategies: &[&str],
) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("trials.csv"), trials_csv).unwrap();
    std::fs::write(dir.join("steps.csv"), steps_csv).unwrap();
    let manifest = serde_json::json!({
        "name": "hand-made",
        "description": "values computed by hand",
        "lockboxes": [{"name": "box", "family": "serial", "joints": 2}],
        "priors": priors,
        "strategies": strategies,
    });
    std::fs::write(dir.join("manifest.json"), manifest.to_string()).unwrap();
}
