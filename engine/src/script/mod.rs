//! The Rhai host: the one place that registers the engine API scripts see.
//!
//! Strategies, acquisition functions, priors and experiment drivers can be written as Rhai
//! scripts and used without recompiling (`--strategy strategies/maxce.rhai`). A strategy script
//! defines `fn score(ctx, j)` returning joint `j`'s score (the host decides through the
//! strategies' decision rule, as the native ones do, and records every score) or
//! `fn select(ctx)` returning a joint; a prior
//! script defines `fn prior(ctx, j)` returning `N+1` weights; a driver script (`lockbox script
//! FILE`) runs its own loop with the robot API. Strategy and prior scripts may declare named
//! parameters (`fn params()`, [`params`]) and import modules from a `lib/` folder ([`load`]).
//!
//! What scripts see (registered here and nowhere else):
//! - `ctx` ([`ScriptContext`]): the box's public description (`n`, `names`, `kinds`,
//!   `range(j)`, `open_limit(j)`, `locations`, `distance(i, k)`, `goals`), the state (`config`,
//!   `step`, `history`, `belief`), the parameters (`params`), the trial's generator through the
//!   same primitives the native strategies use (`argmax`, `argmin`, `untried`, `choose`,
//!   `random_joint`), a per-trial `state` map, and coarse planning primitives
//!   (`oracle_actions`, `plan_first`); a prior's `ctx` has the description and the parameters;
//! - `Belief` ([`ScriptBelief`], a belief *at a configuration*): `posterior(j)`, `counts(j)`,
//!   `entropy`, `kl`, `cross_entropy`, `predictive`, `expected_kl`,
//!   `expected_entropy_reduction`, and `outcomes(j)` — the two hypothetical steps of
//!   docs/model.md §2, each an `Outcome` with `probability` (`p`), `locked`, `belief` and
//!   `config`, so that look-ahead of any depth is a recursion in the script;
//! - for driver scripts also layouts, simulated robots, beliefs, metrics and whole trials
//!   ([`crate::driver`], which builds on this module).
//!
//! Scripts are sandboxed ([`ScriptLimits`]): operations, wall-clock time and data sizes per call
//! ([`guard`]), call and expression depth; no `eval`, no files (drivers may load layouts and
//! scripts; modules are read when a script is loaded, never while it runs), no network. `print`
//! and `debug` go to the sink the program installs ([`output`]), and nowhere by default. Every
//! error names the script file, line and column ([`errors`]).
//!
//! Performance follows what was measured (an engine per thread is ~2× faster on 2 cores than one
//! shared engine): each thread builds its [`rhai::Engine`] once and compiles each script once
//! ([`engine`]); a `fn score` that is one expression over pure belief primitives is evaluated by
//! the host without the interpreter, bit for bit alike (`kernel`); the primitives are coarse (a
//! whole-belief KL, both outcomes of a step, a two-step look-ahead, a tie-broken argmax are one
//! native call each); beliefs and outcomes are reference-counted, so creating and passing them
//! copies pointers, not posteriors.
//!
//! ```
//! use lockbox::resolve;
//! use lockbox::script::ScriptLimits;
//! use lockbox::strategy::Role;
//!
//! let maxce = resolve::policy("../strategies/maxce.rhai", None, &ScriptLimits::default()).unwrap();
//! assert_eq!((maxce.strategy.name(), maxce.role), ("maxce", Role::Strategy));
//! ```

// The parts, bottom first (engine/tests/layering.rs checks that each uses only lower ones):
// limits, convert, output | guard | errors, api | host | params | score, prior.
pub(crate) mod api;
pub(crate) mod convert;
pub(crate) mod errors;
pub(crate) mod guard;
pub(crate) mod host;
pub(crate) mod limits;
pub(crate) mod output;
pub mod params;
pub(crate) mod prior;
pub(crate) mod score;

// The paths the rest of the engine uses for the host's parts.
pub(crate) use api::context;
pub(crate) use host::{engine, load, locate};

pub use api::belief::{ScriptBelief, ScriptConfig, ScriptOutcome};
pub use api::context::{ScriptContext, ScriptStep};
pub use api::sample::Mechanism;
pub use errors::{ScriptError, ScriptLoadError};
pub use limits::ScriptLimits;
pub use output::{clear_output, set_output, Moment, ScriptMessage, ScriptOutput};
pub use params::{ParamValue, Params};
pub use prior::ScriptPrior;
pub use score::strategy::{Decides, ScriptStrategy};

/// Whether a strategy or prior spec names a script rather than a built-in: it ends in `.rhai`
/// or contains a path separator.
pub(crate) fn is_script_path(spec: &str) -> bool {
    spec.ends_with(".rhai") || spec.contains('/') || spec.contains(std::path::MAIN_SEPARATOR)
}
