//! `manifest.json`: what a results folder holds, for every kind of folder the program writes.
//!
//! One [`Manifest`] value describes a folder of any kind ([`Kind`]): a sweep's (and a
//! replay's, which is a sweep's files made from recorded behaviour) is a [`SweepManifest`], a
//! fit's a [`FitManifest`], a recovery study's a [`RecoveryManifest`]. The engine writes every
//! manifest from these structs and every reader (a resumed sweep, `lockbox merge`, the report,
//! the check of where a command may write) reads them back into them, so no side spells a key
//! out on its own.
//!
//! A manifest names no kind: the files written before this type existed did not, and a new
//! file is byte for byte the old one. The kind is read from the keys each kind has always had:
//! a fit's and a recovery's `command` (`lockbox fit`, `lockbox fit --recover`), a replay's
//! `seed_derivation` ([`REPLAYED`]); anything else is a sweep's.
//!
//! ```
//! use lockbox_results::manifest::{Kind, Manifest};
//!
//! let text = r#"{"name": "s", "description": "", "lockboxes": [], "priors": [], "strategies": []}"#;
//! let manifest = Manifest::from_json(text).unwrap();
//! assert_eq!(manifest.kind(), Kind::Sweep);
//! assert_eq!(manifest.as_sweep().unwrap().name, "s");
//! ```

use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The `seed_derivation` of a replay's manifest: nothing was drawn.
pub const REPLAYED: &str = "none: recorded behaviour replayed (lockbox replay --out)";

/// The `command` of a fit's manifest.
pub const FIT_COMMAND: &str = "lockbox fit";

/// The `command` of a recovery study's manifest.
pub const RECOVERY_COMMAND: &str = "lockbox fit --recover";

/// The `command` of a design study's manifest.
pub const DESIGN_COMMAND: &str = "lockbox design";

/// The kinds of results folders, each written by one command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// `lockbox sweep` (and `merge`): steps.csv, trials.csv, manifest.json.
    Sweep,
    /// `lockbox replay --out`: a sweep's files, from recorded behaviour.
    Replay,
    /// `lockbox fit --out`: fits.csv, choices.csv, subjects.csv, manifest.json.
    Fit,
    /// `lockbox fit --recover --out`: recovery.csv, confusion.csv, manifest.json.
    Recovery,
    /// `lockbox design --out`: designs.csv, confusion.csv, curve.csv, manifest.json (a shard:
    /// search.csv, manifest.json).
    Design,
}

impl fmt::Display for Kind {
    /// As a sentence names the folder's contents: "a sweep's results".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Sweep => "a sweep's results",
            Kind::Replay => "a replay's results",
            Kind::Fit => "a fit's results",
            Kind::Recovery => "a recovery study's results",
            Kind::Design => "a design study's results",
        })
    }
}

/// The contents of a `manifest.json`, whatever folder it describes.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Manifest {
    /// A sweep's folder.
    Sweep(SweepManifest),
    /// A replay's folder: a sweep's keys, `seed_derivation` [`REPLAYED`].
    Replay(SweepManifest),
    /// A fit's folder.
    Fit(FitManifest),
    /// A recovery study's folder.
    Recovery(RecoveryManifest),
    /// A design study's folder.
    Design(DesignManifest),
}

/// Why a manifest could not be read: where in the text, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ManifestError {
    /// The line (from 1), 0 when the problem has no place.
    pub line: usize,
    /// The column (from 1), 0 when the problem has no place.
    pub column: usize,
    /// What is wrong, in words.
    pub problem: String,
}

impl fmt::Display for ManifestError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}, column {}: ", self.line, self.column)?;
        }
        f.write_str(&self.problem)
    }
}

impl std::error::Error for ManifestError {}

impl ManifestError {
    /// serde_json's error, its place taken out of the message into the fields.
    fn of(e: &serde_json::Error) -> ManifestError {
        let text = e.to_string();
        let place = format!(" at line {} column {}", e.line(), e.column());
        let message = text.strip_suffix(&place).unwrap_or(&text);
        let problem = match e.classify() {
            serde_json::error::Category::Data => message.to_string(),
            _ => format!("not valid JSON: {message}"),
        };
        ManifestError {
            line: e.line(),
            column: e.column(),
            problem,
        }
    }
}

impl Manifest {
    /// Reads a manifest's text; the error says where and what (a key missing, a value of the
    /// wrong type, text that is not JSON).
    pub fn from_json(text: &str) -> Result<Manifest, ManifestError> {
        let value: Value = serde_json::from_str(text).map_err(|e| ManifestError::of(&e))?;
        let kind = Self::kind_of(&value)?;
        // Read again from the text, not the value, so that an error has its line and column.
        let typed = |e: serde_json::Error| ManifestError::of(&e);
        Ok(match kind {
            Kind::Sweep => Manifest::Sweep(serde_json::from_str(text).map_err(typed)?),
            Kind::Replay => Manifest::Replay(serde_json::from_str(text).map_err(typed)?),
            Kind::Fit => Manifest::Fit(serde_json::from_str(text).map_err(typed)?),
            Kind::Recovery => Manifest::Recovery(serde_json::from_str(text).map_err(typed)?),
            Kind::Design => Manifest::Design(serde_json::from_str(text).map_err(typed)?),
        })
    }

    /// The kind of folder a manifest's keys describe (see the module's documentation).
    fn kind_of(value: &Value) -> Result<Kind, ManifestError> {
        let Value::Object(map) = value else {
            return Err(ManifestError {
                line: 0,
                column: 0,
                problem: "expected a JSON object at the top level".into(),
            });
        };
        match map.get("command") {
            Some(Value::String(c)) if c == FIT_COMMAND => Ok(Kind::Fit),
            Some(Value::String(c)) if c == RECOVERY_COMMAND => Ok(Kind::Recovery),
            Some(Value::String(c)) if c == DESIGN_COMMAND => Ok(Kind::Design),
            Some(other) => Err(ManifestError {
                line: 0,
                column: 0,
                problem: format!(
                    "key `command`: {other} is not a command that writes results folders \
                     (\"{FIT_COMMAND}\", \"{RECOVERY_COMMAND}\" or \"{DESIGN_COMMAND}\"; a sweep's \
                     manifest has none)"
                ),
            }),
            None if map.get("seed_derivation").and_then(Value::as_str) == Some(REPLAYED) => {
                Ok(Kind::Replay)
            }
            None => Ok(Kind::Sweep),
        }
    }

    /// The kind of folder this manifest describes.
    pub fn kind(&self) -> Kind {
        match self {
            Manifest::Sweep(_) => Kind::Sweep,
            Manifest::Replay(_) => Kind::Replay,
            Manifest::Fit(_) => Kind::Fit,
            Manifest::Recovery(_) => Kind::Recovery,
            Manifest::Design(_) => Kind::Design,
        }
    }

    /// A sweep's or a replay's manifest (their files are read alike); `None` for the others.
    pub fn as_sweep(&self) -> Option<&SweepManifest> {
        match self {
            Manifest::Sweep(m) | Manifest::Replay(m) => Some(m),
            Manifest::Fit(_) | Manifest::Recovery(_) | Manifest::Design(_) => None,
        }
    }

    /// [`Manifest::as_sweep`], by value.
    pub fn into_sweep(self) -> Option<SweepManifest> {
        match self {
            Manifest::Sweep(m) | Manifest::Replay(m) => Some(m),
            Manifest::Fit(_) | Manifest::Recovery(_) | Manifest::Design(_) => None,
        }
    }

    /// The manifest as the file holds it: pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest always serialises");
        text.push('\n');
        text
    }
}

impl<'de> Deserialize<'de> for Manifest {
    /// Any manifest, its kind read from its keys (see the module's documentation).
    /// [`Manifest::from_json`] reads the same and places its errors in the text.
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Manifest, D::Error> {
        use serde::de::Error;
        let value = Value::deserialize(deserializer)?;
        let kind = Manifest::kind_of(&value).map_err(D::Error::custom)?;
        let typed = |e: serde_json::Error| D::Error::custom(e);
        Ok(match kind {
            Kind::Sweep => Manifest::Sweep(serde_json::from_value(value).map_err(typed)?),
            Kind::Replay => Manifest::Replay(serde_json::from_value(value).map_err(typed)?),
            Kind::Fit => Manifest::Fit(serde_json::from_value(value).map_err(typed)?),
            Kind::Recovery => Manifest::Recovery(serde_json::from_value(value).map_err(typed)?),
            Kind::Design => Manifest::Design(serde_json::from_value(value).map_err(typed)?),
        })
    }
}

/// Parameter values by name, as a manifest lists them (`{"c": 0.1}`): JSON values, written as
/// the engine's parameters serialise.
pub type ManifestParams = BTreeMap<String, Value>;

/// One lockbox as a sweep's manifest lists it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifestLockbox {
    /// Layout name.
    pub name: String,
    /// Layout family.
    pub family: String,
    /// The file it was loaded from, as the sweep named it (always written; a reader does
    /// without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// Number of joints (always written; a reader does without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joints: Option<usize>,
}

/// Which part of a sweep a folder holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (0-based `I`, as Slurm's `--array=0-(N-1)` numbers tasks).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (i, n) = text.split_once('/').ok_or_else(|| {
            format!("shard {text:?}: write I/N, e.g. 0/4 for the first of four shards")
        })?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("shard {text:?}: {i:?} is not a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("shard {text:?}: {n:?} is not a whole number"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {text:?}: need 0 ≤ I < N (shards are numbered from 0)"
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether the trial at `ordinal` belongs to this shard (round robin, so that every shard
    /// gets a similar mix of cheap and expensive strategies).
    pub fn owns(&self, ordinal: usize) -> bool {
        ordinal % self.count == self.index
    }
}

/// The manifest of a sweep's folder (and of a replay's). `name`, `description`, `lockboxes`,
/// `priors` and `strategies` are required; the other keys read as empty (or 0) when a file
/// lacks them, as hand-made folders and other tools' do — the engine always writes them all.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepManifest {
    /// The sweep's name.
    pub name: String,
    /// The sweep's description.
    pub description: String,
    /// The `lockbox` crate version that wrote the results.
    #[serde(default)]
    pub engine_version: String,
    /// SHA-256 of the sweep file and every layout and script it uses (empty for a replay).
    #[serde(default)]
    pub sweep_hash: String,
    /// The sweep seed.
    #[serde(default)]
    pub seed: u64,
    /// Trials per lockbox × prior × strategy.
    #[serde(default)]
    pub trials: usize,
    /// Actions per trial.
    #[serde(default)]
    pub steps: usize,
    /// α of the cells' Beta prior.
    #[serde(default)]
    pub alpha: f64,
    /// β of the cells' Beta prior (= α).
    #[serde(default)]
    pub beta: f64,
    /// The lockboxes, in canonical order.
    pub lockboxes: Vec<ManifestLockbox>,
    /// Prior names as results show them, in canonical order.
    pub priors: Vec<String>,
    /// Belief-model labels as results show them (their `model` column), in canonical order;
    /// empty, and left out, when the sweep has no model axis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub models: Vec<String>,
    /// Every switch of each model of [`SweepManifest::models`], as `key=value`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub model_switches: Vec<Vec<String>>,
    /// Strategy names as results show them, in canonical order.
    pub strategies: Vec<String>,
    /// Prior specs as resolved (names or script paths).
    #[serde(default)]
    pub prior_specs: Vec<String>,
    /// Strategy specs as resolved.
    #[serde(default)]
    pub strategy_specs: Vec<String>,
    /// The parameters each prior is given (left out when none is).
    #[serde(default, skip_serializing_if = "no_params")]
    pub prior_params: Vec<ManifestParams>,
    /// The parameters each strategy is given (left out when none is).
    #[serde(default, skip_serializing_if = "no_params")]
    pub strategy_params: Vec<ManifestParams>,
    /// How each trial's seeds derive from the sweep seed.
    #[serde(default)]
    pub seed_derivation: String,
    /// The shard this folder holds, or `None` for a whole sweep.
    #[serde(default)]
    pub shard: Option<Shard>,
}

/// Whether no entry has parameters (the manifest then leaves the key out, as before parameters
/// existed).
pub fn no_params(params: &[ManifestParams]) -> bool {
    params.iter().all(BTreeMap::is_empty)
}

impl SweepManifest {
    /// The canonical position of a trial given by its labels, or `None` if it is not part of
    /// this sweep: lockbox, prior, model, strategy, trial, each in the manifest's order.
    ///
    /// `model` is the row's `model` column: `None` exactly when the sweep has no model axis.
    pub fn ordinal(
        &self,
        lockbox: &str,
        prior: &str,
        model: Option<&str>,
        strategy: &str,
        trial: usize,
    ) -> Option<usize> {
        let l = self.lockboxes.iter().position(|x| x.name == lockbox)?;
        let p = self.priors.iter().position(|x| x == prior)?;
        let m = match model {
            None if self.models.is_empty() => 0,
            Some(model) => self.models.iter().position(|x| x == model)?,
            None => return None,
        };
        let s = self.strategies.iter().position(|x| x == strategy)?;
        (trial < self.trials).then(|| {
            (((l * self.priors.len() + p) * self.n_models() + m) * self.strategies.len() + s)
                * self.trials
                + trial
        })
    }

    /// Number of belief models: 1 without a model axis.
    pub fn n_models(&self) -> usize {
        self.models.len().max(1)
    }

    /// Number of trials in the whole sweep.
    pub fn total_trials(&self) -> usize {
        self.lockboxes.len()
            * self.priors.len()
            * self.n_models()
            * self.strategies.len()
            * self.trials
    }

    /// The manifest as the file holds it: pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest always serialises");
        text.push('\n');
        text
    }
}

/// A layout as a fit's or a recovery's manifest lists it. (Fields in name order, as these
/// files have always listed them.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifestLayout {
    /// Number of joints.
    pub joints: usize,
    /// Layout name.
    pub name: String,
    /// The file it was loaded from.
    pub path: String,
}

/// The manifest of `lockbox fit --out DIR`: what was fitted to what. (Fields in name order:
/// the order the file has always listed them in.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitManifest {
    /// Every candidate's name.
    pub candidates: Vec<String>,
    /// The candidates file.
    pub candidates_file: String,
    /// Recorded choices fitted.
    pub choices: usize,
    /// [`FIT_COMMAND`].
    pub command: String,
    /// The data files.
    pub data: Vec<String>,
    /// The `lockbox` crate version.
    pub engine_version: String,
    /// The layout the data were recorded on.
    pub lockbox: ManifestLayout,
    /// Whether each subject was fitted on its own too.
    pub per_subject: bool,
    /// Subjects in the data.
    pub subjects: usize,
    /// Threads the fit ran on.
    pub threads: usize,
    /// Recorded trials.
    pub trials: usize,
    /// Seconds the fit took.
    pub wall_time_seconds: f64,
}

/// How many subjects of one layout a recovery assigned to their generating model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecoveredLayout {
    /// Subjects whose rank-1 candidate is their generator.
    pub assigned_to_generator: usize,
    /// The layout's name.
    pub layout: String,
    /// Subjects simulated on it.
    pub subjects: usize,
}

/// The manifest of `lockbox fit --recover FILE --out DIR`. (Fields in name order, as the file
/// has always listed them.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecoveryManifest {
    /// The generators' inverse temperatures.
    pub beta: Vec<f64>,
    /// Every candidate's name.
    pub candidates: Vec<String>,
    /// [`RECOVERY_COMMAND`].
    pub command: String,
    /// Per layout, the subjects assigned to their generator.
    pub correct: Vec<RecoveredLayout>,
    /// The `lockbox` crate version.
    pub engine_version: String,
    /// The generators' lapse rates.
    pub epsilon: Vec<f64>,
    /// Every generator's name.
    pub generators: Vec<String>,
    /// The layouts.
    pub layouts: Vec<ManifestLayout>,
    /// The recovery file.
    pub recovery_file: String,
    /// Its seed.
    pub seed: u64,
    /// How each subject's seed derives from it.
    pub seed_derivation: String,
    /// Actions per trial.
    pub steps: usize,
    /// Subjects simulated in all.
    pub subjects: usize,
    /// Subjects per generator, β and ε.
    pub subjects_per_point: usize,
    /// Threads the recovery ran on.
    pub threads: usize,
    /// Trials per subject.
    pub trials: usize,
    /// Seconds it took.
    pub wall_time_seconds: f64,
}

/// The manifest of `lockbox design FILE --out DIR` (and of one of its shards).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignManifest {
    /// [`DESIGN_COMMAND`].
    pub command: String,
    /// The design file.
    pub design_file: String,
    /// SHA-256 of the design file and the layout files it names: shards must agree on it.
    pub design_hash: String,
    /// The `lockbox` crate version.
    pub engine_version: String,
    /// The file's seed.
    pub seed: u64,
    /// How each subject's seed derives from it.
    pub seed_derivation: String,
    /// Every generator's name.
    pub generators: Vec<String>,
    /// Every candidate's name (fitted in the validation).
    pub candidates: Vec<String>,
    /// The generators' true inverse temperatures (each subject draws one).
    pub beta: Vec<f64>,
    /// The generators' true lapse rates (each subject draws one).
    pub epsilon: Vec<f64>,
    /// Actions per subject.
    pub actions: usize,
    /// Subjects per generator in the validation.
    pub subjects: usize,
    /// Subjects per generator in the search.
    pub search_subjects: usize,
    /// The search's best designs validated.
    pub validate_top: usize,
    /// Actions per subject of the recovery-vs-actions curve.
    pub curve: Vec<usize>,
    /// Designs in the file.
    pub designs: usize,
    /// Of them, from layout files.
    pub designs_from_files: usize,
    /// Of them, generated boxes.
    pub designs_generated: usize,
    /// The shard this folder holds (its search only), or `None` for the whole study.
    pub shard: Option<Shard>,
    /// The search's best design (`None` in a shard).
    pub best: Option<String>,
    /// Its held-out recovery at `actions` (`None` in a shard).
    pub best_recovery: Option<f64>,
    /// Threads it ran on.
    pub threads: usize,
    /// Seconds it took.
    pub wall_time_seconds: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(name: &str) -> SweepManifest {
        SweepManifest {
            name: name.into(),
            description: "d".into(),
            engine_version: "0.2.0".into(),
            sweep_hash: "abc".into(),
            seed: 1,
            trials: 2,
            steps: 3,
            alpha: 0.1,
            beta: 0.1,
            lockboxes: vec![ManifestLockbox {
                name: "serial-4".into(),
                family: "serial".into(),
                path: Some("lockboxes/serial-4.toml".into()),
                joints: Some(4),
            }],
            priors: vec!["uniform".into(), "adversarial".into()],
            models: Vec::new(),
            model_switches: Vec::new(),
            strategies: vec!["random".into(), "ucb(c=2.0)".into(), "oracle".into()],
            prior_specs: vec!["uniform".into(), "adversarial".into()],
            strategy_specs: vec!["random".into(), "ucb.rhai".into(), "oracle".into()],
            prior_params: Vec::new(),
            strategy_params: vec![
                BTreeMap::new(),
                BTreeMap::from([("c".to_string(), serde_json::json!(2.0))]),
                BTreeMap::new(),
            ],
            seed_derivation: "splitmix64".into(),
            shard: None,
        }
    }

    #[test]
    fn a_sweep_manifest_writes_the_keys_in_their_order_and_reads_back() {
        let m = sweep("s");
        let text = m.to_json();
        // The order of the file (docs/results-format.md); empty `models` and `prior_params`
        // left out, `shard` written as null, a float parameter keeps its point.
        let keys: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("  \""))
            .map(|l| l.trim().split('"').nth(1).unwrap())
            .collect();
        assert_eq!(
            keys,
            [
                "name",
                "description",
                "engine_version",
                "sweep_hash",
                "seed",
                "trials",
                "steps",
                "alpha",
                "beta",
                "lockboxes",
                "priors",
                "strategies",
                "prior_specs",
                "strategy_specs",
                "strategy_params",
                "seed_derivation",
                "shard"
            ]
        );
        assert!(text.contains("\"c\": 2.0"), "{text}");
        assert!(text.ends_with("\"shard\": null\n}\n"), "{text}");
        let back = Manifest::from_json(&text).unwrap();
        assert_eq!(back, Manifest::Sweep(m.clone()));
        assert_eq!(back.to_json(), text);
        let via_serde: Manifest = serde_json::from_str(&text).unwrap();
        assert_eq!(via_serde, back);
    }

    #[test]
    fn the_kind_comes_from_the_keys_each_kind_has() {
        let mut replay = sweep("r");
        replay.seed_derivation = REPLAYED.into();
        let text = replay.to_json();
        assert_eq!(Manifest::from_json(&text).unwrap().kind(), Kind::Replay);
        let fit = FitManifest {
            candidates: vec!["maxce".into()],
            candidates_file: "c.toml".into(),
            choices: 10,
            command: FIT_COMMAND.into(),
            data: vec!["d.csv".into()],
            engine_version: "0.2.0".into(),
            lockbox: ManifestLayout {
                joints: 4,
                name: "serial-4".into(),
                path: "lockboxes/serial-4.toml".into(),
            },
            per_subject: false,
            subjects: 2,
            threads: 1,
            trials: 3,
            wall_time_seconds: 0.5,
        };
        let text = Manifest::Fit(fit.clone()).to_json();
        assert_eq!(text, serde_json::to_string_pretty(&fit).unwrap() + "\n");
        assert_eq!(Manifest::from_json(&text).unwrap(), Manifest::Fit(fit));
        assert!(Manifest::from_json(&text).unwrap().as_sweep().is_none());
        let text = r#"{"command": "lockbox fit --recover", "beta": []}"#;
        let err = Manifest::from_json(text).unwrap_err();
        assert!(err.problem.starts_with("missing field"), "{err}");
        let err = Manifest::from_json(r#"{"command": "lockbox run"}"#).unwrap_err();
        assert!(err.problem.contains("not a command"), "{err}");
    }

    #[test]
    fn a_design_manifest_reads_back_as_a_design_and_a_shard_keeps_its_shard() {
        let design = DesignManifest {
            command: DESIGN_COMMAND.into(),
            design_file: "scripts/design.toml".into(),
            design_hash: "ab".into(),
            engine_version: "0.2.0".into(),
            seed: 24,
            seed_derivation: "splitmix64".into(),
            generators: vec!["random".into(), "expert".into()],
            candidates: vec!["random".into(), "expert".into()],
            beta: vec![4.0],
            epsilon: vec![0.1],
            actions: 30,
            subjects: 20,
            search_subjects: 5,
            validate_top: 5,
            curve: vec![10, 30],
            designs: 3,
            designs_from_files: 1,
            designs_generated: 2,
            shard: Some(Shard { index: 1, count: 2 }),
            best: None,
            best_recovery: None,
            threads: 2,
            wall_time_seconds: 1.5,
        };
        let text = Manifest::Design(design.clone()).to_json();
        let back = Manifest::from_json(&text).unwrap();
        assert_eq!(back.kind(), Kind::Design);
        assert_eq!(back, Manifest::Design(design));
        assert!(back.as_sweep().is_none());
        assert_eq!(Kind::Design.to_string(), "a design study's results");
    }

    #[test]
    fn a_hand_made_manifest_needs_only_the_keys_a_reader_relies_on() {
        let text = r#"{"name":"h","description":"","lockboxes":[{"name":"box","family":"serial"}],
            "priors":["uniform"],"strategies":["maxce"]}"#;
        let m = Manifest::from_json(text).unwrap().into_sweep().unwrap();
        assert_eq!(m.lockboxes[0].joints, None);
        assert_eq!(m.shard, None);
        let err =
            Manifest::from_json(r#"{"name":"x","description":"","lockboxes":[],"strategies":[]}"#)
                .unwrap_err();
        assert_eq!(
            (err.line, err.problem.as_str()),
            (1, "missing field `priors`")
        );
        let err = Manifest::from_json("{\n  \"name\": \"x\",\n  oops\n}").unwrap_err();
        assert_eq!((err.line, err.column), (3, 3));
        assert!(
            err.to_string()
                .starts_with("line 3, column 3: not valid JSON"),
            "{err}"
        );
        let err = Manifest::from_json("{\"name\": 3}").unwrap_err();
        assert!(
            err.problem.starts_with("invalid type: integer `3`"),
            "{err}"
        );
        assert_eq!(Manifest::from_json("[1]").unwrap_err().line, 0);
    }

    #[test]
    fn ordinals_follow_the_canonical_order_and_shards_split_them() {
        let m = sweep("s");
        // 1 lockbox × 2 priors × 1 model × 3 strategies × 2 trials = 12; (adversarial,
        // oracle, trial 1) is the last: ((0·2 + 1)·1 + 0)·3 + 2 = 5, times 2 trials, + 1 = 11.
        assert_eq!(m.total_trials(), 12);
        assert_eq!(
            m.ordinal("serial-4", "adversarial", None, "oracle", 1),
            Some(11)
        );
        assert_eq!(m.ordinal("serial-4", "uniform", None, "random", 0), Some(0));
        assert_eq!(
            m.ordinal("serial-4", "uniform", Some("exact"), "random", 0),
            None
        );
        assert_eq!(m.ordinal("serial-4", "uniform", None, "random", 2), None);
        let shard = Shard::parse("1/3").unwrap();
        let owned: Vec<usize> = (0..12).filter(|&o| shard.owns(o)).collect();
        assert_eq!(owned, [1, 4, 7, 10]);
        assert!(Shard::parse("3/3").is_err() && Shard::parse("x").is_err());
    }
}
