//! Script priors: a script's `fn prior(ctx, j)` behind the [`Prior`] trait.
//!
//! The script returns `N+1` raw weights (index 0 = `I`, index `1 + k` = joint `k`); they are
//! checked here with the belief's own [`validated_weights`] so that a bad weight is reported with
//! the script's file and position, and handed on raw, so that the belief normalises them exactly
//! as it normalises a built-in prior's. Its `ctx` is the box's public description (as a
//! strategy's) and the script's parameters.

use std::path::Path;
use std::sync::Arc;

use rhai::{Engine, Map, INT};

use super::api::prior::ScriptPriorContext;
use super::convert::{describe, numbers};
use super::errors::{ScriptError, ScriptLoadError};
use super::host::engine::{self, Entry, Script, ScriptLimits};
use super::host::locate;
use super::output::{Moment, MomentGuard};
use super::params::{self, Params};
use crate::belief::prior::validated_weights;
use crate::belief::{Prior, PriorContext, PriorError};

/// What a prior script must define.
pub(crate) const PRIOR: Entry = Entry {
    name: "prior",
    params: 2,
    signature: "prior(ctx, j)",
    role: "prior",
};

/// A prior defined by a script's `fn prior(ctx, j)`.
pub struct ScriptPrior {
    script: Script,
    name: String,
    limits: ScriptLimits,
    params: Arc<Map>,
}

impl ScriptPrior {
    /// Loads the prior script at `path` (compiled once per thread and file version) with its declared
    /// parameters.
    pub fn load(path: &Path, limits: &ScriptLimits) -> Result<ScriptPrior, ScriptLoadError> {
        ScriptPrior::load_with(path, &Params::new(), limits)
    }

    /// Loads the prior script at `path` with parameters `given` (each one the script declares
    /// in `fn params()`).
    pub(crate) fn load_with(
        path: &Path,
        given: &Params,
        limits: &ScriptLimits,
    ) -> Result<ScriptPrior, ScriptLoadError> {
        let script = engine::load(path, limits)?;
        engine::require(&script, &PRIOR)?;
        let params = params::of_script(&script, given, limits)?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("script")
            .to_string();
        Ok(ScriptPrior {
            script,
            name,
            limits: *limits,
            params: Arc::new(params),
        })
    }

    /// The parameters the script runs with.
    pub fn params(&self) -> &Map {
        &self.params
    }

    fn unusable(&self, reason: String) -> PriorError {
        PriorError::Unusable {
            prior: self.script.shown.clone(),
            reason,
        }
    }
}

impl Prior for ScriptPrior {
    fn name(&self) -> &str {
        &self.name
    }

    fn weights(&mut self, ctx: &PriorContext, j: usize) -> Result<Vec<f64>, PriorError> {
        let _moment = MomentGuard::set(Moment::Prior(j));
        let script_ctx = ScriptPriorContext::new(Arc::new(ctx.clone()), self.params.clone());
        let run = |engine: &Engine, budget| {
            self.script
                .call(engine, budget, PRIOR.name, (script_ctx.clone(), j as INT))
        };
        let engine = engine::thread_engine(&self.limits);
        let value = run(&engine, self.limits.time_limit()).map_err(|err| {
            let trace = if locate::is_unpositioned_limit(&err) {
                let budget = locate::rerun_budget(&self.limits);
                locate::locate(&self.limits, |engine| run(engine, budget).map(|_| ()))
            } else {
                None
            };
            self.unusable(
                ScriptError::from_eval_traced(
                    &self.script.shown,
                    &err,
                    &self.limits,
                    trace.as_ref(),
                    true,
                )
                .to_string(),
            )
        })?;
        let label = self.script.entry_label(&PRIOR);
        let expected = ctx.n_hypotheses();
        let array = match value.as_array_ref() {
            Ok(array) => array.clone(),
            Err(_) => return Err(self.unusable(format!("{label} returned {} for joint {j}; it must return an array of {expected} weights, one per entry of ctx.hypotheses", describe(&value)))),
        };
        let weights =
            numbers(&array, &format!("{label}: the weights for joint {j}")).map_err(|err| {
                self.unusable(
                    ScriptError::from_eval(&self.script.shown, &err, &self.limits).message,
                )
            })?;
        // Checked with the script's position in the name; the raw weights go on unnormalised.
        validated_weights(&label, j, expected, weights.clone())?;
        Ok(weights)
    }
}
