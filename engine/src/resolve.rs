//! Turning the names users write (`maxce`, `oracle`, `strategies/mine.rhai`, `adversarial`)
//! into policies and priors: the one place that knows both the native catalogue and scripts.
//!
//! A spec that ends in `.rhai` or contains a path separator is a script path (relative to the
//! current directory); anything else is a native name. A policy is a strategy or a bound
//! ([`Role`]); only a bound is handed the truth, and only here. Scripts are compiled once per
//! thread and run on that thread's engine ([`crate::script::engine`]), so resolving per trial
//! inside a parallel sweep is cheap. Parameters ([`Params`]) go to scripts, which declare them;
//! a native strategy or prior takes none.

use std::path::Path;

use thiserror::Error;

use crate::belief::prior::{self, Prior, SizePenalised, BUILTIN_PRIORS};
use crate::bound::{self, NATIVE_BOUNDS};
use crate::script::{
    is_script_path, ParamValue, Params, ScriptLimits, ScriptLoadError, ScriptPrior, ScriptStrategy,
};
use crate::strategy::{self, catalogue, Plan, PlanParams, Role, Strategy};
use crate::truth::Truth;

/// A resolved policy: what decides, and whether it is a strategy or a bound.
pub struct Policy {
    /// The policy, driven like any strategy.
    pub strategy: Box<dyn Strategy + Send>,
    /// Strategy or bound.
    pub role: Role,
}

/// Why a strategy or prior name could not be resolved.
#[derive(Debug, Error)]
pub enum ResolveError {
    /// Neither a native strategy or bound nor a script path.
    #[error("unknown strategy {name:?}; known strategies: {known}, or a path to a strategy script (*.rhai)")]
    UnknownStrategy {
        /// The name as written.
        name: String,
        /// The names that are known, comma-separated.
        known: String,
    },
    /// Neither a built-in prior nor a script path.
    #[error("unknown prior {name:?}; known priors: {known}, or a path to a prior script (*.rhai)")]
    UnknownPrior {
        /// The name as written.
        name: String,
        /// The names that are known, comma-separated.
        known: String,
    },
    /// A script that could not be loaded: unreadable, a syntax error (file:line:column), or
    /// without the function its role needs.
    #[error(transparent)]
    Script(#[from] ScriptLoadError),
    /// A bad parameter of a built-in prior that takes parameters.
    #[error("prior {name:?}: {message}")]
    BuiltinParam {
        /// The prior's name.
        name: &'static str,
        /// What is wrong and what to do.
        message: String,
    },
    /// A bad parameter of a built-in strategy that takes parameters (`plan`).
    #[error("strategy {name:?}: {message}")]
    BuiltinStrategyParam {
        /// The strategy's name.
        name: &'static str,
        /// What is wrong and what to do.
        message: String,
    },
    /// Parameters given to a native strategy or prior.
    #[error("{kind} {name:?} is built in and takes no parameters (scripts declare theirs with fn params()); remove {given}")]
    NativeParams {
        /// `strategy` or `prior`.
        kind: &'static str,
        /// The name as written.
        name: String,
        /// The parameters given, comma-separated.
        given: String,
    },
    /// A bound asked for where the truth is unknown.
    #[error("{name:?} is a bound: it plans under the box's true mechanism, which this run does not have (give a layout whose rules are the truth, or use a strategy)")]
    BoundWithoutTruth {
        /// The name as written.
        name: String,
    },
}

/// The policy named `spec`: a native strategy or bound, or a script path; a script runs within
/// `limits`. `truth` is handed to a bound, and to nothing else; `None` when the truth is unknown
/// (a bound is then refused).
pub fn policy(
    spec: &str,
    truth: Option<&Truth>,
    limits: &ScriptLimits,
) -> Result<Policy, ResolveError> {
    policy_with(spec, &Params::new(), truth, limits)
}

/// The policy named `spec` given parameters `params` (a script's, which it must declare).
pub fn policy_with(
    spec: &str,
    params: &Params,
    truth: Option<&Truth>,
    limits: &ScriptLimits,
) -> Result<Policy, ResolveError> {
    let without_truth = || ResolveError::BoundWithoutTruth {
        name: spec.to_string(),
    };
    if is_script_path(spec) {
        let script = ScriptStrategy::load_with(Path::new(spec), params, limits)?;
        let role = script.role();
        let script = match role {
            Role::Strategy => script,
            Role::Bound => script.given_truth(truth.ok_or_else(without_truth)?),
        };
        return Ok(Policy {
            strategy: Box::new(script),
            role,
        });
    }
    if spec == PLAN {
        return Ok(Policy {
            strategy: Box::new(Plan::new(plan_params(params)?)),
            role: Role::Strategy,
        });
    }
    no_params("strategy", spec, params)?;
    if let Some(strategy) = strategy::native(spec) {
        return Ok(Policy {
            strategy,
            role: Role::Strategy,
        });
    }
    if NATIVE_BOUNDS.contains(&spec) {
        let truth = truth.ok_or_else(without_truth)?;
        return Ok(Policy {
            strategy: bound::native(spec, truth).expect("a listed bound"),
            role: Role::Bound,
        });
    }
    Err(ResolveError::UnknownStrategy {
        name: spec.to_string(),
        known: known_policies(),
    })
}

/// The native strategy that takes parameters.
const PLAN: &str = "plan";

/// The planner's parameters from `params` (numbers; the defaults for those not given).
fn plan_params(params: &Params) -> Result<PlanParams, ResolveError> {
    let mut plan = PlanParams::default();
    for (key, value) in params {
        let number = match value {
            ParamValue::Float(x) => Ok(*x),
            ParamValue::Int(i) => Ok(*i as f64),
            other => Err(format!("`{key}` must be a number, got {other:?}")),
        };
        number.and_then(|x| plan.set(key, x)).map_err(|message| {
            ResolveError::BuiltinStrategyParam {
                name: PLAN,
                message,
            }
        })?;
    }
    Ok(plan)
}

/// The native strategies and bounds, comma-separated, for messages.
fn known_policies() -> String {
    let bounds = NATIVE_BOUNDS.iter().map(|b| format!("{b} (a bound)"));
    catalogue::NATIVE
        .iter()
        .map(|s| s.name.to_string())
        .chain(bounds)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Refuses parameters for the built-in `spec`.
fn no_params(kind: &'static str, spec: &str, params: &Params) -> Result<(), ResolveError> {
    if params.is_empty() {
        return Ok(());
    }
    Err(ResolveError::NativeParams {
        kind,
        name: spec.to_string(),
        given: params.keys().cloned().collect::<Vec<_>>().join(", "),
    })
}

/// Whether `spec` names a strategy or a bound, checked without a box: a script is loaded (so a
/// missing file or a syntax error shows here), nothing is run but a script's declarations
/// (`fn bound()`, `fn untried_first()`, `fn params()`, against which `params` are checked).
pub(crate) fn role_of(
    spec: &str,
    params: &Params,
    limits: &ScriptLimits,
) -> Result<Role, ResolveError> {
    if is_script_path(spec) {
        return Ok(ScriptStrategy::load_with(Path::new(spec), params, limits)?.role());
    }
    if spec == PLAN {
        plan_params(params)?;
        return Ok(Role::Strategy);
    }
    no_params("strategy", spec, params)?;
    if catalogue::find(spec).is_some() {
        Ok(Role::Strategy)
    } else if NATIVE_BOUNDS.contains(&spec) {
        Ok(Role::Bound)
    } else {
        Err(ResolveError::UnknownStrategy {
            name: spec.to_string(),
            known: known_policies(),
        })
    }
}

/// The role of the policy `spec` and `params` canonical: each given parameter as the value
/// the script runs with (an integer given where the script declares a float is that float; a
/// parameter whose default is `()` keeps the value given), so that two spellings of one value
/// are one value, one label and one set of seeds. A native policy takes no parameters.
pub fn canonical_policy(
    spec: &str,
    params: &Params,
    limits: &ScriptLimits,
) -> Result<(Role, Params), ResolveError> {
    if is_script_path(spec) {
        let script = ScriptStrategy::load_with(Path::new(spec), params, limits)?;
        return Ok((script.role(), as_run(params, script.params())));
    }
    let role = role_of(spec, params, limits)?;
    if spec == PLAN {
        // The planner's parameters are numbers: `weight = 2` and `2.0` are one policy.
        return Ok((role, floats(params)));
    }
    Ok((role, Params::new()))
}

/// `params` with every whole number written as the float it is used as.
fn floats(params: &Params) -> Params {
    params
        .iter()
        .map(|(name, value)| match value {
            ParamValue::Int(i) => (name.clone(), ParamValue::Float(*i as f64)),
            other => (name.clone(), other.clone()),
        })
        .collect()
}

/// `params` of the prior `spec` canonical, as [`canonical_policy`] makes a policy's: a script's
/// as it runs with them, the size-penalised prior's `gamma` a float.
pub(crate) fn canonical_prior_params(
    spec: &str,
    params: &Params,
    limits: &ScriptLimits,
) -> Result<Params, ResolveError> {
    if is_script_path(spec) {
        let script = ScriptPrior::load_with(Path::new(spec), params, limits)?;
        return Ok(as_run(params, script.params()));
    }
    prior_with(spec, params, limits)?;
    Ok(floats(params))
}

/// Each of `given` as the script's merged parameters `run` hold it.
fn as_run(given: &Params, run: &rhai::Map) -> Params {
    given
        .iter()
        .map(|(name, value)| {
            let merged = run.get(name.as_str());
            let value = match (merged.and_then(|v| v.as_float().ok()), value) {
                (Some(x), ParamValue::Int(_)) => ParamValue::Float(x),
                _ => value.clone(),
            };
            (name.clone(), value)
        })
        .collect()
}

/// The prior named `spec`: a built-in name or a script path, with the default script limits.
pub fn prior(spec: &str) -> Result<Box<dyn Prior + Send>, ResolveError> {
    prior_with_limits(spec, &ScriptLimits::default())
}

/// The prior named `spec`; a script runs within `limits`.
pub fn prior_with_limits(
    spec: &str,
    limits: &ScriptLimits,
) -> Result<Box<dyn Prior + Send>, ResolveError> {
    prior_with(spec, &Params::new(), limits)
}

/// The prior named `spec` given parameters `params` (a script's, which it must declare); a
/// script runs within `limits`. Loading checks the name, the script and the parameters, and
/// computes no weights, so it also serves to check a prior before any trial.
pub fn prior_with(
    spec: &str,
    params: &Params,
    limits: &ScriptLimits,
) -> Result<Box<dyn Prior + Send>, ResolveError> {
    if is_script_path(spec) {
        return Ok(Box::new(ScriptPrior::load_with(
            Path::new(spec),
            params,
            limits,
        )?));
    }
    if spec == SizePenalised::NAME {
        return size_penalised(params);
    }
    no_params("prior", spec, params)?;
    prior::builtin(spec).ok_or_else(|| ResolveError::UnknownPrior {
        name: spec.to_string(),
        known: BUILTIN_PRIORS.join(", "),
    })
}

/// `size-penalised`, with its one parameter `gamma` (γ > 0, default 0.5).
fn size_penalised(params: &Params) -> Result<Box<dyn Prior + Send>, ResolveError> {
    let mut prior = SizePenalised::default();
    for (key, value) in params {
        let gamma = match (key.as_str(), value) {
            ("gamma", ParamValue::Float(x)) => *x,
            ("gamma", ParamValue::Int(i)) => *i as f64,
            _ => {
                return Err(ResolveError::BuiltinParam {
                    name: SizePenalised::NAME,
                    message: format!("`{key}` is not one of its parameters; it takes `gamma`"),
                })
            }
        };
        if !(gamma.is_finite() && gamma > 0.0) {
            return Err(ResolveError::BuiltinParam {
                name: SizePenalised::NAME,
                message: format!("`gamma` must be a positive number, got {gamma}"),
            });
        }
        prior.gamma = gamma;
    }
    Ok(Box::new(prior))
}

/// The name results files show for a strategy or prior spec: the file stem of a script path.
pub fn display_name(spec: &str) -> String {
    std::path::Path::new(spec)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(spec)
        .to_string()
}
