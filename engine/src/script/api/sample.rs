//! Posterior sampling for `thompson`: a mechanism drawn from the belief, and planning under it.
//!
//! `b.sample_mechanism(ctx)` draws, for every joint, a dependency `D^j ~ b(D^j)` and then each of
//! its cells' locking parameters `θ_z ~ Beta(α + n1_z, β + n0_z)`, all from the trial's
//! generator; the result is a [`Truth`] (a cell with `θ ≥ 1/2` locks), so `ctx.plan_first(m)`
//! is the oracle's breadth-first search under the sampled mechanism.

use rand::Rng;
use rhai::{Dynamic, Engine, INT};

use super::belief::{ScriptBelief, ScriptConfig};
use super::context::ScriptContext;
use crate::belief::Belief;
use crate::config::Config;
use crate::rng::TrialRng;
use crate::script::convert::{joint, ApiResult};
use crate::truth::{DiscreteRule, Truth};

/// A mechanism drawn from a belief: a dependency per joint and its cells' parameters.
#[derive(Clone, Debug)]
pub struct Mechanism {
    /// The mechanism as a truth (goals and start from the box).
    pub truth: Truth,
    /// The sampled hypothesis index per joint (0 = `I`, `1 + k` = joint `k`).
    pub hypotheses: Vec<usize>,
    /// Hypothesis labels per joint, for printing.
    labels: Vec<String>,
}

/// Draws a mechanism from `belief` with `rng`, for a box with these `goals` that started at
/// `start`.
pub(crate) fn sample_mechanism(
    belief: &Belief,
    goals: &[usize],
    start: Config,
    rng: &mut TrialRng,
) -> Mechanism {
    let space = belief.space();
    let beta = belief.beta();
    let n = belief.n_joints();
    let mut rules = Vec::new();
    let mut hypotheses = Vec::with_capacity(n);
    let mut labels = Vec::with_capacity(n);
    for j in 0..n {
        let h = draw_index(belief.posterior(j), rng);
        let hypothesis = space.hypotheses()[h];
        let joint = belief.joint(j);
        let theta: Vec<f64> = space
            .cells_of(h)
            .map(|z| {
                let (n1, n0) = joint.cell_counts(z);
                beta_sample(beta.alpha + n1 as f64, beta.beta + n0 as f64, rng)
            })
            .collect();
        match hypothesis.parents() {
            // Independent: one parameter whatever the configuration (a rule on itself that is
            // active at both of its limits).
            [] => rules.push(DiscreteRule {
                locker: j,
                target: j,
                engages_when_closed: true,
                engages_when_open: true,
                probability: theta[0],
                group: None,
            }),
            [k] => {
                let k = *k as usize;
                rules.push(DiscreteRule {
                    locker: k,
                    target: j,
                    engages_when_closed: true,
                    engages_when_open: false,
                    probability: theta[0],
                    group: None,
                });
                rules.push(DiscreteRule {
                    locker: k,
                    target: j,
                    engages_when_closed: false,
                    engages_when_open: true,
                    probability: theta[1],
                    group: None,
                });
            }
            _ => unreachable!("the 1-to-1 model has at most one parent"),
        }
        hypotheses.push(h);
        labels.push(hypothesis.label());
    }
    let truth = Truth::new(n, rules, goals.to_vec(), start);
    Mechanism {
        truth,
        hypotheses,
        labels,
    }
}

/// An index drawn with probabilities `p` (summing to 1).
fn draw_index(p: &[f64], rng: &mut TrialRng) -> usize {
    let u: f64 = rng.gen();
    let mut total = 0.0;
    let mut last = 0;
    for (i, &pi) in p.iter().enumerate() {
        if pi > 0.0 {
            total += pi;
            last = i;
            if u < total {
                return i;
            }
        }
    }
    last
}

/// A draw from Beta(a, b), as `X/(X+Y)` with `X ~ Gamma(a)`, `Y ~ Gamma(b)`, in log space so that
/// small shapes (α = 0.1) do not underflow.
pub(crate) fn beta_sample(a: f64, b: f64, rng: &mut TrialRng) -> f64 {
    let x = ln_gamma_sample(a, rng);
    let y = ln_gamma_sample(b, rng);
    1.0 / (1.0 + (y - x).exp())
}

/// `ln X` for `X ~ Gamma(shape, 1)`: Marsaglia–Tsang for shape ≥ 1; for shape < 1,
/// `Gamma(a) = Gamma(a + 1) · U^(1/a)`.
pub(crate) fn ln_gamma_sample(shape: f64, rng: &mut TrialRng) -> f64 {
    if shape < 1.0 {
        let u: f64 = rng.gen::<f64>().max(f64::MIN_POSITIVE);
        return ln_gamma_sample(shape + 1.0, rng) + u.ln() / shape;
    }
    let d = shape - 1.0 / 3.0;
    let c = 1.0 / (9.0 * d).sqrt();
    loop {
        let x = standard_normal(rng);
        let v = 1.0 + c * x;
        if v <= 0.0 {
            continue;
        }
        let v = v * v * v;
        let u: f64 = rng.gen();
        if u < 1.0 - 0.0331 * x.powi(4) || u.ln() < 0.5 * x * x + d * (1.0 - v + v.ln()) {
            return (d * v).ln();
        }
    }
}

/// A standard normal draw (Box–Muller).
fn standard_normal(rng: &mut TrialRng) -> f64 {
    let u1: f64 = rng.gen::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.gen();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Registers `Mechanism`, `b.sample_mechanism(ctx)` and `ctx.plan_first(m)`.
pub(crate) fn register(engine: &mut Engine) {
    engine
        .register_type_with_name::<Mechanism>("Mechanism")
        // `m.locker(j)`: the sampled locker of `j`, or () for independent.
        .register_fn(
            "locker",
            |m: &mut Mechanism, j: INT| -> ApiResult<Dynamic> {
                let h = m.hypotheses[joint(j, m.hypotheses.len())?];
                Ok(if h == 0 {
                    Dynamic::UNIT
                } else {
                    Dynamic::from((h - 1) as INT)
                })
            },
        )
        .register_fn(
            "locked",
            |m: &mut Mechanism, j: INT, c: ScriptConfig| -> ApiResult<bool> {
                Ok(m.truth.is_locked(joint(j, m.hypotheses.len())?, &c.config))
            },
        )
        .register_fn("to_string", describe)
        .register_fn("to_debug", describe);

    engine.register_fn(
        "sample_mechanism",
        |b: &mut ScriptBelief, ctx: ScriptContext| -> ApiResult<Mechanism> {
            let (goals, start) = (&ctx.decision.description.goals, ctx.start());
            Ok(ctx.with_rng(|rng| sample_mechanism(b.belief(), goals, start, rng)))
        },
    );
    engine.register_fn(
        "plan_first",
        |ctx: &mut ScriptContext, m: Mechanism| -> ApiResult<rhai::Array> {
            ctx.first_actions_under(&m.truth)
        },
    );
}

fn describe(m: &mut Mechanism) -> String {
    let parts: Vec<String> = m
        .labels
        .iter()
        .enumerate()
        .map(|(j, l)| format!("D^{j} = {l}"))
        .collect();
    format!("Mechanism({})", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::rng_from_seed;

    #[test]
    fn beta_draws_have_the_right_mean_even_for_small_shapes() {
        // Beta(a, b) has mean a/(a+b): 0.5 for (0.1, 0.1), 2.1/2.2 for (2.1, 0.1).
        let mut rng = rng_from_seed(3);
        for (a, b) in [(0.1, 0.1), (2.1, 0.1), (3.0, 5.0)] {
            let draws: Vec<f64> = (0..20000).map(|_| beta_sample(a, b, &mut rng)).collect();
            assert!(draws.iter().all(|x| (0.0..=1.0).contains(x)));
            let mean = draws.iter().sum::<f64>() / draws.len() as f64;
            assert!(
                (mean - a / (a + b)).abs() < 0.01,
                "Beta({a}, {b}): mean {mean}"
            );
        }
    }
}
