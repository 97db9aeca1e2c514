//! The planner's building blocks for scripts (docs/model.md §3, *the planner*): the goal status,
//! the planner's own planning belief, its branch weights, mechanisms sampled from a belief or
//! its most probable one, and their relaxed opening distance. Each is the function the native
//! `plan` calls, so a script planner (`strategies/plan.rhai`) reads the same numbers; hypothetical
//! steps at a configuration are `b.at(c).outcomes(j)` (`belief`).
//!
//! - `ctx.ever_open`: the joints that have been open so far (a `Config`); `ctx.solved(opened)`:
//!   whether every goal is open in `opened`.
//! - `ctx.planning_belief(params)`: the trial's readings under the planner's own prior and Beta
//!   prior (its `trust`, `locality`, `stuck` and `optimism` read from the map `params`, the
//!   others at the native defaults), at the current configuration.
//! - `b.planned_locked(j)`: the probability that `j` reads locked here with every cell that has
//!   readings taken as deterministic (the planner's branch weights while the goal is unopened).
//! - `ctx.plan_samples(count)`: `count` mechanisms' uniforms, drawn from the trial's generator
//!   exactly as the native planner draws them; `s.mean_distance(b, opened, unreachable)`: their
//!   mean relaxed opening distance, each drawn from `b` at `b`'s configuration, a sample under
//!   which the goal never opens charged `unreachable · N`; `s.structure(b, i)`: the `i`-th.
//! - `b.map_structure(ctx)`: the most probable mechanism (cells without readings free).
//! - `m.relaxed_distance(c, opened)`: a mechanism's relaxed opening distance from `c`, or `()`
//!   when the goal never opens under it; `m.parents(j)`: its sampled parents of `j`.

use std::sync::Arc;

use rand::Rng;
use rhai::{Array, Dynamic, Engine, FLOAT, INT};

use super::belief::{ScriptBelief, ScriptConfig};
use super::context::ScriptContext;
use crate::config::Config;
use crate::history::EverOpen;
use crate::script::convert::{api_error, joint, ApiResult};
use crate::strategy::plan::{
    map_joint, planned_locked, planning_belief, relaxed_distance, sample_joint, PlanParams,
    Sampled, MAX_SAMPLES, UNIFORMS_PER_JOINT,
};
use crate::strategy::DecisionContext;

/// Uniforms for `count` sampled mechanisms of an `n`-joint box, in the native planner's order
/// (per sample, per joint, [`UNIFORMS_PER_JOINT`]).
#[derive(Clone, Debug)]
pub(crate) struct PlanSamples {
    uniforms: Arc<Vec<f64>>,
    count: usize,
    n: usize,
    /// The box's goals.
    goals: Config,
}

impl PlanSamples {
    /// Sample `i`'s mechanism drawn from `b`.
    fn structure(&self, b: &ScriptBelief, i: usize) -> Vec<Sampled> {
        let belief = b.belief();
        (0..self.n)
            .map(|j| {
                let u =
                    &self.uniforms[(i * self.n + j) * UNIFORMS_PER_JOINT..][..UNIFORMS_PER_JOINT];
                sample_joint(belief, belief.joint(j), u)
            })
            .collect()
    }
}

/// A mechanism over a belief's hypotheses: per joint, its hypothesis and free cells.
#[derive(Clone, Debug)]
pub(crate) struct Structure {
    sampled: Vec<Sampled>,
    /// The belief it was drawn from (its hypothesis space).
    from: ScriptBelief,
    /// The box's goals.
    goals: Config,
}

impl Structure {
    /// Its relaxed opening distance from `config` with the goals in `opened` open already.
    fn distance(&self, config: &Config, opened: &Config, level: &mut Vec<[u32; 2]>) -> Option<u32> {
        relaxed_distance(
            self.from.belief(),
            |j| self.sampled[j],
            config,
            &self.goals,
            opened,
            level,
        )
    }
}

/// The mean relaxed distance of `s`'s mechanisms drawn from `b`, from `b`'s configuration, a
/// mechanism under which the goal never opens charged `unreachable · N`: the native planner's
/// leaf, summed in its order.
fn mean_distance(s: &PlanSamples, b: &ScriptBelief, opened: &Config, unreachable: f64) -> f64 {
    let cap = unreachable * s.n as f64;
    let mut level = Vec::new();
    let mut total = 0.0;
    for i in 0..s.count {
        let m = Structure {
            sampled: s.structure(b, i),
            from: b.clone(),
            goals: s.goals.clone(),
        };
        total += m
            .distance(b.config(), opened, &mut level)
            .map_or(cap, f64::from);
    }
    total / s.count as f64
}

/// The goals of `ctx`'s box as a joint set.
fn goals(ctx: &ScriptContext) -> Config {
    ctx.decision
        .description
        .goals
        .iter()
        .fold(Config::CLOSED, |set, &g| set.with(g, true))
}

fn same_size(b: &ScriptBelief, n: usize, what: &str) -> ApiResult<()> {
    if b.n() == n {
        Ok(())
    } else {
        Err(api_error(format!(
            "{what}: the belief is over {} joints and the samples over {n}",
            b.n()
        )))
    }
}

/// The planner's parameters that shape its planning belief (`trust`, `locality`, `stuck`,
/// `optimism`) read from a script's map, the others at their defaults; other keys are left
/// alone, so a script passes its `ctx.params` whole.
fn planning_params(map: &rhai::Map) -> ApiResult<PlanParams> {
    let mut params = PlanParams::default();
    for key in ["trust", "locality", "stuck", "optimism"] {
        let Some(value) = map.get(key) else { continue };
        let value = value
            .as_float()
            .or_else(|_| value.as_int().map(|i| i as FLOAT))
            .map_err(|kind| {
                api_error(format!(
                    "ctx.planning_belief: `{key}` must be a number, got a {kind}"
                ))
            })?;
        params
            .set(key, value)
            .map_err(|e| api_error(format!("ctx.planning_belief: {e}")))?;
    }
    Ok(params)
}

/// Registers the planner's primitives.
pub(crate) fn register(engine: &mut Engine) {
    engine
        .register_get("ever_open", |c: &mut ScriptContext| {
            let ever = EverOpen::after(&c.start(), &c.decision.history);
            ScriptConfig::new(ever.as_config().clone(), c.n())
        })
        .register_fn("solved", |c: &mut ScriptContext, opened: ScriptConfig| {
            let goals = goals(c);
            opened.config.intersection(&goals) == goals
        })
        .register_fn(
            "planning_belief",
            |c: &mut ScriptContext, params: rhai::Map| -> ApiResult<ScriptBelief> {
                let params = planning_params(&params)?;
                let decision = DecisionContext {
                    belief: c.decision.belief.belief(),
                    config: c.config().clone(),
                    step: c.decision.step,
                    history: &c.decision.history,
                    description: &c.decision.description,
                };
                Ok(ScriptBelief::new(
                    Arc::new(planning_belief(&decision, &params)),
                    c.config().clone(),
                ))
            },
        )
        .register_fn(
            "plan_samples",
            |c: &mut ScriptContext, count: INT| -> ApiResult<PlanSamples> {
                let count = usize::try_from(count)
                    .ok()
                    .filter(|k| (1..=MAX_SAMPLES).contains(k))
                    .ok_or_else(|| {
                        api_error(format!(
                            "ctx.plan_samples({count}): the count must be from 1 to {MAX_SAMPLES}"
                        ))
                    })?;
                let n = c.n();
                let uniforms = c.with_rng(|rng| {
                    (0..count * n * UNIFORMS_PER_JOINT)
                        .map(|_| rng.gen::<f64>())
                        .collect()
                });
                Ok(PlanSamples {
                    uniforms: Arc::new(uniforms),
                    count,
                    n,
                    goals: goals(c),
                })
            },
        );

    engine.register_fn(
        "planned_locked",
        |b: &mut ScriptBelief, j: INT| -> ApiResult<FLOAT> {
            let j = joint(j, b.n())?;
            Ok(planned_locked(b.belief(), b.belief().joint(j), b.config()))
        },
    );
    engine.register_fn(
        "map_structure",
        |b: &mut ScriptBelief, ctx: ScriptContext| Structure {
            sampled: (0..b.n())
                .map(|j| map_joint(b.belief(), b.belief().joint(j)))
                .collect(),
            from: b.clone(),
            goals: goals(&ctx),
        },
    );

    engine
        .register_type_with_name::<PlanSamples>("PlanSamples")
        .register_fn("len", |s: &mut PlanSamples| s.count as INT)
        .register_fn(
            "structure",
            |s: &mut PlanSamples, b: ScriptBelief, i: INT| -> ApiResult<Structure> {
                same_size(&b, s.n, "s.structure(b, i)")?;
                let i = usize::try_from(i)
                    .ok()
                    .filter(|&i| i < s.count)
                    .ok_or_else(|| {
                        api_error(format!(
                            "s.structure(b, {i}): there are {} samples, 0 … {}",
                            s.count,
                            s.count - 1
                        ))
                    })?;
                Ok(Structure {
                    sampled: s.structure(&b, i),
                    from: b,
                    goals: s.goals.clone(),
                })
            },
        )
        .register_fn(
            "mean_distance",
            |s: &mut PlanSamples,
             b: ScriptBelief,
             opened: ScriptConfig,
             unreachable: FLOAT|
             -> ApiResult<FLOAT> {
                same_size(&b, s.n, "s.mean_distance(b, opened, unreachable)")?;
                Ok(mean_distance(s, &b, &opened.config, unreachable))
            },
        )
        .register_fn("to_string", |s: &mut PlanSamples| {
            format!("PlanSamples({} mechanisms of {} joints)", s.count, s.n)
        });

    engine
        .register_type_with_name::<Structure>("Structure")
        .register_fn(
            "relaxed_distance",
            |m: &mut Structure, c: ScriptConfig, opened: ScriptConfig| -> Dynamic {
                m.distance(&c.config, &opened.config, &mut Vec::new())
                    .map_or(Dynamic::UNIT, |d| Dynamic::from(d as INT))
            },
        )
        .register_fn("parents", |m: &mut Structure, j: INT| -> ApiResult<Array> {
            let j = joint(j, m.sampled.len())?;
            let h = m.sampled[j].hypothesis as usize;
            Ok(m.from.belief().space().hypotheses()[h]
                .parents()
                .iter()
                .map(|&k| Dynamic::from(k as INT))
                .collect())
        })
        .register_fn("to_string", describe)
        .register_fn("to_debug", describe);
}

fn describe(m: &mut Structure) -> String {
    let hypotheses = m.from.belief().space().hypotheses();
    let parts: Vec<String> = m
        .sampled
        .iter()
        .enumerate()
        .map(|(j, s)| format!("D^{j} = {}", hypotheses[s.hypothesis as usize].label()))
        .collect();
    format!("Structure({})", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_planning_parameters_are_read_from_a_map_by_name() {
        // The planner's keys are read (an integer as a number), the others left alone, a
        // missing key at the native default.
        let mut map = rhai::Map::new();
        map.insert("trust".into(), Dynamic::from(1 as INT));
        map.insert("optimism".into(), Dynamic::from(0.5 as FLOAT));
        map.insert("horizon".into(), Dynamic::from("not read"));
        let params = planning_params(&map).unwrap();
        let defaults = PlanParams::default();
        assert_eq!((params.trust, params.optimism), (1.0, 0.5));
        assert_eq!(
            (params.stuck, params.locality),
            (defaults.stuck, defaults.locality)
        );
        // A value out of range or not a number is refused, naming the key.
        map.insert("stuck".into(), Dynamic::from(2.0 as FLOAT));
        let e = planning_params(&map).unwrap_err().to_string();
        assert!(e.contains("`stuck` must be a number from 0 to 1"), "{e}");
        map.insert("stuck".into(), Dynamic::from("high"));
        let e = planning_params(&map).unwrap_err().to_string();
        assert!(e.contains("`stuck` must be a number"), "{e}");
    }
}
