//! Script priors: a script's `fn prior(ctx, j)` behind the [`Prior`] trait.
//!
//! The script returns `N+1` raw weights (index 0 = `I`, index `1 + k` = joint `k`); they are
//! checked here with the belief's own [`validated_weights`] so that a bad weight is reported with
//! the script's file and position, and handed on raw, so that the belief normalises them exactly
//! as it normalises a built-in prior's.

use std::path::Path;
use std::sync::Arc;

use rhai::{Array, CallFnOptions, Dynamic, Engine, Scope, FLOAT, INT};

use super::convert::{describe, joint, location_array, numbers, ApiResult};
use super::engine::{self, Entry, Script, ScriptLimits};
use super::errors::{ScriptError, ScriptLoadError};
use super::locate;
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
}

/// `ctx` of a prior script: the box's size and joint locations.
#[derive(Clone)]
pub struct ScriptPriorContext {
    ctx: Arc<PriorContext>,
}

impl ScriptPrior {
    /// Loads the prior script at `path` (compiled once per thread).
    pub fn load(path: &Path, limits: &ScriptLimits) -> Result<ScriptPrior, ScriptLoadError> {
        let script = engine::load(path, limits, &PRIOR)?;
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("script")
            .to_string();
        Ok(ScriptPrior {
            script,
            name,
            limits: *limits,
        })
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
        let script_ctx = ScriptPriorContext {
            ctx: Arc::new(ctx.clone()),
        };
        let ast = self.script.ast.clone();
        let run = |engine: &Engine| {
            let options = CallFnOptions::new().eval_ast(false);
            engine.call_fn_with_options::<Dynamic>(
                options,
                &mut Scope::new(),
                &ast,
                PRIOR.name,
                (script_ctx.clone(), j as INT),
            )
        };
        let value = run(&engine::thread_engine(&self.limits)).map_err(|err| {
            let trace = if locate::is_unpositioned_limit(&err) {
                locate::locate(&self.limits, |engine| run(engine).map(|_| ()))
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
        let expected = ctx.n_joints + 1;
        let array = match value.as_array_ref() {
            Ok(array) => array.clone(),
            Err(_) => return Err(self.unusable(format!("{label} returned {} for joint {j}; it must return an array of N+1 = {expected} weights", describe(&value)))),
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

/// Registers the prior's `ctx`.
pub(crate) fn register(engine: &mut Engine) {
    engine
        .register_type_with_name::<ScriptPriorContext>("PriorContext")
        .register_get("n", |c: &mut ScriptPriorContext| c.ctx.n_joints as INT)
        .register_get("n_joints", |c: &mut ScriptPriorContext| {
            c.ctx.n_joints as INT
        })
        .register_get("locations", |c: &mut ScriptPriorContext| -> Array {
            location_array(&c.ctx.locations)
        })
        .register_fn(
            "distance",
            |c: &mut ScriptPriorContext, i: INT, k: INT| -> ApiResult<FLOAT> {
                let n = c.ctx.n_joints;
                Ok(c.ctx.distance(joint(i, n)?, joint(k, n)?))
            },
        );
}
