//! Where `print` and `debug` of strategy and prior scripts go: a sink the program installs.
//!
//! The library never prints (ARCHITECTURE.md): a script's `print(x)` and `debug(x)` become a
//! [`ScriptMessage`] — the text, the script file, line and column of the call, and the moment
//! (loading, a prior's joint, a trial's step) — handed to the sink set with [`set_output`].
//! Without one, messages are discarded. `lockbox run`, `sweep` and `script` install a sink that
//! writes them to stderr, one line each.
//!
//! Rhai's own print callback does not see where `print` was called, so `print` is registered
//! again here for every type Rhai prints (a registered function takes precedence over Rhai's
//! package of the same signature) with the call's position; `debug` has it from Rhai.

use std::cell::Cell;
use std::fmt;
use std::sync::{Arc, RwLock};

use rhai::{Array, Dynamic, Engine, ImmutableString, Map, NativeCallContext, Position, FLOAT};

/// When a script printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Moment {
    /// While it was loaded (`fn params()`, `fn bound()`, `fn untried_first()`).
    Load,
    /// While a strategy decided step `t`.
    Step(usize),
    /// While a prior gave joint `j`'s weights.
    Prior(usize),
}

impl fmt::Display for Moment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Moment::Load => write!(f, "load"),
            Moment::Step(t) => write!(f, "step {t}"),
            Moment::Prior(j) => write!(f, "prior of joint {j}"),
        }
    }
}

/// One `print` or `debug` of a script.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptMessage {
    /// The script file (the imported module's file for a call inside one).
    pub script: String,
    /// 1-based line of the call (0 if unknown).
    pub line: usize,
    /// 1-based column of the call (0 if unknown).
    pub column: usize,
    /// When it was printed.
    pub moment: Moment,
    /// `debug` rather than `print`.
    pub debug: bool,
    /// What was printed.
    pub text: String,
}

impl fmt::Display for ScriptMessage {
    /// `strategies/mine.rhai:12:5: step 3: text` (`[debug]` before the text for `debug`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = if self.debug { "[debug] " } else { "" };
        write!(
            f,
            "{}:{}:{}: {}: {kind}{}",
            self.script, self.line, self.column, self.moment, self.text
        )
    }
}

/// What receives script messages.
pub type ScriptOutput = Arc<dyn Fn(&ScriptMessage) + Send + Sync>;

/// The process's sink; `None` discards.
static OUTPUT: RwLock<Option<ScriptOutput>> = RwLock::new(None);

thread_local! {
    /// What the script running on this thread is doing, for messages.
    static MOMENT: Cell<Moment> = const { Cell::new(Moment::Load) };
}

/// Sends every later `print` and `debug` of strategy and prior scripts, on every thread, to
/// `sink` (replacing any sink set before).
pub fn set_output(sink: impl Fn(&ScriptMessage) + Send + Sync + 'static) {
    *OUTPUT.write().unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(sink));
}

/// Discards script messages again (the default).
pub fn clear_output() {
    *OUTPUT.write().unwrap_or_else(|e| e.into_inner()) = None;
}

/// Marks what the scripts of this thread are doing until the guard is dropped.
pub(crate) struct MomentGuard(Moment);

impl MomentGuard {
    /// From now until drop, messages say `moment`.
    pub(crate) fn set(moment: Moment) -> MomentGuard {
        MomentGuard(MOMENT.with(|m| m.replace(moment)))
    }
}

impl Drop for MomentGuard {
    fn drop(&mut self) {
        MOMENT.with(|m| m.set(self.0));
    }
}

/// Hands a message to the sink, if there is one.
fn emit(source: Option<&str>, at: Position, debug: bool, text: &str) {
    let sink = OUTPUT.read().unwrap_or_else(|e| e.into_inner()).clone();
    if let Some(sink) = sink {
        sink(&ScriptMessage {
            script: source.unwrap_or("script").to_string(),
            line: at.line().unwrap_or(0),
            column: at.position().unwrap_or(0),
            moment: MOMENT.with(Cell::get),
            debug,
            text: text.to_string(),
        });
    }
}

/// The text `print` shows for `value`: its `to_string`, as Rhai's own `print` does.
fn printed(ctx: &NativeCallContext, value: Dynamic) -> String {
    if value.is_string() {
        return value.to_string();
    }
    ctx.call_native_fn::<ImmutableString>("to_string", (value.clone(),))
        .map(|s| s.to_string())
        .unwrap_or_else(|_| value.to_string())
}

fn print_value(ctx: NativeCallContext, value: Dynamic) -> ImmutableString {
    let text = printed(&ctx, value);
    emit(ctx.call_source(), ctx.call_position(), false, &text);
    ImmutableString::new()
}

/// Routes `print` and `debug` of strategy and prior scripts to the sink.
pub(crate) fn register(engine: &mut Engine) {
    // Rhai passes what `print` returns to its print callback; here the text has been sent
    // already, with its position.
    engine.on_print(|_| {});
    engine.on_debug(|text, source, at| emit(source, at, true, text));
    engine
        .register_fn("print", |ctx: NativeCallContext, x: Dynamic| {
            print_value(ctx, x)
        })
        .register_fn("print", |ctx: NativeCallContext, x: ImmutableString| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext, x: char| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext, x: bool| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext, x: FLOAT| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext, x: ()| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext, x: Array| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext, x: Map| {
            print_value(ctx, x.into())
        })
        .register_fn("print", |ctx: NativeCallContext| {
            print_value(ctx, ImmutableString::new().into())
        });
}
