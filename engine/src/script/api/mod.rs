//! What scripts see: the types and functions registered with the sandboxed engine (ctx and
//! the box's description, the belief, outcomes, sampled mechanisms, the belief model, the
//! planner's building blocks, a prior's ctx), and nothing else. The host ([`super::host`])
//! registers exactly these.

pub(crate) mod belief;
pub(crate) mod context;
mod description;
pub(crate) mod functions;
pub(crate) mod model;
pub(crate) mod planning;
pub(crate) mod prior;
pub(crate) mod sample;
