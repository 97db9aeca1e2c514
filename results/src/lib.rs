//! The rows of a sweep's results files, defined once.
//!
//! This crate is the contract between the engine, which writes a sweep's results files, and
//! the report, which reads them. Each row is one struct here: [`StepRow`] for `steps.csv`,
//! [`TrialRow`] for `trials.csv`, [`DecisionRow`] for `decisions.csv`, [`BeliefRow`] for
//! `beliefs.csv`; [`fit_rows`] holds those of a fit's files. A file's header is its
//! struct's field names in order (csv's serde support writes the header from them, and
//! [`Row::COLUMNS`] lists them), so neither side spells a column out and the two cannot
//! drift apart. What the files hold, for the people who read them with pandas, polars or R, is
//! described in `docs/results-format.md`; a change here is a change of that format.
//!
//! The values are written so that the same trial always gives the same bytes, and so that
//! pandas and R read every column with its meaning; [`codec`] holds the spellings:
//!
//! - floats as Rust's `Display` writes them, the shortest text that reads back to the same
//!   number (`2`, `0.00000000000000001`), not csv's own float format (`2.0`, `1e-17`),
//!   infinities as `Inf`/`-Inf`, and read back with `str::parse::<f64>`, which accepts all of
//!   these and the `inf` of older files;
//! - a missing value (`None`) as an empty field;
//! - booleans (`observed`, `moved`, `truly_locked`, `solved`, `chosen`) as `true`/`false`
//!   (older files' `1`/`0` still read);
//! - a configuration (`config_before`) as `c` and its bits, `c0100` (older files' `0100`
//!   still reads);
//! - a hypothesis as `none`, `j2`, `j1+j3` (`map`'s older `-`, `2`, `1+3` still read);
//! - [`Role`] as `strategy` or `bound`.
//!
//! ```
//! use lockbox_results::{Row, StepRow};
//!
//! assert_eq!(StepRow::FILE, "steps.csv");
//! assert_eq!(StepRow::COLUMNS[..3], ["lockbox", "family", "prior"]);
//! ```
#![warn(missing_docs)]

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

pub mod codec;
mod format;
pub mod manifest;
pub mod paths;

/// The name of every results folder's manifest (its contents: [`manifest::Manifest`]).
pub const MANIFEST_FILE: &str = "manifest.json";

/// The name of the file of [`StepRow`]s.
pub const STEPS_FILE: &str = "steps.csv";

/// The name of the file of [`TrialRow`]s.
pub const TRIALS_FILE: &str = "trials.csv";

/// The name of the file of [`DecisionRow`]s.
pub const DECISIONS_FILE: &str = "decisions.csv";

/// The name of the file of [`BeliefRow`]s.
pub const BELIEFS_FILE: &str = "beliefs.csv";

/// A row of one of the results files.
pub trait Row: Serialize + DeserializeOwned {
    /// The file's name in a results folder.
    const FILE: &'static str;
    /// The file's columns, in order: the struct's field names, which csv writes as the header.
    const COLUMNS: &'static [&'static str];

    /// The columns added after the file format first appeared: a file written before them
    /// lacks them, and reading it gives their fields' defaults (empty). A writer always writes
    /// them.
    const ADDED: &'static [&'static str] = &[];

    /// The columns a file of these rows has: [`Row::COLUMNS`], without the `model` column
    /// unless the sweep has a model axis (see [`MODEL_COLUMN`]).
    fn columns(with_model: bool) -> Vec<&'static str> {
        Self::COLUMNS
            .iter()
            .copied()
            .filter(|c| with_model || *c != MODEL_COLUMN)
            .collect()
    }

    /// The columns every file of these rows has, whenever it was written: [`Row::columns`]
    /// without `model` and without the [`Row::ADDED`] ones. A reader checks a header for these.
    fn required_columns() -> Vec<&'static str> {
        Self::columns(false)
            .into_iter()
            .filter(|c| !Self::ADDED.contains(c))
            .collect()
    }
}

/// The column naming a row's belief model. A file has it only when its sweep lists `models`
/// (an axis of the results, like the priors); a row without a model leaves it out entirely
/// (`None` is not written, not even as an empty field), so the files of a sweep without a model
/// axis are what they were before the column existed, byte for byte.
pub const MODEL_COLUMN: &str = "model";

/// Defines a row struct and its [`Row`] impl, the columns taken from the field names.
/// `added [a, b]` lists the columns of [`Row::ADDED`].
macro_rules! row {
    (
        $(#[$meta:meta])*
        pub struct $name:ident in $file:ident $(, added [$($added:ident),*])? {
            $( $(#[$field_meta:meta])* pub $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $( $(#[$field_meta])* pub $field: $ty, )*
        }

        impl Row for $name {
            const FILE: &'static str = $file;
            const COLUMNS: &'static [&'static str] = &[$(stringify!($field)),*];
            const ADDED: &'static [&'static str] = &[$($(stringify!($added)),*)?];
        }
    };
}

// After `row!`, which it uses.
pub mod fit_rows;

/// What a policy of a sweep is: a strategy, or a bound given the ground truth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Decides from the belief, the history and the box's public description.
    Strategy,
    /// Is given the ground truth (like the oracle): a reference line for steps to open, never
    /// ranked there.
    Bound,
}

impl Role {
    /// `"strategy"` or `"bound"`, as the files write it.
    pub fn name(self) -> &'static str {
        match self {
            Role::Strategy => "strategy",
            Role::Bound => "bound",
        }
    }
}

row! {
    /// One row of `steps.csv`: a trial's metrics after `step` actions, `t = 0 … T`.
    ///
    /// The truth metrics (`kl_truth`, `correct`, `classified`) are `None` when the trial ran
    /// against a robot whose truth is unknown.
    ///
    /// The last five columns (what the action did, and the MAP structure) were added later;
    /// folders written before them read back with them `None`.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct StepRow in STEPS_FILE, added [config_before, moved, position, truly_locked, map] {
        /// The layout's name.
        pub lockbox: String,
        /// The layout's family (`serial`, `zigzag`, `ngram`, `robot`, …).
        pub family: String,
        /// The prior's name (a script prior: its file stem).
        pub prior: String,
        /// The belief model's label, when the sweep has a model axis; otherwise the column is
        /// absent (see [`MODEL_COLUMN`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub model: Option<String>,
        /// The policy's name (a script strategy: its file stem).
        pub strategy: String,
        /// The trial's index within (lockbox, prior, strategy), from 0.
        pub trial: usize,
        /// The seed of the strategy's generator.
        pub seed: u64,
        /// `t`: the row holds the metrics after `t` actions.
        pub step: usize,
        /// The joint acted on by action `t − 1`; `None` at `t = 0`.
        pub joint: Option<usize>,
        /// What that action perceived, `true` = locked (written `true`/`false`); `None` at
        /// `t = 0` or when a phase of the action failed.
        #[serde(with = "format::bit_option")]
        pub observed: Option<bool>,
        /// KL from the truth to the belief, `−Σ_j ln b_t(D^j ∈ T_j)` (nats; `Inf` when the truth
        /// has posterior 0); `None` without a truth.
        #[serde(with = "format::float_option")]
        pub kl_truth: Option<f64>,
        /// Expected number of joints whose current locking state the belief predicts
        /// (0 … N); `None` without a truth.
        #[serde(with = "format::float_option")]
        pub correct: Option<f64>,
        /// Joints that have not yet been at their open limit.
        pub not_opened: usize,
        /// Entropy of the belief, summed over joints (nats).
        #[serde(with = "format::float")]
        pub entropy: f64,
        /// Joints whose most probable hypothesis is consistent with the truth (0 … N, ties
        /// counted fractionally); `None` without a truth.
        #[serde(with = "format::float_option")]
        pub classified: Option<f64>,
        /// The configuration before action `t − 1`, one character per joint, joint 0 first:
        /// `1` = open, `0` = closed (`0100`; written with its prefix, `c0100`,
        /// [`codec::config_text`]); `None` at `t = 0`.
        #[serde(default, with = "format::config_option")]
        pub config_before: Option<String>,
        /// Whether that action moved the joint at all; `None` at `t = 0`.
        #[serde(default, with = "format::flag_option")]
        pub moved: Option<bool>,
        /// The acted joint's position after the action (degrees or millimetres); `None` at
        /// `t = 0`.
        #[serde(default, with = "format::float_option")]
        pub position: Option<f64>,
        /// Whether a lock truly stopped the joint short of its other limit, as a simulated
        /// robot knows; `None` at `t = 0`, for a robot whose mechanism is unknown,
        /// and when the action failed before the joint was pushed.
        #[serde(default, with = "format::flag_option")]
        pub truly_locked: Option<bool>,
        /// The MAP structure after `t` actions: each joint's most probable hypothesis, joint 0
        /// first, separated by `;` — `none` for no locker, `jk` for joint `k`, `ja+jb` for a
        /// parent set (e.g. `none;j0;j1;j1+j2`, [`codec::hypothesis_text`]); ties to the
        /// hypothesis listed first (docs/results-format.md). Older files' `-;0;1;1+2` reads
        /// back in this spelling.
        #[serde(default, with = "format::map_option")]
        pub map: Option<String>,
    }
}

row! {
    /// One row of `trials.csv`: a trial's result, or why it failed.
    ///
    /// A failed trial has `error` set and its result and metric columns empty (and no rows in
    /// `steps.csv`).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct TrialRow in TRIALS_FILE {
        /// The layout's name.
        pub lockbox: String,
        /// The layout's family.
        pub family: String,
        /// The prior's name.
        pub prior: String,
        /// The belief model's label, when the sweep has a model axis; otherwise the column is
        /// absent (see [`MODEL_COLUMN`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub model: Option<String>,
        /// The policy's name.
        pub strategy: String,
        /// Whether the policy is a strategy or a bound.
        pub role: Role,
        /// The trial's index within (lockbox, prior, strategy), from 0.
        pub trial: usize,
        /// The seed of the strategy's generator.
        pub seed: u64,
        /// The seed of the simulated robot (common to every policy on a lockbox and trial).
        pub sim_seed: u64,
        /// N, the number of joints.
        pub joints: usize,
        /// T, the number of actions the trial was given.
        pub steps: usize,
        /// Whether every goal joint reached its open limit within T actions; `None` for a
        /// failed trial.
        pub solved: Option<bool>,
        /// The first step at which the box counted as solved; `None` if never.
        pub steps_to_open: Option<usize>,
        /// [`StepRow::kl_truth`] at `t = T`.
        #[serde(with = "format::float_option")]
        pub final_kl_truth: Option<f64>,
        /// [`StepRow::correct`] at `t = T`.
        #[serde(with = "format::float_option")]
        pub final_correct: Option<f64>,
        /// [`StepRow::not_opened`] at `t = T`; `None` for a failed trial.
        pub final_not_opened: Option<usize>,
        /// [`StepRow::entropy`] at `t = T`; `None` for a failed trial.
        #[serde(with = "format::float_option")]
        pub final_entropy: Option<f64>,
        /// [`StepRow::classified`] at `t = T`.
        #[serde(with = "format::float_option")]
        pub final_classified: Option<f64>,
        /// Why the trial failed (script error, operations limit), on one line; `None` for a
        /// trial that ran.
        pub error: Option<String>,
    }
}

row! {
    /// One row of `decisions.csv` (written with `lockbox sweep --trace`): a candidate joint's
    /// score at one action of a trial, for policies that score joints.
    ///
    /// `components`, added later, is empty in folders written before it.
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct DecisionRow in DECISIONS_FILE, added [components] {
        /// The layout's name.
        pub lockbox: String,
        /// The prior's name.
        pub prior: String,
        /// The belief model's label, when the sweep has a model axis; otherwise the column is
        /// absent (see [`MODEL_COLUMN`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub model: Option<String>,
        /// The policy's name.
        pub strategy: String,
        /// The trial's index within (lockbox, prior, strategy).
        pub trial: usize,
        /// The action, from 0 (its result is [`StepRow`] `step + 1`).
        pub step: usize,
        /// The candidate joint.
        pub joint: usize,
        /// Its score under the policy's criterion.
        #[serde(with = "format::float")]
        pub score: f64,
        /// Whether it was the joint acted on.
        pub chosen: bool,
        /// The score's named parts, when a script's `fn score` returned a map beside its
        /// `score`: `name=value` pairs in name order, joined by `;` (`kl=0.31;travel=-0.2`);
        /// `None` (empty) otherwise, and for every native strategy.
        #[serde(default)]
        pub components: Option<String>,
    }
}

row! {
    /// One row of `beliefs.csv` (written with `--trace-belief`): one joint's posterior
    /// probability of one hypothesis after `step` actions, `t = 0 … T` (`t = 0` is the prior).
    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    pub struct BeliefRow in BELIEFS_FILE {
        /// The layout's name.
        pub lockbox: String,
        /// The prior's name.
        pub prior: String,
        /// The belief model's label, when the sweep has a model axis; otherwise the column is
        /// absent (see [`MODEL_COLUMN`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub model: Option<String>,
        /// The policy's name.
        pub strategy: String,
        /// The trial's index within (lockbox, prior, strategy).
        pub trial: usize,
        /// `t`: the posterior after `t` actions (the row of [`StepRow`] `step`).
        pub step: usize,
        /// The joint whose dependency the hypothesis is about.
        pub joint: usize,
        /// The hypothesis: `none` (no joint locks it), `j2` (joint 2 decides), `j1+j3` (the
        /// parent set {1, 3} decides), by joint index.
        pub hypothesis: String,
        /// Its posterior probability; a joint's probabilities at one step sum to 1.
        #[serde(with = "format::float")]
        pub probability: f64,
    }
}

// After `row!`: the macro is defined above.
mod group_rows;
pub use group_rows::{GroupRow, GROUPS_FILE};

#[cfg(test)]
mod tests {
    use super::*;

    /// The CSV text of `rows`, header first.
    fn csv_of<T: Row>(rows: &[T]) -> String {
        let mut out = csv::Writer::from_writer(Vec::new());
        for row in rows {
            out.serialize(row).unwrap();
        }
        String::from_utf8(out.into_inner().unwrap()).unwrap()
    }

    fn read_back<T: Row>(text: &str) -> Vec<T> {
        csv::Reader::from_reader(text.as_bytes())
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap()
    }

    fn step(metrics: (Option<f64>, Option<f64>, f64, Option<f64>)) -> StepRow {
        StepRow {
            lockbox: "serial-4".into(),
            family: "serial".into(),
            prior: "uniform".into(),
            model: None,
            strategy: "maxce".into(),
            trial: 3,
            seed: u64::MAX,
            step: 0,
            joint: None,
            observed: None,
            kl_truth: metrics.0,
            correct: metrics.1,
            not_opened: 4,
            entropy: metrics.2,
            classified: metrics.3,
            config_before: None,
            moved: None,
            position: None,
            truly_locked: None,
            map: None,
        }
    }

    #[test]
    fn headers_are_the_columns() {
        fn header<T: Row>(row: T) -> String {
            csv_of(&[row]).lines().next().unwrap().to_owned()
        }
        let s = step((None, None, 1.0, None));
        assert_eq!(header(s), StepRow::columns(false).join(","));
        assert_eq!(
            StepRow::columns(false).join(","),
            "lockbox,family,prior,strategy,trial,seed,step,joint,observed,kl_truth,correct,not_opened,entropy,classified,config_before,moved,position,truly_locked,map"
        );
        // A reader checks a header for the columns every folder has, not the added ones.
        assert_eq!(
            StepRow::required_columns().join(","),
            "lockbox,family,prior,strategy,trial,seed,step,joint,observed,kl_truth,correct,not_opened,entropy,classified"
        );
        assert_eq!(TrialRow::required_columns(), TrialRow::columns(false));
        let t = TrialRow {
            lockbox: "a".into(),
            family: "b".into(),
            prior: "c".into(),
            model: None,
            strategy: "d".into(),
            role: Role::Bound,
            trial: 0,
            seed: 1,
            sim_seed: 2,
            joints: 4,
            steps: 30,
            solved: None,
            steps_to_open: None,
            final_kl_truth: None,
            final_correct: None,
            final_not_opened: None,
            final_entropy: None,
            final_classified: None,
            error: Some("boom, \"quoted\"".into()),
        };
        assert_eq!(header(t.clone()), TrialRow::columns(false).join(","));
        assert_eq!(
            TrialRow::columns(false).join(","),
            "lockbox,family,prior,strategy,role,trial,seed,sim_seed,joints,steps,solved,steps_to_open,final_kl_truth,final_correct,final_not_opened,final_entropy,final_classified,error"
        );
        let text = csv_of(std::slice::from_ref(&t));
        assert!(
            text.ends_with("a,b,c,d,bound,0,1,2,4,30,,,,,,,,\"boom, \"\"quoted\"\"\"\n"),
            "{text}"
        );
        assert_eq!(read_back::<TrialRow>(&text), [t]);
        let d = DecisionRow {
            lockbox: "a".into(),
            prior: "c".into(),
            model: None,
            strategy: "d".into(),
            trial: 1,
            step: 2,
            joint: 3,
            score: -0.5,
            chosen: true,
            components: None,
        };
        assert_eq!(header(d.clone()), DecisionRow::columns(false).join(","));
        assert_eq!(
            DecisionRow::columns(false).join(","),
            "lockbox,prior,strategy,trial,step,joint,score,chosen,components"
        );
        // With a model axis the column follows the prior, and reads back.
        assert_eq!(
            DecisionRow::columns(true)[..3],
            ["lockbox", "prior", "model"]
        );
        let with_model = DecisionRow {
            model: Some("study".into()),
            ..d.clone()
        };
        let text = csv_of(std::slice::from_ref(&with_model));
        assert!(text.starts_with("lockbox,prior,model,strategy"), "{text}");
        assert!(text.ends_with("a,c,study,d,1,2,3,-0.5,true,\n"), "{text}");
        assert_eq!(read_back::<DecisionRow>(&text), [with_model]);
        let text = csv_of(std::slice::from_ref(&d));
        assert!(text.ends_with("a,c,d,1,2,3,-0.5,true,\n"), "{text}");
        assert_eq!(read_back::<DecisionRow>(&text), std::slice::from_ref(&d));
        let parts = DecisionRow {
            components: Some("kl=0.31;travel=-0.2".into()),
            ..d.clone()
        };
        let text = csv_of(std::slice::from_ref(&parts));
        assert!(text.ends_with(",true,kl=0.31;travel=-0.2\n"), "{text}");
        assert_eq!(read_back::<DecisionRow>(&text), [parts]);
        // A file written before the column reads back without components.
        let old = "lockbox,prior,strategy,trial,step,joint,score,chosen\na,c,d,1,2,3,-0.5,true\n";
        assert_eq!(read_back::<DecisionRow>(old), [d]);
    }

    #[test]
    fn floats_are_written_as_display_and_read_back_exactly() {
        let mut rows = vec![
            step((Some(2.0), Some(1e-17), 0.1 + 0.2, Some(f64::INFINITY))),
            step((None, None, -0.0, None)),
            step((Some(6.437751649736401), Some(1e300), 5e-324, Some(0.0))),
        ];
        rows[1].step = 1;
        rows[1].joint = Some(2);
        rows[1].observed = Some(true);
        rows[2].step = 2;
        rows[2].joint = Some(0);
        rows[2].observed = Some(false);
        let text = csv_of(&rows);
        let lines: Vec<&str> = text.lines().skip(1).collect();
        let prefix = "serial-4,serial,uniform,maxce,3,18446744073709551615";
        let big = format!("1{}", "0".repeat(300));
        let tiny = format!("0.{}5", "0".repeat(323));
        assert_eq!(
            lines,
            [
                format!("{prefix},0,,,2,0.00000000000000001,4,0.30000000000000004,Inf,,,,,"),
                format!("{prefix},1,2,true,,,4,-0,,,,,,"),
                format!("{prefix},2,0,false,6.437751649736401,{big},4,{tiny},0,,,,,"),
            ]
        );
        let back: Vec<StepRow> = read_back(&text);
        assert_eq!(back.len(), 3);
        for (a, b) in rows.iter().zip(&back) {
            // Bit for bit, the sign of zero included.
            assert_eq!(a.entropy.to_bits(), b.entropy.to_bits());
            assert_eq!(a.kl_truth.map(f64::to_bits), b.kl_truth.map(f64::to_bits));
            assert_eq!(a.correct.map(f64::to_bits), b.correct.map(f64::to_bits));
            assert_eq!(
                a.classified.map(f64::to_bits),
                b.classified.map(f64::to_bits)
            );
            assert_eq!(a.observed, b.observed);
            assert_eq!(a.joint, b.joint);
        }
    }

    #[test]
    fn observed_accepts_only_true_false_one_zero_or_empty() {
        let text = csv_of(&[step((None, None, 1.0, None))]);
        let bad = text.replacen(",0,,,", ",0,,2,", 1);
        let err = csv::Reader::from_reader(bad.as_bytes())
            .deserialize::<StepRow>()
            .next()
            .unwrap()
            .unwrap_err();
        assert!(
            err.to_string()
                .contains("true (locked), false (free) or empty"),
            "{err}"
        );
        let err = csv::Reader::from_reader(text.replacen(",0,,,", ",0,,True,", 1).as_bytes())
            .deserialize::<StepRow>()
            .next()
            .unwrap()
            .unwrap_err();
        assert!(err.to_string().contains("string \"True\""), "{err}");
    }

    #[test]
    fn the_action_columns_are_written_and_read_back() {
        let mut row = step((None, None, 1.0, None));
        row.step = 1;
        row.joint = Some(1);
        row.observed = Some(true);
        row.config_before = Some("0100".into());
        row.moved = Some(true);
        row.position = Some(12.5);
        row.truly_locked = Some(false);
        row.map = Some("none;j0;none;j1+j2".into());
        let text = csv_of(std::slice::from_ref(&row));
        assert!(
            text.ends_with(",1,1,true,,,4,1,,c0100,true,12.5,false,none;j0;none;j1+j2\n"),
            "{text}"
        );
        assert_eq!(read_back::<StepRow>(&text), std::slice::from_ref(&row));
        // The spelling of files written before the configuration prefix and true/false, and
        // Rust's own `inf`, read back to the same row.
        let old = text.replace(
            ",true,,,4,1,,c0100,true,12.5,false,none;j0;none;j1+j2",
            ",1,,,4,1,,0100,1,12.5,0,-;0;-;1+2",
        );
        assert!(
            old.ends_with(",1,1,1,,,4,1,,0100,1,12.5,0,-;0;-;1+2\n"),
            "{old}"
        );
        assert_eq!(read_back::<StepRow>(&old), std::slice::from_ref(&row));
        let mut infinite = row.clone();
        infinite.kl_truth = Some(f64::INFINITY);
        let old = old.replace(",1,1,1,,,4,", ",1,1,1,inf,,4,");
        assert_eq!(read_back::<StepRow>(&old), [infinite]);
        // A configuration that is neither spelling is refused, with what one looks like.
        let bad = text.replace(",c0100,", ",c01x0,");
        let err = csv::Reader::from_reader(bad.as_bytes())
            .deserialize::<StepRow>()
            .next()
            .unwrap()
            .unwrap_err();
        assert!(err.to_string().contains("one 0/1 per joint"), "{err}");
    }

    #[test]
    fn a_file_without_the_added_columns_reads_back_with_them_empty() {
        let old = "lockbox,family,prior,strategy,trial,seed,step,joint,observed,kl_truth,correct,not_opened,entropy,classified\n\
                   serial-4,serial,uniform,maxce,3,7,1,2,1,,,4,1.5,\n";
        let back: Vec<StepRow> = read_back(old);
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].joint, Some(2));
        assert_eq!(back[0].entropy, 1.5);
        assert_eq!(
            (
                &back[0].config_before,
                back[0].moved,
                back[0].position,
                back[0].truly_locked,
                &back[0].map
            ),
            (&None, None, None, None, &None)
        );
    }

    #[test]
    fn moved_accepts_only_true_false_one_zero_or_empty() {
        let mut row = step((None, None, 1.0, None));
        row.moved = Some(false);
        let text = csv_of(&[row]).replace(",false,,,\n", ",2,,,\n");
        let err = csv::Reader::from_reader(text.as_bytes())
            .deserialize::<StepRow>()
            .next()
            .unwrap()
            .unwrap_err();
        assert!(
            err.to_string().contains("true (yes), false (no) or empty"),
            "{err}"
        );
    }

    #[test]
    fn roles_are_lowercase_words() {
        assert_eq!(Role::Strategy.name(), "strategy");
        assert_eq!(Role::Bound.name(), "bound");
    }
}
