//! The sandboxed Rhai engine and the [`ScriptHost`] that owns the engines and compiled scripts.
//!
//! Measured on 2 cores: one `Engine`/`AST` shared by two threads gives no speedup while one
//! per worker thread gives ~2×, and building an engine costs ~0.3 ms. So a host builds one
//! engine per thread and set of limits, once, and compiles each script file once; the objects
//! handed out (compiled scripts) carry their own `Arc<AST>`, and the strategy or prior holding
//! one fetches the thread's engine from its host at each call.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::thread::ThreadId;
use std::time::Duration;

use crate::script::api;
use rhai::module_resolvers::DummyModuleResolver;
use rhai::{CallFnOptions, Dynamic, Engine, EvalAltResult, FuncArgs, Scope, AST};

use super::load::{self, Unit};
use crate::script::errors::ScriptLoadError;
use crate::script::guard::{self, Deadline};
pub(crate) use crate::script::limits::ScriptLimits;
use crate::script::output::{Moment, MomentGuard, ScriptMessage, ScriptOutput};

/// Most modules one call may import (each `import` statement run counts once).
const MAX_MODULES: usize = 64;

/// A new sandboxed engine with the whole script API for strategies and priors registered: no
/// `eval`, no module resolution at run time (imports are resolved when a script is loaded, see
/// [`super::load`]), `print` and `debug` go nowhere, undeclared variables are compile errors,
/// and calls are bounded in operations, time and data ([`crate::script::guard`]).
pub(crate) fn sandboxed_engine(limits: &ScriptLimits) -> Engine {
    let mut engine = Engine::new();
    apply_limits(&mut engine, limits);
    engine.disable_symbol("eval");
    engine.set_module_resolver(DummyModuleResolver::new());
    engine.set_max_modules(MAX_MODULES);
    engine.on_print(|_| {});
    engine.on_debug(|_, _, _| {});
    engine.set_strict_variables(true);
    guard::install(&mut engine, limits);
    api::functions::register(&mut engine);
    api::belief::register(&mut engine);
    api::belief::register_entropy_and_counts(&mut engine);
    api::context::register(&mut engine);
    api::model::register(&mut engine);
    api::sample::register(&mut engine);
    api::planning::register(&mut engine);
    api::prior::register(&mut engine);
    engine
}

/// Sets Rhai's limits from `limits`.
pub(crate) fn apply_limits(engine: &mut Engine, limits: &ScriptLimits) {
    engine.set_max_operations(limits.max_operations);
    engine.set_max_call_levels(limits.max_call_levels);
    engine.set_max_expr_depths(limits.max_expr_depth, limits.max_function_expr_depth);
    engine.set_max_string_size(limits.max_string_size);
    engine.set_max_array_size(limits.max_array_size);
    engine.set_max_map_size(limits.max_map_size);
}

/// What a script must define to play a role: `fn prior(ctx, j)` for a prior; a strategy
/// defines one of `fn select(ctx)` and `fn score(ctx, j)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    /// The function's name.
    pub(crate) name: &'static str,
    /// Its number of parameters.
    pub(crate) params: usize,
    /// How it is written, for messages: `select(ctx)`.
    pub(crate) signature: &'static str,
    /// The role, for messages: `strategy`.
    pub(crate) role: &'static str,
}

/// A compiled script ready to be called on this thread's engine.
#[derive(Clone)]
pub(crate) struct Script {
    /// The path as the user gave it, for messages.
    pub(crate) shown: String,
    /// The compiled script, its imported modules embedded.
    pub(crate) ast: Arc<AST>,
    /// Whether the script has top-level statements (`import`, `const`) that must run before
    /// each call so that its functions see them. Costs about 0.8 µs a call, so only then.
    pub(crate) eval_ast: bool,
    /// Where each function is defined: name → (line, column), 1-based.
    pub(crate) functions: Arc<HashMap<String, (usize, usize)>>,
    /// The files it was compiled from: the script, then every module it imports.
    pub(crate) files: Arc<Vec<PathBuf>>,
}

impl Script {
    /// Whether the script defines `fn name` with `params` parameters.
    pub(crate) fn defines(&self, name: &str, params: usize) -> bool {
        self.ast
            .iter_functions()
            .any(|f| f.name == name && f.params.len() == params)
    }

    /// Line and column of `fn name` (1:1 if it has none).
    pub(crate) fn position_of(&self, name: &str) -> (usize, usize) {
        self.functions.get(name).copied().unwrap_or((1, 1))
    }

    /// `path:line:column (fn name)`: where a function is, for messages.
    pub(crate) fn label_of(&self, name: &str) -> String {
        let (line, column) = self.position_of(name);
        format!("{}:{line}:{column} (fn {name})", self.shown)
    }

    /// `path:line:column (fn name)` of the role's entry function.
    pub(crate) fn entry_label(&self, entry: &Entry) -> String {
        self.label_of(entry.name)
    }

    /// Calls `fn name` on `engine`, stopping it after `budget` of wall-clock time.
    pub(crate) fn call(
        &self,
        engine: &Engine,
        budget: Duration,
        name: &str,
        args: impl FuncArgs,
    ) -> Result<Dynamic, Box<EvalAltResult>> {
        let _deadline = Deadline::after(budget);
        let options = CallFnOptions::new().eval_ast(self.eval_ast);
        engine.call_fn_with_options::<Dynamic>(options, &mut Scope::new(), &self.ast, name, args)
    }

    /// What `fn name()` declares, if the script defines it (`fn bound()`, `fn params()`, …):
    /// called once, on this thread's engine of `host`.
    pub(crate) fn declared(
        &self,
        name: &'static str,
        host: &ScriptHost,
    ) -> Result<Option<Dynamic>, ScriptLoadError> {
        if !self.defines(name, 0) {
            return Ok(None);
        }
        let limits = host.limits();
        let _moment = MomentGuard::set(Moment::Load);
        let engine = host.engine();
        let (line, column) = self.position_of(name);
        self.call(&engine, limits.time_limit(), name, ())
            .map(Some)
            .map_err(|err| ScriptLoadError::Declaration {
                path: self.shown.clone(),
                line,
                column,
                function: name,
                message: crate::script::errors::ScriptError::from_eval(&self.shown, &err, limits)
                    .to_string(),
            })
    }

    /// A positioned error about `fn name()`'s declaration.
    pub(crate) fn declaration_error(&self, name: &'static str, message: String) -> ScriptLoadError {
        let (line, column) = self.position_of(name);
        ScriptLoadError::Declaration {
            path: self.shown.clone(),
            line,
            column,
            function: name,
            message,
        }
    }
}

/// The state scripts run with, owned by whoever runs them (a command, a sweep, an embedding
/// program): the limits of every call, where `print` and `debug` go, and the engines and
/// compiled scripts it has built. Cheap to clone (the state is shared behind an `Arc`); a
/// sweep's worker threads share one host. There is no process-wide state besides: two hosts
/// in one process each send their scripts' messages to their own sink and compile their own
/// scripts, and everything a host built is freed with its last clone.
///
/// ```
/// use std::sync::{Arc, Mutex};
/// use lockbox::script::{ScriptHost, ScriptLimits};
///
/// let printed = Arc::new(Mutex::new(Vec::new()));
/// let sink = printed.clone();
/// let host = ScriptHost::with_output(ScriptLimits::default(), move |m| {
///     sink.lock().unwrap().push(m.text.clone())
/// });
/// let maxce = lockbox::resolve::policy("../strategies/maxce.rhai", None, &host).unwrap();
/// assert_eq!(maxce.strategy.name(), "maxce");
/// ```
#[derive(Clone, Default)]
pub struct ScriptHost {
    /// The limits of every call of the scripts this handle loads.
    limits: ScriptLimits,
    /// The sink and the caches, shared by every clone and by [`ScriptHost::with_limits`].
    shared: Arc<Shared>,
}

/// What clones of one host share.
#[derive(Default)]
struct Shared {
    /// Where `print` and `debug` go; `None` discards.
    output: Option<ScriptOutput>,
    /// One engine per thread and set of limits: measured on 2 cores, one `Engine` shared by
    /// two threads gives no speedup while one per worker thread gives ~2×. A thread's engines
    /// stay until the host is dropped (a sweep's pool has a few threads).
    engines: Mutex<HashMap<(ThreadId, ScriptLimits), Arc<Engine>>>,
    /// The compiled scripts (shared by the threads: an `AST` is read-only).
    scripts: Mutex<Compiled>,
}

/// Two handles are equal when they are the same host (one shared state) with the same limits.
impl PartialEq for ScriptHost {
    fn eq(&self, other: &ScriptHost) -> bool {
        self.limits == other.limits && Arc::ptr_eq(&self.shared, &other.shared)
    }
}

impl std::fmt::Debug for ScriptHost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ScriptHost")
            .field("limits", &self.limits)
            .field("output", &self.shared.output.is_some())
            .finish_non_exhaustive()
    }
}

impl ScriptHost {
    /// A host whose scripts run within `limits` and whose messages are discarded.
    pub fn new(limits: ScriptLimits) -> ScriptHost {
        ScriptHost {
            limits,
            shared: Arc::default(),
        }
    }

    /// A host whose scripts run within `limits` and send every `print` and `debug`, from
    /// whichever thread runs them, to `sink`.
    pub fn with_output(
        limits: ScriptLimits,
        sink: impl Fn(&ScriptMessage) + Send + Sync + 'static,
    ) -> ScriptHost {
        ScriptHost {
            limits,
            shared: Arc::new(Shared {
                output: Some(Arc::new(sink)),
                ..Shared::default()
            }),
        }
    }

    /// This host with other limits: the same sink and the same caches (a trial whose spec sets
    /// its own limits, run by a command's host).
    pub fn with_limits(&self, limits: ScriptLimits) -> ScriptHost {
        ScriptHost {
            limits,
            shared: self.shared.clone(),
        }
    }

    /// The limits of every script call.
    pub fn limits(&self) -> &ScriptLimits {
        &self.limits
    }

    /// This thread's engine of strategy and prior scripts, built on first use: the sandbox,
    /// with `print` and `debug` going to the host's sink ([`crate::script::output`]).
    ///
    /// Returned as an `Arc` so that no lock is held while a script runs (a driver script's
    /// `run_trial` calls strategy scripts from inside a script call).
    pub(crate) fn engine(&self) -> Arc<Engine> {
        let key = (std::thread::current().id(), self.limits);
        let mut engines = self
            .shared
            .engines
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        engines
            .entry(key)
            .or_insert_with(|| {
                let mut engine = sandboxed_engine(&self.limits);
                crate::script::output::register(&mut engine, self.shared.output.clone());
                Arc::new(engine)
            })
            .clone()
    }

    /// Loads the strategy or prior script at `path`, compiling it (and the modules it imports)
    /// once per host while its files stay as they were: a file edited while the host lives (a
    /// long driver script, a notebook embedding the engine) is compiled again at its next load,
    /// never served stale. Checking costs one `stat` per file per load; loads happen per trial,
    /// never while a script runs.
    pub(crate) fn load(&self, path: &Path) -> Result<Script, ScriptLoadError> {
        let shown = path.display().to_string();
        let canonical = path.canonicalize().map_err(|cause| ScriptLoadError::Read {
            path: shown.clone(),
            cause,
        })?;
        let key = (canonical.clone(), self.limits);
        let cached = self.scripts().get(&key).cloned();
        if let Some((script, stamped)) = cached {
            if stamps(&script.files) == stamped {
                return Ok(Script { shown, ..script });
            }
        }
        let before = stamps(std::slice::from_ref(&canonical));
        let text = std::fs::read_to_string(path).map_err(|cause| ScriptLoadError::Read {
            path: shown.clone(),
            cause,
        })?;
        let engine = self.engine();
        let unit = Unit::Functions {
            file: canonical,
            limits: self.limits,
        };
        let script = load::compile(&engine, &Scope::new(), &text, &shown, &unit)?;
        // The script's own stamp from before it was read (an edit while it compiled shows as a
        // change next time); its modules' from after.
        let mut stamped = before;
        stamped.extend(stamps(&script.files[1..]));
        self.scripts().insert(key, (script.clone(), stamped));
        Ok(script)
    }

    /// The files the strategy or prior script at `path` is made of: the script, then every
    /// module it imports (for hashing what a sweep uses).
    pub(crate) fn script_files(&self, path: &Path) -> Result<Vec<PathBuf>, ScriptLoadError> {
        Ok(self.load(path)?.files.to_vec())
    }

    /// The compiled scripts, locked (never while a script runs).
    fn scripts(&self) -> std::sync::MutexGuard<'_, Compiled> {
        self.shared
            .scripts
            .lock()
            .unwrap_or_else(|e| e.into_inner())
    }
}

/// Compiled scripts by canonical path and limits, each with the stamps of its files.
type Compiled = HashMap<(PathBuf, ScriptLimits), (Script, Vec<Stamp>)>;

/// What says a file is unchanged since it was compiled: its modification time and length.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Stamp(Option<std::time::SystemTime>, Option<u64>);

/// The stamps of `files` now (a file that cannot be read has an empty stamp, which no later
/// stamp of a readable file equals).
fn stamps(files: &[PathBuf]) -> Vec<Stamp> {
    files
        .iter()
        .map(|f| match std::fs::metadata(f) {
            Ok(m) => Stamp(m.modified().ok(), Some(m.len())),
            Err(_) => Stamp(None, None),
        })
        .collect()
}

/// Checks that `script` defines `entry`, naming what it defines instead.
pub(crate) fn require(script: &Script, entry: &Entry) -> Result<(), ScriptLoadError> {
    if script.defines(entry.name, entry.params) {
        return Ok(());
    }
    let (line, column) = script.functions.get(entry.name).copied().unwrap_or((1, 1));
    Err(ScriptLoadError::MissingEntry {
        path: script.shown.clone(),
        line,
        column,
        signature: entry.signature,
        role: entry.role,
        found: defined_functions(script),
    })
}

/// "it defines f(a), g()", for messages.
pub(crate) fn defined_functions(script: &Script) -> String {
    let found: Vec<String> = script
        .ast
        .iter_functions()
        .filter(|f| f.name != super::load::SCORE_ALL)
        .map(|f| format!("{}({})", f.name, f.params.join(", ")))
        .collect();
    if found.is_empty() {
        "it defines no functions".to_string()
    } else {
        format!("it defines {}", found.join(", "))
    }
}

/// Whether a strategy script declares itself a bound: it defines `fn bound()`, and calling it
/// gives `true`. Any other return value is an error naming the script.
pub(crate) fn declares_bound(script: &Script, host: &ScriptHost) -> Result<bool, ScriptLoadError> {
    declared_flag(
        script,
        "bound",
        "true (or be left out for a strategy)",
        host,
    )
    .map(|flag| flag == Some(true))
}

/// What `fn name()` returns, which must be a boolean (`must` says which, for messages).
pub(crate) fn declared_flag(
    script: &Script,
    name: &'static str,
    must: &str,
    host: &ScriptHost,
) -> Result<Option<bool>, ScriptLoadError> {
    let Some(value) = script.declared(name, host)? else {
        return Ok(None);
    };
    match value.as_bool() {
        Ok(flag) => Ok(Some(flag)),
        Err(_) => Err(script.declaration_error(
            name,
            format!(
                "fn {name}() returned {}; it must return {must}",
                crate::script::convert::describe(&value)
            ),
        )),
    }
}

/// Line and column (1-based) of the first `fn name(` in `text`.
pub(crate) fn find_fn(text: &str, name: &str) -> Option<(usize, usize)> {
    for (i, line) in text.lines().enumerate() {
        let mut from = 0;
        while let Some(at) = line[from..].find("fn ") {
            let start = from + at;
            let rest = line[start + 3..].trim_start();
            if let Some(after) = rest.strip_prefix(name) {
                if after.trim_start().starts_with('(')
                    && (start == 0 || !line.as_bytes()[start - 1].is_ascii_alphanumeric())
                {
                    return Some((i + 1, line[..start].chars().count() + 1));
                }
            }
            from = start + 3;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use super::{find_fn, ScriptHost, ScriptLimits};

    #[test]
    fn a_script_or_module_edited_while_the_process_runs_is_compiled_again() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("lib")).unwrap();
        let lib = dir.path().join("lib/h.rhai");
        let path = dir.path().join("s.rhai");
        std::fs::write(&lib, "fn one() { 1 }\n").unwrap();
        std::fs::write(&path, "import \"h\" as h;\nfn select(ctx) { h::one() }\n").unwrap();
        let host = ScriptHost::default();
        let first = host.load(&path).unwrap();
        assert!(first.defines("select", 1) && !first.defines("score", 2));
        // Unchanged: the compiled script is the cached one (the same syntax tree).
        let again = host.load(&path).unwrap();
        assert!(std::sync::Arc::ptr_eq(&first.ast, &again.ast));
        // The script edited: compiled again.
        std::fs::write(
            &path,
            "import \"h\" as h;\nfn score(ctx, j) { h::one() * 2.0 }\n",
        )
        .unwrap();
        let edited = host.load(&path).unwrap();
        assert!(edited.defines("score", 2) && !edited.defines("select", 1));
        // Only its module edited: compiled again too.
        std::fs::write(&lib, "fn one() { 1.5 }\n").unwrap();
        let module_edited = host.load(&path).unwrap();
        assert!(!std::sync::Arc::ptr_eq(&edited.ast, &module_edited.ast));
    }

    /// Two hosts in one process, each with its own sink, loading scripts on two threads at
    /// once: each sink receives exactly its own scripts' messages, and a host without a sink
    /// sends them nowhere (in particular not to the other hosts).
    #[test]
    fn each_host_receives_only_its_own_scripts_messages() {
        let dir = tempfile::tempdir().unwrap();
        let script = |name: &str, word: &str| {
            let path = dir.path().join(name);
            let text = format!("fn params() {{ print(\"{word}\"); debug(1); #{{}} }}\n");
            std::fs::write(&path, text).unwrap();
            path
        };
        let (a, b) = (script("a.rhai", "from a"), script("b.rhai", "from b"));
        let sink = |seen: &Arc<Mutex<Vec<String>>>| {
            let seen = seen.clone();
            move |m: &super::ScriptMessage| seen.lock().unwrap().push(m.to_string())
        };
        let (seen_a, seen_b) = (Arc::default(), Arc::default());
        let host_a = ScriptHost::with_output(ScriptLimits::default(), sink(&seen_a));
        let host_b = ScriptHost::with_output(ScriptLimits::default(), sink(&seen_b));
        let silent = ScriptHost::default();
        std::thread::scope(|s| {
            for (host, path) in [(&host_a, &a), (&host_b, &b), (&silent, &a)] {
                s.spawn(move || {
                    for _ in 0..3 {
                        host.load(path).unwrap().declared("params", host).unwrap();
                    }
                });
            }
        });
        let shown = |path: &std::path::Path, word: &str| {
            let p = path.display();
            let once = [
                format!("{p}:1:15: load: {word}"),
                format!("{p}:1:32: load: [debug] 1"),
            ];
            once.iter().cycle().take(6).cloned().collect::<Vec<_>>()
        };
        assert_eq!(*seen_a.lock().unwrap(), shown(&a, "from a"));
        assert_eq!(*seen_b.lock().unwrap(), shown(&b, "from b"));
        // A clone with other limits shares the sink.
        let tight = host_a.with_limits(ScriptLimits {
            max_operations: 1_000,
            ..ScriptLimits::default()
        });
        tight.load(&b).unwrap().declared("params", &tight).unwrap();
        assert_eq!(seen_a.lock().unwrap().len(), 8);
        assert_eq!(seen_b.lock().unwrap().len(), 6);
    }

    #[test]
    fn finds_function_definitions() {
        let text = "// fn select is below\nconst X = 1;\n  fn select (ctx) {\n}\nfn selected(x) {}";
        assert_eq!(find_fn(text, "select"), Some((3, 3)));
        assert_eq!(find_fn(text, "selected"), Some((5, 1)));
        assert_eq!(find_fn(text, "prior"), None);
    }
}
