//! The validated plan of a sweep: every key checked and every grid expanded, before any file
//! the sweep names (a layout, a script) is read.

use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use super::entries::{entry_policies, parents_axis, SweepEntry};
use super::models::{parse_models, SweepModel};
use super::raw::RawSweep;
use super::{SweepError, MAX_STEPS};
use crate::belief::BetaPrior;
use crate::script::ScriptLimits;
use crate::sim::DetectionMode;
use crate::toml_position::Locator;

/// One policy a `priors` or `strategies` entry asks for, with the span of its entry (grids give
/// several per entry).
pub(super) struct Planned {
    /// Where the entry is written, for errors.
    pub(super) span: Range<usize>,
    /// The policy.
    pub(super) entry: SweepEntry,
}

/// A sweep file with every key checked: what remains is to read the files it names.
pub(super) struct SweepPlan {
    /// The folder name of its results.
    pub(super) name: String,
    /// What it is for.
    pub(super) description: String,
    /// Trials per combination, and where the key is written (for the size check).
    pub(super) trials: Spanned<usize>,
    /// Actions per trial.
    pub(super) steps: usize,
    /// The sweep seed.
    pub(super) seed: u64,
    /// α = β of the cells' Beta prior, and that prior.
    pub(super) alpha: f64,
    pub(super) beta: BetaPrior,
    /// How the simulated robot perceives a lock.
    pub(super) detection: DetectionMode,
    /// Limits of every script call.
    pub(super) limits: ScriptLimits,
    /// The layout paths and globs, as written (relative to the sweep file), at least one.
    pub(super) lockboxes: Vec<Spanned<String>>,
    /// The robot's address and its reply timeout, when trials run on a robot.
    pub(super) robot: Option<(Spanned<String>, Option<Spanned<f64>>)>,
    /// The priors and strategies, grids expanded, script paths resolved against the sweep file.
    pub(super) priors: Vec<Planned>,
    pub(super) strategies: Vec<Planned>,
    /// The values of `parents`.
    pub(super) parents: Vec<usize>,
    /// The belief models, and whether the file lists them (then results have a `model` column).
    pub(super) models: Vec<SweepModel>,
    pub(super) model_axis: bool,
}

/// Checks every key of `raw` (read from a file in `base`) that needs no other file.
pub(super) fn validate(
    raw: RawSweep,
    base: &Path,
    loc: &Locator<SweepError>,
) -> Result<SweepPlan, SweepError> {
    let invalid = |span: Range<usize>, message: String| loc.error(span, message);
    let name = raw.name.get_ref().trim().to_string();
    if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
        return Err(invalid(
            raw.name.span(),
            format!("key `name`: {name:?} must be a plain folder name (results go to out/<name>/)"),
        ));
    }
    let positive = |value: &Spanned<i64>, key: &str| -> Result<usize, SweepError> {
        let v = *value.get_ref();
        if v < 1 {
            return Err(invalid(
                value.span(),
                format!("key `{key}`: must be a whole number ≥ 1, got {v}"),
            ));
        }
        Ok(v as usize)
    };
    let trials = Spanned::new(raw.trials.span(), positive(&raw.trials, "trials")?);
    let mut limits = ScriptLimits::default();
    if let Some(ops) = &raw.max_operations {
        limits.max_operations = positive(ops, "max_operations")? as u64;
    }
    if let Some(seconds) = &raw.max_seconds {
        limits.max_seconds = ScriptLimits::check_seconds(*seconds.get_ref())
            .map_err(|e| invalid(seconds.span(), format!("key `max_seconds`: {e}")))?;
    }
    let steps = positive(&raw.steps, "steps")?;
    if steps > MAX_STEPS {
        return Err(invalid(
            raw.steps.span(),
            format!(
                "key `steps`: {steps} actions per trial is more than the {MAX_STEPS} a trial \
                 may take (its rows are kept in memory until it ends); use fewer steps"
            ),
        ));
    }
    let alpha = *raw.alpha.get_ref();
    let beta = BetaPrior::symmetric(alpha)
        .map_err(|e| invalid(raw.alpha.span(), format!("key `alpha`: {e}")))?;
    let detection = match (&raw.detection, &raw.threshold) {
        (None, None) => DetectionMode::default(),
        (mode, threshold) => {
            let span = mode
                .as_ref()
                .map(|m| m.span())
                .or(threshold.as_ref().map(|t| t.span()))
                .unwrap_or(0..0);
            let mode = mode.as_ref().map_or("force", |m| m.get_ref().as_str());
            DetectionMode::parse(mode, threshold.as_ref().map(|t| *t.get_ref()))
                .map_err(|e| invalid(span, format!("keys `detection`/`threshold`: {e}")))?
        }
    };
    if raw.lockboxes.get_ref().is_empty() {
        return Err(invalid(
            raw.lockboxes.span(),
            "key `lockboxes`: name at least one layout file or glob".into(),
        ));
    }
    let robot = match (raw.robot, raw.robot_timeout) {
        (None, Some(t)) => {
            let message = "key `robot_timeout`: there is no `robot`; give one, or drop the timeout";
            return Err(invalid(t.span(), message.into()));
        }
        (None, None) => None,
        (Some(address), timeout) => Some((address, timeout)),
    };
    let priors = planned(&raw.priors, "priors", base, &invalid)?;
    let strategies = planned(&raw.strategies, "strategies", base, &invalid)?;
    let (models, model_axis) = match &raw.models {
        None => (vec![SweepModel::exact()], false),
        Some(list) => (
            parse_models(list.get_ref(), list.span())
                .map_err(|(span, message)| invalid(span, message))?,
            true,
        ),
    };
    let parents = parents_axis(raw.parents.as_ref(), &invalid)?;
    Ok(SweepPlan {
        name,
        description: raw.description.trim().to_string(),
        trials,
        steps,
        seed: raw.seed,
        alpha,
        beta,
        detection,
        limits,
        lockboxes: raw.lockboxes.into_inner(),
        robot,
        priors,
        strategies,
        parents,
        models,
        model_axis,
    })
}

/// The policies of the `key` list, grids expanded, each with its entry's span.
fn planned(
    list: &Spanned<Vec<Spanned<toml::Value>>>,
    key: &str,
    base: &Path,
    invalid: &impl Fn(Range<usize>, String) -> SweepError,
) -> Result<Vec<Planned>, SweepError> {
    if list.get_ref().is_empty() {
        return Err(invalid(
            list.span(),
            format!("key `{key}`: name at least one"),
        ));
    }
    let mut out = Vec::new();
    for entry in list.get_ref() {
        let expanded = entry_policies(entry.get_ref(), base)
            .map_err(|message| invalid(entry.span(), format!("key `{key}`: {message}")))?;
        out.extend(expanded.into_iter().map(|policy| Planned {
            span: entry.span(),
            entry: policy,
        }));
    }
    Ok(out)
}
