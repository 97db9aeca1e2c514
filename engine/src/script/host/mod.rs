//! Running scripts in the sandbox: the engine with the API of [`super::api`] registered, the
//! `ScriptHost` (the limits, sink, engines and compiled scripts a program owns), loading (what
//! may stand outside functions, and `import` from `lib/`), and locating where a limit stopped a
//! call.

pub(crate) mod engine;
pub(crate) mod load;
pub(crate) mod locate;
