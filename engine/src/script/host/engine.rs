//! The sandboxed Rhai engine and the per-thread engines and compiled scripts.
//!
//! Measured on 2 cores: one `Engine`/`AST` shared by two threads gives no speedup while one
//! per worker thread gives ~2×, and building an engine costs ~0.3 ms. So each thread builds
//! one engine per set of limits, once, and compiles each script file once; the objects handed out
//! (compiled scripts) carry their own `Arc<AST>` and fetch the thread's engine at each call.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Duration;

use crate::script::api;
use rhai::module_resolvers::DummyModuleResolver;
use rhai::{CallFnOptions, Dynamic, Engine, EvalAltResult, FuncArgs, Scope, AST};

use super::load::{self, Unit};
use crate::script::errors::ScriptLoadError;
use crate::script::guard::{self, Deadline};
pub(crate) use crate::script::limits::ScriptLimits;
use crate::script::output::{Moment, MomentGuard};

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
    /// called once, on this thread's engine.
    pub(crate) fn declared(
        &self,
        name: &'static str,
        limits: &ScriptLimits,
    ) -> Result<Option<Dynamic>, ScriptLoadError> {
        if !self.defines(name, 0) {
            return Ok(None);
        }
        let _moment = MomentGuard::set(Moment::Load);
        let engine = thread_engine(limits);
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

thread_local! {
    /// This thread's sandboxed engines, one per set of limits (almost always just one).
    static ENGINES: RefCell<Vec<(ScriptLimits, Rc<Engine>)>> = const { RefCell::new(Vec::new()) };
    /// This thread's compiled scripts, by canonical path and limits, with the stamps of the
    /// files each was compiled from.
    static SCRIPTS: RefCell<Compiled> = RefCell::new(HashMap::new());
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

/// This thread's engine of strategy and prior scripts for `limits`, built on first use: the
/// sandbox, with `print` and `debug` going to the program's sink ([`crate::script::output`]).
///
/// Returned as an `Rc` so that no borrow of the thread's table is held while a script runs (a
/// driver script's `run_trial` calls strategy scripts from inside a script call).
pub(crate) fn thread_engine(limits: &ScriptLimits) -> Rc<Engine> {
    ENGINES.with(|engines| {
        if let Some((_, engine)) = engines.borrow().iter().find(|(l, _)| l == limits) {
            return engine.clone();
        }
        let mut engine = sandboxed_engine(limits);
        crate::script::output::register(&mut engine);
        let engine = Rc::new(engine);
        engines.borrow_mut().push((*limits, engine.clone()));
        engine
    })
}

/// Loads the strategy or prior script at `path`, compiling it (and the modules it imports)
/// once per thread while its files stay as they were: a file edited while the process runs (a
/// long driver script, a notebook embedding the engine) is compiled again at its next load,
/// never served stale. Checking costs one `stat` per file per load; loads happen per trial,
/// never while a script runs.
pub(crate) fn load(path: &Path, limits: &ScriptLimits) -> Result<Script, ScriptLoadError> {
    let shown = path.display().to_string();
    let canonical = path.canonicalize().map_err(|cause| ScriptLoadError::Read {
        path: shown.clone(),
        cause,
    })?;
    let key = (canonical.clone(), *limits);
    let cached = SCRIPTS.with(|scripts| scripts.borrow().get(&key).cloned());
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
    let engine = thread_engine(limits);
    let unit = Unit::Functions {
        file: canonical,
        limits: *limits,
    };
    let script = load::compile(&engine, &Scope::new(), &text, &shown, &unit)?;
    // The script's own stamp from before it was read (an edit while it compiled shows as a
    // change next time); its modules' from after.
    let mut stamped = before;
    stamped.extend(stamps(&script.files[1..]));
    SCRIPTS.with(|scripts| scripts.borrow_mut().insert(key, (script.clone(), stamped)));
    Ok(script)
}

/// The files the strategy or prior script at `path` is made of: the script, then every module
/// it imports (for hashing what a sweep uses).
pub(crate) fn script_files(
    path: &Path,
    limits: &ScriptLimits,
) -> Result<Vec<PathBuf>, ScriptLoadError> {
    Ok(load(path, limits)?.files.to_vec())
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
pub(crate) fn declares_bound(
    script: &Script,
    limits: &ScriptLimits,
) -> Result<bool, ScriptLoadError> {
    declared_flag(
        script,
        "bound",
        "true (or be left out for a strategy)",
        limits,
    )
    .map(|flag| flag == Some(true))
}

/// What `fn name()` returns, which must be a boolean (`must` says which, for messages).
pub(crate) fn declared_flag(
    script: &Script,
    name: &'static str,
    must: &str,
    limits: &ScriptLimits,
) -> Result<Option<bool>, ScriptLoadError> {
    let Some(value) = script.declared(name, limits)? else {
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
    use super::{find_fn, load, ScriptLimits};

    #[test]
    fn a_script_or_module_edited_while_the_process_runs_is_compiled_again() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("lib")).unwrap();
        let lib = dir.path().join("lib/h.rhai");
        let path = dir.path().join("s.rhai");
        std::fs::write(&lib, "fn one() { 1 }\n").unwrap();
        std::fs::write(&path, "import \"h\" as h;\nfn select(ctx) { h::one() }\n").unwrap();
        let limits = ScriptLimits::default();
        let first = load(&path, &limits).unwrap();
        assert!(first.defines("select", 1) && !first.defines("score", 2));
        // Unchanged: the compiled script is the cached one (the same syntax tree).
        let again = load(&path, &limits).unwrap();
        assert!(std::sync::Arc::ptr_eq(&first.ast, &again.ast));
        // The script edited: compiled again.
        std::fs::write(
            &path,
            "import \"h\" as h;\nfn score(ctx, j) { h::one() * 2.0 }\n",
        )
        .unwrap();
        let edited = load(&path, &limits).unwrap();
        assert!(edited.defines("score", 2) && !edited.defines("select", 1));
        // Only its module edited: compiled again too.
        std::fs::write(&lib, "fn one() { 1.5 }\n").unwrap();
        let module_edited = load(&path, &limits).unwrap();
        assert!(!std::sync::Arc::ptr_eq(&edited.ast, &module_edited.ast));
    }

    #[test]
    fn finds_function_definitions() {
        let text = "// fn select is below\nconst X = 1;\n  fn select (ctx) {\n}\nfn selected(x) {}";
        assert_eq!(find_fn(text, "select"), Some((3, 3)));
        assert_eq!(find_fn(text, "selected"), Some((5, 1)));
        assert_eq!(find_fn(text, "prior"), None);
    }
}
