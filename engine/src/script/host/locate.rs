//! Where a limit stopped a script.
//!
//! Rhai passes its "system" errors (the operations limit, the call depth, a data size) straight
//! up through every script function, overwriting their position with each call site's, so the
//! error that reaches the host carries no position at all. To still say where it happened, a
//! failed call is run again — same script, same context, same generator state — on an engine
//! with a debugger that records the position and the script call stack of every node it visits;
//! the last one recorded is where the limit hit. The fast path pays nothing for this. Driver
//! scripts, which have side effects and cannot be re-run, keep the tracer on from the start.
//!
//! The re-run is given at most [`RERUN_BUDGET`] of wall-clock time: a script stopped by its time
//! limit (or by an operations limit the slower tracer does not reach in that time) is then
//! located where it was running when the re-run stopped — in a runaway loop, the loop.

use std::cell::RefCell;
use std::time::Duration;

use rhai::debugger::{DebuggerCommand, DebuggerEvent};
use rhai::{ASTNode, Engine, EvalAltResult, Expr, Stmt};

use super::engine::{sandboxed_engine, ScriptLimits};
pub(crate) use crate::script::errors::Trace;

/// The longest a re-run to locate a limit may take.
pub(crate) const RERUN_BUDGET: Duration = Duration::from_secs(2);

/// The time budget of a re-run under `limits`.
pub(crate) fn rerun_budget(limits: &ScriptLimits) -> Duration {
    limits.time_limit().min(RERUN_BUDGET)
}

thread_local! {
    /// Where the traced run on this thread has been. Per-call state: [`reset`] clears it
    /// before each traced run and [`last`] reads it right after.
    static TRACE: RefCell<Trace> = RefCell::new(Trace::default());
}

/// Whether `err` is one whose position Rhai loses: a limit or a termination.
pub(crate) fn is_unpositioned_limit(err: &EvalAltResult) -> bool {
    let mut inner = err;
    while let EvalAltResult::ErrorInFunctionCall(_, _, nested, _) = inner {
        inner = nested;
    }
    inner.is_system_exception() && inner.position().is_none()
}

/// Makes `engine` record, at every node it evaluates, the node's position and call stack.
pub(crate) fn install_tracer(engine: &mut Engine) {
    // Rhai marks its debugger API deprecated only to say it is volatile ("This API is NOT
    // deprecated"); it is the one way to see positions inside a run.
    #[allow(deprecated)]
    engine.register_debugger(
        |_, debugger| debugger,
        |context, event, node, source, position| {
            // Only steps: when an error unwinds, the exit events report the functions' ends.
            if !matches!(event, DebuggerEvent::Step | DebuggerEvent::Start) {
                return Ok(DebuggerCommand::StepInto);
            }
            TRACE.with(|trace| {
                let mut trace = trace.borrow_mut();
                if !position.is_none() {
                    trace.position = position;
                    if trace.source.as_deref() != source {
                        trace.source = source.map(str::to_string);
                    }
                    let is_call = match node {
                        ASTNode::Expr(Expr::FnCall(call, _) | Expr::MethodCall(call, _))
                        | ASTNode::Stmt(Stmt::FnCall(call, _)) => !call.is_operator_call(),
                        _ => false,
                    };
                    if is_call {
                        trace.call = position;
                    }
                }
                if let Some(debugger) = context.debugger() {
                    let stack = debugger.call_stack();
                    let changed = stack.len() != trace.calls.len()
                        || stack.last().map(|f| &f.fn_name) != trace.calls.last();
                    if changed {
                        trace.calls = stack.iter().map(|f| f.fn_name.clone()).collect();
                    }
                }
            });
            Ok(DebuggerCommand::StepInto)
        },
    );
}

/// Clears the trace before a traced run.
pub(crate) fn reset() {
    TRACE.with(|trace| *trace.borrow_mut() = Trace::default());
}

/// The trace of the last traced run.
pub(crate) fn last() -> Trace {
    TRACE.with(|trace| trace.borrow().clone())
}

/// A tracing engine for `limits` (the sandbox plus the tracer). Built for each re-run (about
/// 0.3 ms, only after a call failed), so that no engine outlives the host that ran the script.
pub(crate) fn tracing_engine(limits: &ScriptLimits) -> Engine {
    let mut engine = sandboxed_engine(limits);
    install_tracer(&mut engine);
    engine
}

/// Runs `call` again on the tracing engine and returns where it stopped, if it failed the same
/// way (a limit) again.
pub(crate) fn locate(
    limits: &ScriptLimits,
    call: impl FnOnce(&Engine) -> Result<(), Box<EvalAltResult>>,
) -> Option<Trace> {
    let engine = tracing_engine(limits);
    reset();
    match call(&engine) {
        Err(err) if is_unpositioned_limit(&err) => Some(last()),
        _ => None,
    }
}
