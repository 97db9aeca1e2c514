//! The design file of `lockbox design FILE` (docs/fitting.md, "Planning an experiment"): the
//! generators (a recovery file's tables), their true `β` and `ε`, and the candidate designs —
//! layout files, random boxes of a family and size, starting configurations — with the actions
//! per subject and the subjects per generator of the two stages.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use sha2::{Digest, Sha256};

use super::boxes::{draw, Family};
use super::{seed_of, DesignError};
use crate::config::Config;
use crate::fit::candidates_file::{expand, Entry, OneOrMany};
use crate::fit::Candidate;
use crate::layout::Layout;
use crate::script::{is_script_path, ScriptHost};
use lockbox_results::manifest::Shard;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    generators: Vec<Entry>,
    #[serde(default)]
    candidates: Option<Vec<Entry>>,
    beta: OneOrMany<f64>,
    epsilon: OneOrMany<f64>,
    seed: u64,
    actions: usize,
    subjects: usize,
    search_subjects: usize,
    #[serde(default = "five")]
    validate_top: usize,
    #[serde(default)]
    curve: Vec<usize>,
    #[serde(default)]
    layouts: Vec<String>,
    #[serde(default)]
    starts: Option<Vec<String>>,
    #[serde(default)]
    boxes: Vec<BoxTable>,
}

fn five() -> usize {
    5
}

/// One `[[boxes]]` table: `count` random boxes of a family and size.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxTable {
    family: String,
    joints: usize,
    #[serde(default)]
    two_to_one: usize,
    count: usize,
    seed: u64,
}

/// The most joints a generated box has: the design search simulates and replays every subject
/// on every box, and the belief grows with the square of the joints.
const MAX_GENERATED_JOINTS: usize = 12;

/// The most actions per subject (`actions` and every `curve` value): each subject's trial is
/// replayed step by step by every generator, and a validation subject's every step is kept in
/// memory for every candidate fitted to it. The shipped study uses 30 (60 on its curve).
pub const MAX_ACTIONS: usize = 10_000;

/// The most true parameter points (`beta` values × `epsilon` values): every generator's
/// likelihood of every subject is averaged over all of them. The shipped study has one.
pub const MAX_PARAMETER_POINTS: usize = 1_000;

/// The most designs (boxes × starts) a file may hold: every one is searched on
/// `search_subjects` subjects per generator. The shipped study has 243.
pub const MAX_DESIGNS: usize = 10_000;

/// The most subjects one stage may simulate (the search of one run or shard, or the
/// validation): each is held in memory until the stage ends. The shipped study's search has
/// 38,880.
pub const MAX_STAGE_SUBJECTS: u64 = 2_000_000;

/// The most replayed actions one run's (or one shard's) search may take — designs × generators
/// × `search_subjects` subjects, each replayed by every generator over its actions: about 100
/// times the shipped study's 9.3 million, a quarter of an hour on two cores. Past it a study is
/// refused with its size, before any work; `--shard I/N` divides it.
pub const MAX_SEARCH_WORK: u64 = 1_000_000_000;

/// The most fitted actions the validation may take — validated designs × their numbers of
/// actions × generators × `subjects` subjects, each fitted against every candidate: about 100
/// times the shipped study's one million, a quarter of an hour on two cores (the validation is
/// not sharded).
pub const MAX_VALIDATION_WORK: u64 = 100_000_000;

/// Where a design's box comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// A layout file, as the design file names it.
    File(String),
    /// A generated box: the table's description.
    Generated(String),
}

impl Origin {
    /// `shipped` or `generated`.
    pub fn kind(&self) -> &'static str {
        match self {
            Origin::File(_) => "file",
            Origin::Generated(_) => "generated",
        }
    }

    /// The path, or how the box was drawn.
    pub fn text(&self) -> &str {
        match self {
            Origin::File(t) | Origin::Generated(t) => t,
        }
    }
}

/// One candidate design: a box and where it starts.
#[derive(Clone, Debug)]
pub struct Design {
    /// The design's name: the layout's, with `@c…` when it starts elsewhere than the layout.
    pub name: String,
    /// The box, starting where the design starts.
    pub layout: Layout,
    /// The starting configuration as the file wrote it (`initial`: the layout's own).
    pub start: String,
    /// Where the box comes from.
    pub origin: Origin,
    /// A generated box's layout TOML (to save it beside the results).
    pub toml: Option<String>,
}

/// A design study, read from its file.
pub struct Study {
    /// The file, as named in messages and the manifest.
    pub source: String,
    /// SHA-256 of the file, every layout file it names and every script of its generators and
    /// candidates: what shards must agree on.
    pub hash: String,
    /// The generating models.
    pub generators: Vec<Candidate>,
    /// The models fitted to every validation subject (by default the generators).
    pub candidates: Vec<Candidate>,
    /// The true `β` values: each subject draws one uniformly.
    pub betas: Vec<f64>,
    /// The true `ε` values: each subject draws one uniformly.
    pub epsilons: Vec<f64>,
    /// The seed every subject's seed is mixed from.
    pub seed: u64,
    /// Actions per subject (one trial each).
    pub actions: usize,
    /// Subjects per generator in the validation (the experiment's group size).
    pub subjects: usize,
    /// Subjects per generator in the search.
    pub search_subjects: usize,
    /// How many of the search's best designs are validated.
    pub validate_top: usize,
    /// Actions per subject of the recovery-vs-actions curve (with `actions` among them).
    pub curve: Vec<usize>,
    /// Every candidate design: the layout files × starts, then the generated boxes × starts.
    pub designs: Vec<Design>,
}

impl Study {
    /// Reads the design file at `path`; layouts and scripts are relative to it, and its scripts
    /// run on `host`. Errors name the file and the key.
    pub fn load(path: &Path, host: &ScriptHost) -> Result<Study, DesignError> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| DesignError::new(format!("{source}: cannot read: {e}")))?;
        Study::parse(&text, &source, path.parent(), host)
    }

    /// Parses a design file's `text` (named `source`; relative paths from `base`).
    pub fn parse(
        text: &str,
        source: &str,
        base: Option<&Path>,
        host: &ScriptHost,
    ) -> Result<Study, DesignError> {
        let file: File =
            toml::from_str(text).map_err(|e| DesignError::new(format!("{source}: {e}")))?;
        let at = |e: String| DesignError::new(format!("{source}: {e}"));
        if file.actions == 0 || file.subjects == 0 || file.search_subjects == 0 {
            return Err(at(
                "actions, subjects and search_subjects must be at least 1".into(),
            ));
        }
        let betas = file.beta.values();
        let epsilons = file.epsilon.values();
        if betas.is_empty() || epsilons.is_empty() {
            return Err(at("beta and epsilon must not be empty".into()));
        }
        if betas.len().saturating_mul(epsilons.len()) > MAX_PARAMETER_POINTS {
            return Err(at(format!(
                "beta × epsilon = {} × {} true parameter points are more than the \
                 {MAX_PARAMETER_POINTS} a design study takes: every generator's likelihood of \
                 every subject is averaged over all of them",
                betas.len(),
                epsilons.len()
            )));
        }
        if let Some(b) = betas.iter().find(|b| !(b.is_finite() && **b >= 0.0)) {
            return Err(at(format!("beta = {b}: every true β must be a number ≥ 0")));
        }
        if let Some(e) = epsilons.iter().find(|e| !(**e > 0.0 && **e < 1.0)) {
            return Err(at(format!("epsilon = {e}: every true ε must be in (0, 1)")));
        }
        if let Some(a) = file.curve.iter().find(|a| **a == 0) {
            return Err(at(format!("curve = {a}: actions per subject must be ≥ 1")));
        }
        if let Some(a) = std::iter::once(&file.actions)
            .chain(&file.curve)
            .find(|a| **a > MAX_ACTIONS)
        {
            return Err(at(format!(
                "{a} actions per subject (actions or curve) is more than the {MAX_ACTIONS} a \
                 design study takes: every generator replays each subject's trial step by step"
            )));
        }
        let mut curve = file.curve.clone();
        curve.push(file.actions);
        curve.sort_unstable();
        curve.dedup();
        let generators = expand(&file.generators, source, "generators", base, host)?;
        let candidates = match &file.candidates {
            Some(entries) => expand(entries, source, "candidates", base, host)?,
            None => generators.clone(),
        };
        if generators.len() < 2 {
            return Err(at(
                "generators: a design tells generators apart, so it needs at least two".into(),
            ));
        }
        let starts = file
            .starts
            .clone()
            .unwrap_or_else(|| vec!["initial".into()]);
        if starts.is_empty() {
            return Err(at(
                "starts must not be empty (\"initial\": the layout's own)".into(),
            ));
        }
        // Counted before any box is drawn: a count of millions would draw for minutes.
        let boxes_listed = file
            .boxes
            .iter()
            .fold(file.layouts.len(), |n, b| n.saturating_add(b.count));
        let listed = boxes_listed.saturating_mul(starts.len());
        if listed > MAX_DESIGNS {
            return Err(at(format!(
                "{listed} designs ({boxes_listed} boxes × {} starts) are more than the \
                 {MAX_DESIGNS} a design file takes: every design is searched on \
                 search_subjects subjects per generator; lower the boxes' count or the starts",
                starts.len()
            )));
        }
        let mut hasher = Sha256::new();
        hasher.update(text.as_bytes());
        let mut boxes: Vec<(Layout, Origin, Option<String>)> = Vec::new();
        for written in &file.layouts {
            let path: PathBuf = match base {
                Some(b) if Path::new(written).is_relative() => b.join(written),
                _ => PathBuf::from(written),
            };
            let bytes = std::fs::read(&path).unwrap_or_default();
            hasher.update(&bytes);
            let layout = Layout::load(&path).map_err(|e| at(format!("layouts: {e}")))?;
            boxes.push((layout, Origin::File(written.clone()), None));
        }
        for (i, table) in file.boxes.iter().enumerate() {
            let at = |e: String| DesignError::new(format!("{source}: boxes[{i}]: {e}"));
            let family = Family::named(&table.family).ok_or_else(|| {
                at(format!(
                    "family = {:?}: use \"chain\" (each joint of the hidden order locked by \
                     the one before it) or \"tree\" (by any earlier one)",
                    table.family
                ))
            })?;
            if !(2..=MAX_GENERATED_JOINTS).contains(&table.joints) {
                return Err(at(format!(
                    "joints = {}: a generated box has 2 to {MAX_GENERATED_JOINTS} joints",
                    table.joints
                )));
            }
            if table.two_to_one >= table.joints {
                return Err(at(format!(
                    "two_to_one = {}: at most joints − 1 = {} joints can have a second locker \
                     (the first joint of the order has none)",
                    table.two_to_one,
                    table.joints - 1
                )));
            }
            if table.two_to_one > 0 && table.joints < 3 {
                return Err(at(format!(
                    "two_to_one = {}: a box of 2 joints has no joint left to be a second locker; \
                     give joints ≥ 3 or two_to_one = 0",
                    table.two_to_one
                )));
            }
            if table.count == 0 {
                return Err(at("count must be at least 1".into()));
            }
            for k in 0..table.count {
                let name = format!(
                    "{}{}-k{}-s{}-{k:03}",
                    family.name(),
                    table.joints,
                    table.two_to_one,
                    table.seed
                );
                let how = format!(
                    "family {}, {} joints, {} with two lockers, seed {}, box {k}",
                    family.name(),
                    table.joints,
                    table.two_to_one,
                    table.seed
                );
                let seed = seed_of(table.seed, 0, &name, 0, k);
                let drawn = draw(family, table.joints, table.two_to_one, seed, &name);
                let toml = drawn.to_toml(&format!("lockbox design, {how}"));
                boxes.push((drawn.layout(&how), Origin::Generated(how), Some(toml)));
            }
        }
        if boxes.is_empty() {
            return Err(at(
                "no designs: give layouts = [...] or at least one [[boxes]] table".into(),
            ));
        }
        let mut designs = Vec::new();
        for (layout, origin, toml) in boxes {
            for start in &starts {
                let (name, started) = if start == "initial" {
                    (layout.name().to_string(), layout.clone())
                } else {
                    let bits = lockbox_results::codec::config_bits(start)
                        .map_err(|e| at(format!("starts: {e}")))?;
                    if bits.len() != layout.n_joints() {
                        return Err(at(format!(
                            "starts: {start} gives {} joints, but {} has {}; give starts that \
                             fit every box, or \"initial\"",
                            bits.len(),
                            layout.name(),
                            layout.n_joints()
                        )));
                    }
                    let config = Config::from_open(bits.chars().map(|c| c == '1'));
                    (
                        format!("{}@{start}", layout.name()),
                        layout.starting_at(&config),
                    )
                };
                if designs.iter().any(|d: &Design| d.name == name) {
                    return Err(at(format!(
                        "the design {name} is listed twice (a layout named twice, or a start \
                         listed twice)"
                    )));
                }
                designs.push(Design {
                    name,
                    layout: started,
                    start: start.clone(),
                    origin: origin.clone(),
                    toml: toml.clone(),
                });
            }
        }
        // The generators' and candidates' scripts too: a script edited between two shards'
        // runs would otherwise merge searches of different models.
        let mut scripts: Vec<PathBuf> = generators
            .iter()
            .chain(&candidates)
            .flat_map(|c| {
                let prior = is_script_path(&c.prior_spec).then(|| PathBuf::from(&c.prior_spec));
                c.script.clone().into_iter().chain(prior)
            })
            .collect();
        scripts.sort();
        scripts.dedup();
        for script in &scripts {
            hasher.update(std::fs::read(script).unwrap_or_default());
        }
        let hash = hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        let study = Study {
            source: source.to_string(),
            hash,
            generators,
            candidates,
            betas,
            epsilons,
            seed: file.seed,
            actions: file.actions,
            subjects: file.subjects,
            search_subjects: file.search_subjects,
            validate_top: file.validate_top,
            curve,
            designs,
        };
        study.check_validation_size()?;
        Ok(study)
    }

    /// The search's size for `shard` (every design without one): the subjects it simulates
    /// and the actions its generators replay (each subject by every generator).
    pub fn search_size(&self, shard: Option<Shard>) -> (u64, u64) {
        let designs = (0..self.designs.len())
            .filter(|&d| shard.is_none_or(|s| s.owns(d)))
            .count() as u64;
        let k = self.generators.len() as u64;
        let subjects = designs
            .saturating_mul(k)
            .saturating_mul(self.search_subjects as u64);
        let work = subjects
            .saturating_mul(k)
            .saturating_mul(self.actions as u64);
        (subjects, work)
    }

    /// Refuses a search (of `shard`, or of every design) too large for one run, with its size,
    /// the limit and what to change; called before any subject is simulated.
    pub fn check_search_size(&self, shard: Option<Shard>) -> Result<(), DesignError> {
        let (subjects, work) = self.search_size(shard);
        let what = match shard {
            Some(s) => format!("shard {}/{} of the search", s.index, s.count),
            None => "the search".into(),
        };
        if subjects > MAX_STAGE_SUBJECTS || work > MAX_SEARCH_WORK {
            return Err(DesignError::new(format!(
                "{}: {what} would simulate {subjects} subjects (designs × {} generators × \
                 search_subjects = {}) and replay {work} actions (× generators × actions = {}), \
                 more than the {MAX_STAGE_SUBJECTS} subjects and {MAX_SEARCH_WORK} actions one \
                 run takes (about 100 times the shipped study, a quarter of an hour on two \
                 cores); lower search_subjects, actions or the designs, or run the search in \
                 more shards (--shard I/N)",
                self.source,
                self.generators.len(),
                self.search_subjects,
                self.actions
            )));
        }
        Ok(())
    }

    /// Refuses a validation too large for one run: at most `validate_top` designs and every
    /// layout file's at `actions`, and the best and the layout files' at every `curve` value,
    /// each on `subjects` subjects per generator fitted against every candidate.
    fn check_validation_size(&self) -> Result<(), DesignError> {
        let files = self
            .designs
            .iter()
            .filter(|d| matches!(d.origin, Origin::File(_)))
            .count() as u64;
        let validated = (self.validate_top.min(self.designs.len()) as u64).saturating_add(files);
        let curves = files.saturating_add(1);
        let curve_actions: u64 = self.curve.iter().map(|&a| a as u64).sum();
        let design_actions = validated
            .saturating_mul(self.actions as u64)
            .saturating_add(curves.saturating_mul(curve_actions));
        let points = validated.saturating_add(curves.saturating_mul(self.curve.len() as u64));
        let per_point = (self.generators.len() as u64).saturating_mul(self.subjects as u64);
        let subjects = points.saturating_mul(per_point);
        let work = design_actions
            .saturating_mul(per_point)
            .saturating_mul(self.candidates.len() as u64);
        if subjects > MAX_STAGE_SUBJECTS || work > MAX_VALIDATION_WORK {
            return Err(DesignError::new(format!(
                "{}: the validation would fit up to {subjects} subjects ({} generators × \
                 subjects = {} on each validated design and number of actions) over {work} \
                 actions (× {} candidates), more than the {MAX_STAGE_SUBJECTS} subjects and \
                 {MAX_VALIDATION_WORK} actions one run takes (about 100 times the shipped \
                 study, a quarter of an hour on two cores); lower subjects, validate_top, \
                 actions or the curve",
                self.source,
                self.generators.len(),
                self.subjects,
                self.candidates.len()
            )));
        }
        Ok(())
    }
}
