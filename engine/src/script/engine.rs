//! The sandboxed Rhai engine, its limits, and the per-thread engines and compiled scripts.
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

use rhai::module_resolvers::DummyModuleResolver;
use rhai::{Engine, Scope, AST};

use super::errors::ScriptLoadError;

/// The sandbox of a script: how much it may compute and hold.
///
/// Rhai's own limits are unlimited (or small in debug builds); these defaults are generous
/// enough for every shipped script at N = 12 and stop a runaway script within seconds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ScriptLimits {
    /// Operations one call (`select`, `prior`, or a whole driver run) may take.
    pub max_operations: u64,
    /// How deeply script functions may call each other (recursion depth). Each level costs
    /// native stack: in a debug build about 64 levels fill a 2 MiB thread, so stay well below.
    pub max_call_levels: usize,
    /// How deeply expressions may nest at the top level of a script (checked when compiling).
    pub max_expr_depth: usize,
    /// How deeply expressions may nest inside functions (checked when compiling).
    pub max_function_expr_depth: usize,
    /// Longest string, in bytes.
    pub max_string_size: usize,
    /// Most elements of an array (nested arrays count their elements too).
    pub max_array_size: usize,
    /// Most entries of an object map (nested maps count too).
    pub max_map_size: usize,
}

impl ScriptLimits {
    /// The default operations limit: a few seconds of script work in a release build.
    pub const DEFAULT_MAX_OPERATIONS: u64 = 50_000_000;
}

impl Default for ScriptLimits {
    fn default() -> Self {
        ScriptLimits {
            max_operations: Self::DEFAULT_MAX_OPERATIONS,
            // Each script call level costs native stack (much more in debug builds); 24 levels
            // fit a 2 MiB worker thread in debug and leave room for any look-ahead recursion.
            max_call_levels: 24,
            max_expr_depth: 64,
            max_function_expr_depth: 48,
            max_string_size: 1 << 20,
            max_array_size: 1 << 20,
            max_map_size: 1 << 16,
        }
    }
}

/// A new sandboxed engine with the whole script API for strategies and priors registered: no
/// `eval`, no modules, `print` and `debug` go nowhere, undeclared variables are compile errors.
pub fn sandboxed_engine(limits: &ScriptLimits) -> Engine {
    let mut engine = Engine::new();
    apply_limits(&mut engine, limits);
    engine.disable_symbol("eval");
    engine.disable_symbol("import");
    engine.set_module_resolver(DummyModuleResolver::new());
    engine.set_max_modules(0);
    engine.on_print(|_| {});
    engine.on_debug(|_, _, _| {});
    engine.set_strict_variables(true);
    super::functions::register(&mut engine);
    super::belief::register(&mut engine);
    super::context::register(&mut engine);
    super::sample::register(&mut engine);
    super::prior::register(&mut engine);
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

/// What a script must define to play a role: `fn select(ctx)` for a strategy, `fn prior(ctx, j)`
/// for a prior.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    /// The function's name.
    pub name: &'static str,
    /// Its number of parameters.
    pub params: usize,
    /// How it is written, for messages: `select(ctx)`.
    pub signature: &'static str,
    /// The role, for messages: `strategy`.
    pub role: &'static str,
}

/// A compiled script ready to be called on this thread's engine.
#[derive(Clone)]
pub(crate) struct Script {
    /// The path as the user gave it, for messages.
    pub shown: String,
    /// The compiled script.
    pub ast: Arc<AST>,
    /// Line and column of the entry function's definition (1-based).
    pub entry_at: (usize, usize),
}

impl Script {
    /// `path:line:column (fn name)`: where the entry function is, for messages.
    pub fn entry_label(&self, entry: &Entry) -> String {
        format!(
            "{}:{}:{} (fn {})",
            self.shown, self.entry_at.0, self.entry_at.1, entry.name
        )
    }
}

thread_local! {
    /// This thread's sandboxed engines, one per set of limits (almost always just one).
    static ENGINES: RefCell<Vec<(ScriptLimits, Rc<Engine>)>> = const { RefCell::new(Vec::new()) };
    /// This thread's compiled scripts, by canonical path and limits.
    static SCRIPTS: RefCell<HashMap<(PathBuf, ScriptLimits), Script>> = RefCell::new(HashMap::new());
}

/// This thread's sandboxed engine for `limits`, built on first use.
///
/// Returned as an `Rc` so that no borrow of the thread's table is held while a script runs (a
/// driver script's `run_trial` calls strategy scripts from inside a script call).
pub(crate) fn thread_engine(limits: &ScriptLimits) -> Rc<Engine> {
    ENGINES.with(|engines| {
        if let Some((_, engine)) = engines.borrow().iter().find(|(l, _)| l == limits) {
            return engine.clone();
        }
        let engine = Rc::new(sandboxed_engine(limits));
        engines.borrow_mut().push((*limits, engine.clone()));
        engine
    })
}

/// Loads the script at `path` for the role `entry`, compiling it once per thread (a file edited
/// while the process runs is not read again).
pub(crate) fn load(
    path: &Path,
    limits: &ScriptLimits,
    entry: &Entry,
) -> Result<Script, ScriptLoadError> {
    let shown = path.display().to_string();
    let canonical = path.canonicalize().map_err(|cause| ScriptLoadError::Read {
        path: shown.clone(),
        cause,
    })?;
    let key = (canonical, *limits);
    if let Some(script) = SCRIPTS.with(|scripts| scripts.borrow().get(&key).cloned()) {
        return Ok(Script { shown, ..script });
    }
    let text = std::fs::read_to_string(path).map_err(|cause| ScriptLoadError::Read {
        path: shown.clone(),
        cause,
    })?;
    let engine = thread_engine(limits);
    let script = compile(&engine, &Scope::new(), &text, &shown, entry)?;
    SCRIPTS.with(|scripts| scripts.borrow_mut().insert(key, script.clone()));
    Ok(script)
}

/// Compiles `text` (shown in messages as `shown`) and checks that it defines `entry`.
pub(crate) fn compile(
    engine: &Engine,
    scope: &Scope,
    text: &str,
    shown: &str,
    entry: &Entry,
) -> Result<Script, ScriptLoadError> {
    let mut ast = engine
        .compile_with_scope(scope, text)
        .map_err(|err| ScriptLoadError::syntax(shown, &err))?;
    ast.set_source(shown);
    let defined = ast
        .iter_functions()
        .any(|f| f.name == entry.name && f.params.len() == entry.params);
    if entry.params > 0 && !defined {
        let found: Vec<String> = ast
            .iter_functions()
            .map(|f| format!("{}({})", f.name, f.params.join(", ")))
            .collect();
        let (line, column) = find_fn(text, entry.name).unwrap_or((1, 1));
        return Err(ScriptLoadError::MissingEntry {
            path: shown.to_string(),
            line,
            column,
            signature: entry.signature,
            role: entry.role,
            found: if found.is_empty() {
                "it defines no functions".to_string()
            } else {
                format!("it defines {}", found.join(", "))
            },
        });
    }
    let entry_at = find_fn(text, entry.name).unwrap_or((1, 1));
    Ok(Script {
        shown: shown.to_string(),
        ast: Arc::new(ast),
        entry_at,
    })
}

/// Whether a strategy script declares itself a bound: it defines `fn bound()`, and calling it
/// gives `true`. Any other return value is an error naming the script.
pub(crate) fn declares_bound(
    script: &Script,
    limits: &ScriptLimits,
) -> Result<bool, ScriptLoadError> {
    if !script
        .ast
        .iter_functions()
        .any(|f| f.name == "bound" && f.params.is_empty())
    {
        return Ok(false);
    }
    let engine = thread_engine(limits);
    let options = rhai::CallFnOptions::new().eval_ast(false);
    let value = engine
        .call_fn_with_options::<rhai::Dynamic>(options, &mut Scope::new(), &script.ast, "bound", ())
        .map_err(|err| ScriptLoadError::Bound {
            path: script.shown.clone(),
            message: err.to_string(),
        })?;
    value.as_bool().map_err(|_| ScriptLoadError::Bound {
        path: script.shown.clone(),
        message: format!(
            "fn bound() returned {}; it must return true (or be left out for a strategy)",
            super::convert::describe(&value)
        ),
    })
}

/// Line and column (1-based) of the first `fn name(` in `text`.
fn find_fn(text: &str, name: &str) -> Option<(usize, usize)> {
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
    use super::find_fn;

    #[test]
    fn finds_function_definitions() {
        let text = "// fn select is below\nconst X = 1;\n  fn select (ctx) {\n}\nfn selected(x) {}";
        assert_eq!(find_fn(text, "select"), Some((3, 3)));
        assert_eq!(find_fn(text, "selected"), Some((5, 1)));
        assert_eq!(find_fn(text, "prior"), None);
    }
}
