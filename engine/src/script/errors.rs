//! Script errors as users read them: `file:line:column: what happened and what to do`.
//!
//! Rhai nests an error raised inside a script function in `ErrorInFunctionCall`, whose own
//! position is the call site; the real position is the innermost error's, so that is the one
//! reported, followed by the chain of functions it happened in.

use rhai::{EvalAltResult, ImmutableString, ParseError, Position};
use thiserror::Error;

use super::limits::ScriptLimits;

/// A script that could not be loaded.
#[derive(Debug, Error)]
pub enum ScriptLoadError {
    /// The file could not be read.
    #[error("{path}: cannot read the script: {cause}")]
    Read {
        /// The path as given.
        path: String,
        /// The I/O error.
        cause: std::io::Error,
    },
    /// The script does not parse.
    #[error("{path}:{line}:{column}: syntax error: {message}")]
    Syntax {
        /// The path as given.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser expected.
        message: String,
    },
    /// The script lacks the function its role needs.
    #[error("{path}:{line}:{column}: a {role} script must define `fn {signature}`, and this one does not ({found})")]
    MissingEntry {
        /// The path as given.
        path: String,
        /// Where a function of that name with the wrong parameters is, else 1.
        line: usize,
        /// Its column, else 1.
        column: usize,
        /// The function expected, e.g. `prior(ctx, j)`.
        signature: &'static str,
        /// `strategy`, `prior`.
        role: &'static str,
        /// The functions it does define.
        found: String,
    },
    /// A function the host calls once when loading (`fn bound()`, `fn untried_first()`,
    /// `fn params()`) failed or returned something it cannot use.
    #[error("{path}:{line}:{column}: fn {function}(): {message}")]
    Declaration {
        /// The path as given.
        path: String,
        /// Line of the function.
        line: usize,
        /// Its column.
        column: usize,
        /// The function.
        function: &'static str,
        /// What went wrong.
        message: String,
    },
    /// A strategy script that defines both, or neither, of `fn select(ctx)` and `fn score(ctx, j)`.
    #[error("{path}:{line}:{column}: {message}")]
    Entry {
        /// The path as given.
        path: String,
        /// Where the offending function is (1 if none).
        line: usize,
        /// Its column.
        column: usize,
        /// What is wrong and what to do.
        message: String,
    },
    /// Code outside functions other than `import` and `const`.
    #[error("{path}:{line}:{column}: {what} holds only `fn` definitions, `import` and `const` outside functions: {why}")]
    TopLevel {
        /// The path as given (a module's path for a module).
        path: String,
        /// 1-based line of the statement.
        line: usize,
        /// Its column.
        column: usize,
        /// `a strategy or prior script`, `a lib module`.
        what: &'static str,
        /// Why it is refused and what to do.
        why: &'static str,
    },
    /// An `import` that cannot be resolved.
    #[error("{path}:{line}:{column}: {message}")]
    Import {
        /// The path as given.
        path: String,
        /// 1-based line of the import.
        line: usize,
        /// Its column.
        column: usize,
        /// What is wrong (the module's own error, with its file and line, for a bad module).
        message: String,
    },
    /// Parameters the script does not declare, or of the wrong type.
    #[error("{path}:{line}:{column}: {message}")]
    Params {
        /// The path as given.
        path: String,
        /// Line of `fn params()` (1 if none).
        line: usize,
        /// Its column.
        column: usize,
        /// What does not fit.
        message: String,
    },
}

impl ScriptLoadError {
    /// A syntax error from Rhai's parser.
    pub(crate) fn syntax(path: &str, err: &ParseError) -> ScriptLoadError {
        let (line, column) = line_column(err.position());
        let mut message = err.err_type().to_string();
        if message.contains("'eval'") {
            message.push_str(" (eval is not available to scripts)");
        }
        ScriptLoadError::Syntax {
            path: path.to_string(),
            line,
            column,
            message,
        }
    }
}

/// A script that failed while running, at a position in its file.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{path}:{line}:{column}: {message}")]
pub struct ScriptError {
    /// The script's path as given.
    pub path: String,
    /// 1-based line (0 when Rhai gave no position).
    pub line: usize,
    /// 1-based column (0 when Rhai gave no position).
    pub column: usize,
    /// What happened, what to do, and the chain of script functions it happened in.
    pub message: String,
}

impl ScriptError {
    /// The positioned error for a Rhai run-time error of script `path`.
    pub(crate) fn from_eval(path: &str, err: &EvalAltResult, limits: &ScriptLimits) -> ScriptError {
        ScriptError::from_eval_traced(path, err, limits, None, true)
    }

    /// The same, with the trace of a re-run ([`super::locate`]) for the errors whose position
    /// Rhai loses. The call chain lists the functions below the host's entry point, so a
    /// traced call stack drops its first frame when the host called a function (`entered`).
    pub(crate) fn from_eval_traced(
        path: &str,
        err: &EvalAltResult,
        limits: &ScriptLimits,
        trace: Option<&Trace>,
        entered: bool,
    ) -> ScriptError {
        let mut calls = Vec::new();
        let mut position = err.position();
        let mut inner = err;
        // A function of an imported module has the module's file as its source: an error
        // inside it is at a line of that file.
        let mut file = path.to_string();
        while let EvalAltResult::ErrorInFunctionCall(name, source, nested, at) = inner {
            calls.push(name.to_string());
            if !at.is_none() {
                position = *at;
            }
            if !source.is_empty() {
                file = source.clone();
            }
            inner = nested;
        }
        if !inner.position().is_none() {
            position = inner.position();
        }
        if let Some(trace) = trace.filter(|_| inner.position().is_none()) {
            let at_call =
                matches!(inner, EvalAltResult::ErrorStackOverflow(_)) && !trace.call.is_none();
            position = if at_call { trace.call } else { trace.position };
            if let Some(source) = &trace.source {
                file = source.clone();
            }
            calls = trace
                .calls
                .iter()
                .skip(usize::from(entered))
                .map(|name| name.to_string())
                .collect();
        }
        let mut message = describe(inner, limits);
        if !calls.is_empty() {
            message.push_str(&format!(" (in {})", call_chain(&calls)));
        }
        let (line, column) = line_column(position);
        ScriptError {
            path: file,
            line,
            column,
            message,
        }
    }
}

/// `fn select → fn down (×23)`: the functions an error happened in, repeats folded.
fn call_chain(calls: &[String]) -> String {
    let mut parts: Vec<(String, usize)> = Vec::new();
    for name in calls {
        let shown = if name.starts_with("anon$") {
            "a closure".to_string()
        } else {
            format!("fn {name}")
        };
        match parts.last_mut() {
            Some((last, count)) if *last == shown => *count += 1,
            _ => parts.push((shown, 1)),
        }
    }
    let parts: Vec<String> = parts
        .into_iter()
        .map(|(name, count)| {
            if count > 1 {
                format!("{name} (×{count})")
            } else {
                name
            }
        })
        .collect();
    parts.join(" → ")
}

/// Line and column (1-based; 0 when unknown) of a Rhai position.
pub(crate) fn line_column(position: Position) -> (usize, usize) {
    (
        position.line().unwrap_or(0),
        position.position().unwrap_or(0),
    )
}

/// The message for the innermost error, without Rhai's position suffix.
fn describe(err: &EvalAltResult, limits: &ScriptLimits) -> String {
    use EvalAltResult as E;
    match err {
        E::ErrorTooManyOperations(_) => format!(
            "the script was stopped after {} operations (an endless loop, or more work than the limit allows); make it cheaper, or raise the operations limit `max_operations`",
            limits.max_operations
        ),
        E::ErrorStackOverflow(_) => format!(
            "script functions called each other more than {} levels deep (runaway recursion?); make the recursion shallower, or raise ScriptLimits::max_call_levels",
            limits.max_call_levels
        ),
        E::ErrorDataTooLarge(what, _) => {
            let (kind, limit) = if what.contains("string") {
                ("a string longer than", format!("{} bytes", limits.max_string_size))
            } else if what.contains("map") {
                ("an object map larger than", format!("{} entries", limits.max_map_size))
            } else {
                ("an array larger than", format!("{} elements", limits.max_array_size))
            };
            format!("the script built {kind} the limit of {limit} (ScriptLimits); keep its data smaller")
        }
        // The one door to programs and the network is the driver's, and only under a grant.
        E::ErrorFunctionNotFound(signature, _) if signature.starts_with("connect_robot ") => format!(
            "there is no function {signature} here: connect_robot(address, timeout) exists only in driver scripts (`lockbox script --allow-robot ADDRESS FILE`); a strategy or prior script cannot start a program, reach a robot or open a connection"
        ),
        E::ErrorFunctionNotFound(signature, _) => format!(
            "there is no function {signature}; scripts can call Rhai's built-ins and the lockbox API (strategies/README.md), and have no file, network, eval or module access"
        ),
        E::ErrorVariableNotFound(name, _) => {
            format!("unknown variable {name} (a script function sees only its parameters and its own variables)")
        }
        E::ErrorModuleNotFound(name, _) => format!("there is no module {name:?} here: a script imports modules with a literal name at its top (import \"name\" as h;), resolved from its lib/ folder when it is loaded"),
        E::ErrorTooManyModules(..) => "the script imported too many modules in one call".to_string(),
        err if super::guard::is_time_up(err) => format!(
            "the script was stopped after {} s (an endless loop, or more work than the limit allows); make it cheaper, or raise the time limit `max_seconds`",
            limits.max_seconds
        ),
        E::ErrorRuntime(value, _) => value.to_string(),
        other => {
            let text = other.to_string();
            let suffix = format!(" ({})", other.position());
            text.strip_suffix(&suffix).unwrap_or(&text).to_string()
        }
    }
}

/// The last node a traced script visited: filled by the host's re-run
/// ([`crate::script::host::locate`]), read here to say where a limit stopped a script.
#[derive(Clone, Debug, Default)]
pub(crate) struct Trace {
    /// Its position.
    pub(crate) position: Position,
    /// The position of the last function call it evaluated (where a call-depth limit hits).
    pub(crate) call: Position,
    /// The script functions it was in, outermost first.
    pub(crate) calls: Vec<ImmutableString>,
    /// The file it was in, when Rhai knows it (an imported module's own file).
    pub(crate) source: Option<String>,
}
