//! What a prior script's `ctx` is: the box's public description, the belief's hypotheses and
//! the script's parameters (the runner of `fn prior(ctx, j)` is [`crate::script::prior`]).

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, Map, INT};

use crate::belief::{Hypothesis, PriorContext};
use crate::script::convert::joint_array;

/// `ctx` of a prior script: the box's public description and the script's parameters.
#[derive(Clone)]
pub(crate) struct ScriptPriorContext {
    ctx: Arc<PriorContext>,
    params: Arc<Map>,
}

impl ScriptPriorContext {
    /// The `ctx` of one call: `ctx` and the script's parameters.
    pub(crate) fn new(ctx: Arc<PriorContext>, params: Arc<Map>) -> ScriptPriorContext {
        ScriptPriorContext { ctx, params }
    }
}

/// Each hypothesis's parent set as an array of joint indices.
pub(crate) fn parent_set_arrays(hypotheses: &[Hypothesis]) -> Array {
    hypotheses
        .iter()
        .map(|h| Dynamic::from(joint_array(h.parents().iter().map(|&k| k as usize))))
        .collect()
}

/// Registers the prior's `ctx`.
pub(crate) fn register(engine: &mut Engine) {
    engine.register_type_with_name::<ScriptPriorContext>("PriorContext");
    super::description::register::<ScriptPriorContext>(engine, |c| &c.ctx.description);
    engine
        .register_get("n", |c: &mut ScriptPriorContext| c.ctx.n_joints() as INT)
        .register_get("n_joints", |c: &mut ScriptPriorContext| {
            c.ctx.n_joints() as INT
        })
        // `ctx.parents`: the largest parent set of the belief (1: one locker or none).
        .register_get("parents", |c: &mut ScriptPriorContext| c.ctx.parents as INT)
        // `ctx.hypotheses`: the parent set of every hypothesis, in the order the weights go:
        // `[]` (I), `[0]`, …, `[N−1]`, then the pairs `[a, b]` (a < b) and so on.
        .register_get("hypotheses", |c: &mut ScriptPriorContext| -> Array {
            parent_set_arrays(&c.ctx.hypotheses())
        });
    crate::script::convert::register_read_only::<ScriptPriorContext, Map>(
        engine,
        "params",
        |c| (*c.params).clone(),
        |c, m| m.len() == c.params.len(),
    );
}
