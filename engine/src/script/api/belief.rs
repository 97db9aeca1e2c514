//! The belief as scripts see it: a belief *at a configuration*, its hypothetical outcomes, and
//! configurations.
//!
//! A [`ScriptBelief`] is an `Arc<Belief>` and the configuration it stands at, so `b.outcomes(j)`
//! needs no configuration and each outcome's belief is again a belief at its next
//! configuration: look-ahead of any depth is a recursion over `outcomes`. Cloning one (which
//! Rhai does whenever a value is read) copies a pointer.

use std::sync::Arc;

use rhai::{Array, Dynamic, Engine, FLOAT, INT};

use crate::belief::{Belief, Outcome};
use crate::config::Config;
use crate::script::convert::{api_error, float_array, joint, ApiResult};

/// A configuration as scripts see it: `c[j]` is 0 (closed) or 1 (open); it knows its length.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptConfig {
    /// The configuration.
    pub config: Config,
    /// Number of joints.
    pub n: usize,
}

impl ScriptConfig {
    /// `config` of a box with `n` joints.
    pub fn new(config: Config, n: usize) -> ScriptConfig {
        ScriptConfig { config, n }
    }
}

/// A belief at a configuration.
#[derive(Clone, Debug)]
pub struct ScriptBelief {
    belief: Arc<Belief>,
    config: Config,
}

impl ScriptBelief {
    /// `belief` standing at configuration `config`.
    pub fn new(belief: Arc<Belief>, config: Config) -> ScriptBelief {
        ScriptBelief { belief, config }
    }

    /// The belief.
    pub fn belief(&self) -> &Belief {
        &self.belief
    }

    /// The configuration it stands at.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        self.belief.n_joints()
    }

    /// Adds the observation of joint `j` at `before` and moves to the configuration it leaves:
    /// `before` if locked, `before` with `j` flipped if not.
    pub fn observe(&mut self, j: usize, before: &Config, locked: bool) {
        Arc::make_mut(&mut self.belief).observe(j, before, locked);
        self.config = if locked {
            before.clone()
        } else {
            before.flipped(j)
        };
    }

    /// Moves to configuration `config` without observing (a robot whose observation failed).
    pub(crate) fn set_config(&mut self, config: Config) {
        self.config = config;
    }

    /// The two hypothetical steps of acting on `j` here, unlocked first.
    pub fn outcomes(&self, j: usize) -> [ScriptOutcome; 2] {
        self.belief
            .outcomes(j, &self.config)
            .map(ScriptOutcome::from)
    }
}

/// One hypothetical step: its probability, what is observed, and the belief it leaves.
#[derive(Clone, Debug)]
pub struct ScriptOutcome {
    /// The joint acted on.
    pub joint: usize,
    /// Whether it was observed locked.
    pub locked: bool,
    /// Its predictive probability.
    pub probability: f64,
    /// The belief after, at the configuration after.
    pub belief: ScriptBelief,
}

impl From<Outcome> for ScriptOutcome {
    fn from(o: Outcome) -> ScriptOutcome {
        ScriptOutcome {
            joint: o.joint,
            locked: o.locked,
            probability: o.probability,
            belief: ScriptBelief::new(Arc::new(o.belief), o.config),
        }
    }
}

/// `E_ℓ KL(b0 ‖ b')` over the two outcomes `b'` of acting on `j` from `b`: exactly
/// `Σ_o o.p * b0.kl(o.belief)` over `b.outcomes(j)`, term for term, without building the
/// outcome beliefs ([`Belief::expected_kl`], the closed form the native look-ahead adds too).
pub(crate) fn expected_kl(b0: &Belief, b: &ScriptBelief, j: usize) -> f64 {
    b0.expected_kl(&b.belief, j, &b.config)
}

fn config_index(c: &ScriptConfig, j: INT) -> ApiResult<usize> {
    joint(j, c.n)
}

/// Registers `Config`, `Belief` and `Outcome`.
pub(crate) fn register(engine: &mut Engine) {
    engine
        .register_type_with_name::<ScriptConfig>("Config")
        .register_indexer_get(|c: &mut ScriptConfig, j: INT| -> ApiResult<INT> {
            Ok(c.config.bit(config_index(c, j)?) as INT)
        })
        .register_fn(
            "is_open",
            |c: &mut ScriptConfig, j: INT| -> ApiResult<bool> {
                Ok(c.config.is_open(config_index(c, j)?))
            },
        )
        .register_fn(
            "flipped",
            |c: &mut ScriptConfig, j: INT| -> ApiResult<ScriptConfig> {
                Ok(ScriptConfig::new(
                    c.config.flipped(config_index(c, j)?),
                    c.n,
                ))
            },
        )
        .register_fn("len", |c: &mut ScriptConfig| c.n as INT)
        .register_get("bits", |c: &mut ScriptConfig| -> ApiResult<INT> {
            c.config.as_word().map(|word| word as INT).ok_or_else(|| {
                api_error(format!(
                    "`c.bits` holds joints 0…63 as one integer, and this {}-joint \
                     configuration has a joint beyond 63 open; read it with `c[j]` or \
                     `c.to_array()`",
                    c.n
                ))
            })
        })
        .register_fn("to_array", |c: &mut ScriptConfig| -> Array {
            (0..c.n)
                .map(|j| Dynamic::from(c.config.bit(j) as INT))
                .collect()
        })
        .register_fn("to_string", |c: &mut ScriptConfig| c.config.to_bits(c.n))
        .register_fn("to_debug", |c: &mut ScriptConfig| {
            format!("Config({})", c.config.to_bits(c.n))
        })
        .register_fn("==", |a: ScriptConfig, b: ScriptConfig| {
            a.config == b.config
        })
        .register_fn("!=", |a: ScriptConfig, b: ScriptConfig| {
            a.config != b.config
        })
        // `a | b`: joints open in either (e.g. the joints ever opened).
        .register_fn("|", |a: ScriptConfig, b: ScriptConfig| {
            ScriptConfig::new(a.config.union(&b.config), a.n.max(b.n))
        });

    engine
        .register_type_with_name::<ScriptBelief>("Belief")
        .register_get("n", |b: &mut ScriptBelief| b.n() as INT)
        .register_get("n_joints", |b: &mut ScriptBelief| b.n() as INT)
        .register_get("config", |b: &mut ScriptBelief| {
            ScriptConfig::new(b.config.clone(), b.n())
        })
        .register_fn("at", |b: &mut ScriptBelief, c: ScriptConfig| {
            ScriptBelief::new(b.belief.clone(), c.config)
        })
        .register_fn(
            "posterior",
            |b: &mut ScriptBelief, j: INT| -> ApiResult<Array> {
                Ok(float_array(b.belief.posterior(joint(j, b.n())?)))
            },
        )
        .register_fn(
            "observations",
            |b: &mut ScriptBelief, j: INT| -> ApiResult<INT> {
                Ok(b.belief.joint(joint(j, b.n())?).n_observations() as INT)
            },
        )
        // `b.parent_sets`: each hypothesis's parents as an array of joints, in index order.
        .register_get("parent_sets", |b: &mut ScriptBelief| -> Array {
            super::prior::parent_set_arrays(b.belief.space().hypotheses())
        })
        .register_get("hypotheses", |b: &mut ScriptBelief| -> Array {
            b.belief
                .space()
                .hypotheses()
                .iter()
                .map(|h| Dynamic::from(h.label()))
                .collect()
        })
        .register_fn("entropy", |b: &mut ScriptBelief| b.belief.entropy())
        .register_fn(
            "entropy",
            |b: &mut ScriptBelief, j: INT| -> ApiResult<FLOAT> {
                Ok(b.belief.joint_entropy(joint(j, b.n())?))
            },
        )
        .register_fn(
            "kl",
            |b: &mut ScriptBelief, other: ScriptBelief| -> ApiResult<FLOAT> {
                same_box(b, &other)?;
                Ok(b.belief.kl(&other.belief))
            },
        )
        .register_fn(
            "kl",
            |b: &mut ScriptBelief, j: INT, other: ScriptBelief| -> ApiResult<FLOAT> {
                same_box(b, &other)?;
                Ok(b.belief.joint_kl(joint(j, b.n())?, &other.belief))
            },
        )
        .register_fn(
            "kl_joint",
            |b: &mut ScriptBelief, j: INT, other: ScriptBelief| -> ApiResult<FLOAT> {
                same_box(b, &other)?;
                Ok(b.belief.joint_kl(joint(j, b.n())?, &other.belief))
            },
        )
        .register_fn(
            "cross_entropy",
            |b: &mut ScriptBelief, other: ScriptBelief| -> ApiResult<FLOAT> {
                same_box(b, &other)?;
                Ok(b.belief.cross_entropy(&other.belief))
            },
        )
        .register_fn(
            "cross_entropy",
            |b: &mut ScriptBelief, j: INT, other: ScriptBelief| -> ApiResult<FLOAT> {
                same_box(b, &other)?;
                Ok(b.belief
                    .joint_cross_entropy(joint(j, b.n())?, &other.belief))
            },
        )
        .register_fn(
            "predictive",
            |b: &mut ScriptBelief, j: INT| -> ApiResult<FLOAT> {
                Ok(b.belief.predictive_locked(joint(j, b.n())?, &b.config))
            },
        )
        .register_fn(
            "predictive",
            |b: &mut ScriptBelief, j: INT, c: ScriptConfig| -> ApiResult<FLOAT> {
                Ok(b.belief.predictive_locked(joint(j, b.n())?, &c.config))
            },
        )
        // By value: `ctx.belief.expected_kl(j)` with a `&mut` receiver would have Rhai write
        // `ctx.belief` back after every call (a native call per score).
        .register_fn(
            "expected_kl",
            |b: ScriptBelief, j: INT| -> ApiResult<FLOAT> {
                let j = joint(j, b.n())?;
                Ok(expected_kl(&b.belief, &b, j))
            },
        )
        .register_fn(
            "expected_kl",
            |b0: ScriptBelief, b: ScriptBelief, j: INT| -> ApiResult<FLOAT> {
                same_box(&b0, &b)?;
                Ok(expected_kl(&b0.belief, &b, joint(j, b.n())?))
            },
        )
        .register_fn(
            "outcomes",
            |b: &mut ScriptBelief, j: INT| -> ApiResult<Array> {
                let [free, locked] = b.outcomes(joint(j, b.n())?);
                Ok(vec![Dynamic::from(free), Dynamic::from(locked)])
            },
        )
        .register_fn(
            "observe",
            |b: &mut ScriptBelief, j: INT, before: ScriptConfig, locked: bool| -> ApiResult<()> {
                let j = joint(j, b.n())?;
                b.observe(j, &before.config, locked);
                Ok(())
            },
        )
        .register_fn("to_string", |b: &mut ScriptBelief| describe_belief(b))
        .register_fn("to_debug", |b: &mut ScriptBelief| describe_belief(b));

    engine
        .register_type_with_name::<ScriptOutcome>("Outcome")
        .register_get("joint", |o: &mut ScriptOutcome| o.joint as INT)
        .register_get("locked", |o: &mut ScriptOutcome| o.locked)
        .register_get("probability", |o: &mut ScriptOutcome| o.probability)
        .register_get("p", |o: &mut ScriptOutcome| o.probability)
        .register_get("belief", |o: &mut ScriptOutcome| o.belief.clone())
        .register_get("config", |o: &mut ScriptOutcome| {
            ScriptConfig::new(o.belief.config.clone(), o.belief.n())
        })
        .register_fn("to_string", |o: &mut ScriptOutcome| describe_outcome(o))
        .register_fn("to_debug", |o: &mut ScriptOutcome| describe_outcome(o));
}

fn same_box(a: &ScriptBelief, b: &ScriptBelief) -> ApiResult<()> {
    if a.n() == b.n() {
        Ok(())
    } else {
        Err(crate::script::convert::api_error(format!(
            "the beliefs are over different boxes ({} and {} joints)",
            a.n(),
            b.n()
        )))
    }
}

fn describe_belief(b: &ScriptBelief) -> String {
    format!(
        "Belief(N = {}, at {}, entropy {:.4})",
        b.n(),
        b.config.to_bits(b.n()),
        b.belief.entropy()
    )
}

fn describe_outcome(o: &ScriptOutcome) -> String {
    let what = if o.locked { "locked" } else { "moved" };
    format!(
        "Outcome(joint {} {what}, p = {:.4}, then at {})",
        o.joint,
        o.probability,
        o.belief.config.to_bits(o.belief.n())
    )
}

// ---------------------------------------------------------------------------------------------
// `minent`'s one-call score, maxce's score of every joint in one call (for two-step look-ahead),
// the cell counts, and the write-backs of read-only properties. Kept in this block of their own,
// apart from `expected_kl` above (which they call, never change); registered by
// `register_entropy_and_counts`.

/// `E_ℓ (H[b(D^j)] − H[b'(D^j)])` over the two outcomes `b'` of acting on `j` from `b`: the
/// expected information gain about `D^j`, which `minent` maximises. The native `minent`'s own
/// function, so script and native choose alike to the last bit.
pub(crate) fn expected_entropy_reduction(b: &ScriptBelief, j: usize) -> f64 {
    let (belief, c) = (&*b.belief, &b.config);
    let space = belief.space();
    crate::strategy::information_gain(belief, j, |h| space.cell_index(h, c))
}

/// The Beta cells behind joint `j`'s hypotheses: per hypothesis (0 = `I`, `1 + k` = joint
/// `k`), per cell (`I` has one; `k` two: `c_k` closed, then open), `[n_locked, n_unlocked]`.
/// Cell `z` of a hypothesis has the Beta(α + n_locked, β + n_unlocked) posterior.
pub(crate) fn cell_counts(belief: &Belief, j: usize) -> Array {
    let joint = belief.joint(j);
    (0..belief.space().len())
        .map(|h| {
            let cells: Array = belief
                .space()
                .cells_of(h)
                .map(|z| {
                    let (n1, n0) = joint.cell_counts(z);
                    Dynamic::from(vec![Dynamic::from(n1 as INT), Dynamic::from(n0 as INT)])
                })
                .collect();
            Dynamic::from(cells)
        })
        .collect()
}

/// `[E_ℓ KL(b0 ‖ b') of acting on j from b, for j = 0 … N−1]`: [`expected_kl`] of every joint,
/// in one call (a two-step look-ahead needs all of them after each first outcome).
pub(crate) fn expected_kls(b0: &Belief, b: &ScriptBelief) -> Array {
    (0..b.n())
        .map(|j| Dynamic::from(expected_kl(b0, b, j)))
        .collect()
}

/// How the second action of a two-step look-ahead is taken: at random (the mean over `j'`,
/// maxce2) or after seeing the first outcome (the max, maxce2_full).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SecondStep {
    /// `(1/N) Σ_j'`.
    Mean,
    /// `max_j'`.
    Max,
}

impl SecondStep {
    /// `"mean"` or `"max"`, as scripts write it.
    pub(crate) fn named(name: &str) -> Option<SecondStep> {
        match name {
            "mean" => Some(SecondStep::Mean),
            "max" => Some(SecondStep::Max),
            _ => None,
        }
    }
}

/// `E_ℓ1 [mean or max]_j' E_ℓ2 KL(b ‖ b'')` of acting on `j` from `b`, then on `j'` (any joint,
/// `j` included) at the configuration the first outcome left: `lib/lookahead.rhai`'s
/// `two_step(b, j, second)` in one native call, term for term — the first outcomes by
/// `outcomes`, the second step's scores by [`expected_kls`], `max` folded from −∞ and `sum`
/// left to right from 0 as the script functions do, then divided by N — so it equals that
/// script, and the native `maxce2` and `maxce2_full`, to the last bit.
pub(crate) fn two_step_kl(b: &ScriptBelief, j: usize, second: SecondStep) -> f64 {
    let n = b.n();
    let mut score = 0.0;
    for o1 in b.outcomes(j) {
        let scores = (0..n).map(|k| expected_kl(&b.belief, &o1.belief, k));
        let value = match second {
            SecondStep::Max => scores.fold(f64::NEG_INFINITY, f64::max),
            SecondStep::Mean => {
                let mut total = 0.0;
                for x in scores {
                    total += x;
                }
                total / n as f64
            }
        };
        score += o1.probability * value;
    }
    score
}

impl ScriptBelief {
    /// Whether `other` is this very belief at this configuration (a copy, not a changed one).
    pub(crate) fn same_as(&self, other: &ScriptBelief) -> bool {
        Arc::ptr_eq(&self.belief, &other.belief) && self.config == other.config
    }
}

/// Registers `b.expected_entropy_reduction(j)`, `b0.expected_kls(b)`, `b.two_step_kl(j, second)`,
/// `b.counts(j)`, and the
/// write-backs of the read-only properties of beliefs and outcomes
/// ([`crate::script::convert::register_read_only`]: `o.belief.entropy()` writes `o.belief` back).
pub(crate) fn register_entropy_and_counts(engine: &mut Engine) {
    use crate::script::convert::{register_write_back, same_len};
    register_write_back::<ScriptBelief, ScriptConfig>(engine, "config", |b, c| {
        c.config == b.config && c.n == b.n()
    });
    register_write_back::<ScriptBelief, Array>(engine, "hypotheses", |b, a| {
        same_len(b.belief.space().len(), a)
    });
    register_write_back::<ScriptOutcome, ScriptBelief>(engine, "belief", |o, b| {
        o.belief.same_as(b)
    });
    register_write_back::<ScriptOutcome, ScriptConfig>(engine, "config", |o, c| {
        c.config == o.belief.config && c.n == o.belief.n()
    });
    engine
        .register_fn("expected_kls", |b: ScriptBelief| {
            expected_kls(&b.belief, &b)
        })
        .register_fn(
            "expected_kls",
            |b0: ScriptBelief, b: ScriptBelief| -> ApiResult<Array> {
                same_box(&b0, &b)?;
                Ok(expected_kls(&b0.belief, &b))
            },
        )
        .register_fn(
            "expected_entropy_reduction",
            // By value, as `expected_kl`: no write-back of `ctx.belief` after each call.
            |b: ScriptBelief, j: INT| -> ApiResult<FLOAT> {
                let j = joint(j, b.n())?;
                Ok(expected_entropy_reduction(&b, j))
            },
        )
        .register_fn(
            "two_step_kl",
            // By value, as `expected_kl`.
            |b: ScriptBelief, j: INT, second: &str| -> ApiResult<FLOAT> {
                let j = joint(j, b.n())?;
                let second = SecondStep::named(second).ok_or_else(|| {
                    crate::script::convert::api_error(format!(
                        "b.two_step_kl(j, {second:?}): the second step is \"mean\" (a random \
                         second action, maxce2) or \"max\" (the best one, maxce2_full)"
                    ))
                })?;
                Ok(two_step_kl(&b, j, second))
            },
        )
        .register_fn(
            "counts",
            |b: &mut ScriptBelief, j: INT| -> ApiResult<Array> {
                Ok(cell_counts(&b.belief, joint(j, b.n())?))
            },
        );
}
