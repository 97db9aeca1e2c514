//! The Rhai host: the one place that registers the engine API scripts see.
//!
//! Strategies, acquisition functions, priors and experiment drivers can be written as Rhai
//! scripts and used without recompiling (`--strategy strategies/maxce.rhai`). A strategy script
//! defines `fn select(ctx)` returning a joint; a prior script defines `fn prior(ctx, j)` returning
//! `N+1` weights; a driver script (`lockbox script FILE`) runs its own loop with the robot API.
//!
//! What scripts see (registered here and nowhere else):
//! - `ctx` ([`ScriptContext`]): the box (`n`, `names`, `locations`, `distance(i, k)`), the state
//!   (`config`, `step`, `history`, `belief`), the trial's generator through the same primitives
//!   the native strategies use (`argmax`, `argmin`, `untried`, `choose`, `random_joint`), a
//!   per-trial `state` map, and coarse planning primitives (`oracle_actions`, `plan_first`);
//! - `Belief` ([`ScriptBelief`], a belief *at a configuration*): `posterior(j)`, `entropy`, `kl`,
//!   `cross_entropy`, `predictive`, and `outcomes(j)` — the two hypothetical steps of docs/model.md §2,
//!   each an `Outcome` with `probability` (`p`), `locked`, `belief` and `config`, so that
//!   look-ahead of any depth is a recursion in the script;
//! - for driver scripts also layouts, simulated robots, beliefs, metrics and whole trials
//!   ([`crate::driver`], which builds on this module).
//!
//! Scripts are sandboxed ([`ScriptLimits`]): an operations limit, call depth, expression depth and
//! data sizes; no `eval`, no modules, no files (drivers may load layouts and scripts), and
//! `print` goes nowhere except in the `lockbox script` command. Every error names the script
//! file, line and column ([`errors`]).
//!
//! Performance follows what was measured (an engine per thread is ~2× faster on 2 cores than one
//! shared engine): each thread builds its [`rhai::Engine`] once and compiles each script once
//! ([`engine`]); the primitives are coarse (a whole-belief KL, both
//! outcomes of a step, a tie-broken argmax are one native call each); beliefs and outcomes are
//! reference-counted, so creating and passing them copies pointers, not posteriors.
//!
//! ```
//! use lockbox::resolve;
//! use lockbox::script::ScriptLimits;
//! use lockbox::strategy::Role;
//!
//! let maxce = resolve::policy("../strategies/maxce.rhai", None, &ScriptLimits::default()).unwrap();
//! assert_eq!((maxce.strategy.name(), maxce.role), ("maxce", Role::Strategy));
//! ```

pub mod belief;
pub mod context;
pub(crate) mod convert;
pub mod engine;
pub mod errors;
mod functions;
pub(crate) mod locate;
pub mod prior;
mod sample;
pub mod strategy;

pub use belief::{ScriptBelief, ScriptConfig, ScriptOutcome};
pub use context::{ScriptContext, ScriptStep};
pub use engine::ScriptLimits;
pub use errors::{ScriptError, ScriptLoadError};
pub use prior::ScriptPrior;
pub use sample::Mechanism;
pub use strategy::ScriptStrategy;

/// Whether a strategy or prior spec names a script rather than a built-in: it ends in `.rhai`
/// or contains a path separator.
pub fn is_script_path(spec: &str) -> bool {
    spec.ends_with(".rhai") || spec.contains('/') || spec.contains(std::path::MAIN_SEPARATOR)
}
