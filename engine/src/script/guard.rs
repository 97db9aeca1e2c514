//! Bounds on a script call beyond Rhai's operations count: wall-clock time and the size of the
//! data the script holds.
//!
//! Operations alone do not bound time: a Rhai operation that copies or measures a large array is
//! one operation (100,000 `push` calls took 11 s, because Rhai measures the whole array after
//! each), and a map grown with `m[k] = v` is never measured at all by Rhai (a 5-million-entry
//! map was built that way). So every engine of the sandbox also gets
//!
//! - a **deadline**: each call into a script starts a [`Deadline`] (`max_seconds` from now);
//!   Rhai's progress callback reads the clock every [`CLOCK_EVERY`] operations and stops the
//!   script once it has passed;
//! - a **memory scan**: every [`SCAN_EVERY`] operations the next variable the script reads
//!   triggers a measurement of every variable in scope (all active function frames share one
//!   scope), against the same array, map and string limits Rhai applies, so data that Rhai
//!   does not measure is still bounded.
//!
//! Both are thread-local (each worker thread runs its own engine), and a deadline nests: a driver
//! script whose `run_trial` calls strategy scripts gets its own deadline back afterwards.

use std::cell::Cell;
use std::time::{Duration, Instant};

use rhai::{Array, Blob, Dynamic, Engine, EvalAltResult, ImmutableString, Map, Position, Scope};

use super::limits::ScriptLimits;

/// Operations between two readings of the clock (a reading costs about 20 ns; an operation
/// 0.1–0.2 µs).
pub(crate) const CLOCK_EVERY: u64 = 1 << 10;

/// Operations between two scans of the data in scope.
pub(crate) const SCAN_EVERY: u64 = 1 << 14;

/// The token a script stopped by its deadline is terminated with (see [`is_time_up`]).
const TIME_UP: &str = "lockbox: max_seconds";

// Per-call state, not shared state: set when a call starts and cleared when it ends, these
// describe only the script running on this thread (a host's engines share no other state).
thread_local! {
    /// When the script running on this thread must stop.
    static DEADLINE: Cell<Option<Instant>> = const { Cell::new(None) };
    /// Whether the next variable read scans the data in scope.
    static SCAN_DUE: Cell<bool> = const { Cell::new(false) };
}

/// The deadline of one call into a script; the previous deadline (of an enclosing call) comes
/// back when it is dropped.
pub(crate) struct Deadline {
    previous: Option<Instant>,
}

impl Deadline {
    /// A deadline `limits.max_seconds` from now.
    pub(crate) fn start(limits: &ScriptLimits) -> Deadline {
        Deadline::after(limits.time_limit())
    }

    /// A deadline `budget` from now.
    pub(crate) fn after(budget: Duration) -> Deadline {
        let at = Instant::now().checked_add(budget);
        Deadline {
            previous: DEADLINE.with(|d| d.replace(at)),
        }
    }
}

impl Drop for Deadline {
    fn drop(&mut self) {
        DEADLINE.with(|d| d.set(self.previous));
    }
}

/// Whether `err` (innermost) is a script stopped by its deadline.
pub(crate) fn is_time_up(err: &EvalAltResult) -> bool {
    matches!(err, EvalAltResult::ErrorTerminated(token, _)
        if token.read_lock::<ImmutableString>().is_some_and(|t| t.as_str() == TIME_UP))
}

/// Installs the deadline and the memory scan on `engine`.
pub(crate) fn install(engine: &mut Engine, limits: &ScriptLimits) {
    engine.on_progress(|operations| {
        if operations % SCAN_EVERY == 0 {
            SCAN_DUE.with(|due| due.set(true));
        }
        let late = operations % CLOCK_EVERY == 0
            && DEADLINE
                .with(Cell::get)
                .is_some_and(|at| Instant::now() >= at);
        late.then(|| Dynamic::from(ImmutableString::from(TIME_UP)))
    });
    let limits = *limits;
    // Rhai marks `on_var` deprecated only to say it is volatile ("This API is NOT deprecated").
    #[allow(deprecated)]
    engine.on_var(move |_, _, context| {
        if SCAN_DUE.with(Cell::get) {
            SCAN_DUE.with(|due| due.set(false));
            check_scope(context.scope(), &limits)?;
        }
        Ok(None)
    });
}

/// Refuses data in `scope` beyond the limits, as Rhai's own check would.
fn check_scope(scope: &Scope, limits: &ScriptLimits) -> Result<(), Box<EvalAltResult>> {
    for (_, _, value) in scope.iter_raw() {
        check_value(value, limits)?;
    }
    Ok(())
}

/// Refuses `value` if it holds more than the limits allow (nested arrays and maps count their
/// elements too, strings their bytes).
pub(crate) fn check_value(
    value: &Dynamic,
    limits: &ScriptLimits,
) -> Result<(), Box<EvalAltResult>> {
    let (arrays, maps, strings) = sizes(value);
    let too_large =
        |what: &str| Err(EvalAltResult::ErrorDataTooLarge(what.into(), Position::NONE).into());
    if strings > limits.max_string_size {
        return too_large("Length of string");
    }
    if arrays > limits.max_array_size {
        return too_large("Size of array");
    }
    if maps > limits.max_map_size {
        return too_large("Size of object map");
    }
    Ok(())
}

/// (array elements, map entries, string bytes) held by `value`, nested values included; Rhai's
/// own measure. A value locked elsewhere at this moment counts as empty.
fn sizes(value: &Dynamic) -> (usize, usize, usize) {
    if value.is_array() {
        return value.read_lock::<Array>().map_or((0, 0, 0), |array| {
            array.iter().fold((0, 0, 0), |(a, m, s), v| {
                let (va, vm, vs) = sizes(v);
                (a + 1 + va, m + vm, s + vs)
            })
        });
    }
    if value.is_map() {
        return value.read_lock::<Map>().map_or((0, 0, 0), |map| {
            map.values().fold((0, 0, 0), |(a, m, s), v| {
                let (va, vm, vs) = sizes(v);
                (a + va, m + 1 + vm, s + vs)
            })
        });
    }
    if value.is_string() {
        return (
            0,
            0,
            value.read_lock::<ImmutableString>().map_or(0, |s| s.len()),
        );
    }
    if value.is_blob() {
        return (value.read_lock::<Blob>().map_or(0, |b| b.len()), 0, 0);
    }
    (0, 0, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_count_nested_elements_entries_and_bytes() {
        let inner: Array = vec![Dynamic::from(1_i64), Dynamic::from("abc")];
        let mut map = Map::new();
        map.insert("a".into(), Dynamic::from(inner.clone()));
        map.insert("b".into(), Dynamic::from(2.5));
        let outer: Array = vec![Dynamic::from(map), Dynamic::from(inner)];
        // Arrays: 2 outer + 2 in the map's array + 2 in the second; maps: 2; bytes: 3 + 3.
        assert_eq!(sizes(&Dynamic::from(outer)), (6, 2, 6));
        let limits = ScriptLimits {
            max_array_size: 5,
            ..ScriptLimits::default()
        };
        let big: Array = (0..6).map(Dynamic::from).collect();
        assert!(check_value(&Dynamic::from(big), &limits).is_err());
    }

    #[test]
    fn a_deadline_nests() {
        let outer = Deadline::after(Duration::from_secs(60));
        let at = DEADLINE.with(Cell::get);
        {
            let _inner = Deadline::after(Duration::from_secs(1));
            assert!(DEADLINE.with(Cell::get) < at);
        }
        assert_eq!(DEADLINE.with(Cell::get), at);
        drop(outer);
        assert_eq!(DEADLINE.with(Cell::get), None);
    }
}
