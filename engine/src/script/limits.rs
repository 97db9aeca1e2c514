//! The sandbox's limits: how much one script call may compute and hold. A plain value, at the
//! bottom of the script host, since every part of it (the guard, errors, the engine) reads it.

use std::hash::{Hash, Hasher};
use std::time::Duration;

/// The sandbox of a script: how much it may compute and hold, per call.
///
/// Rhai's own limits are unlimited (or small in debug builds); these defaults are generous
/// enough for every shipped script at N = 12 and stop a runaway script within seconds.
#[derive(Clone, Copy, Debug)]
pub struct ScriptLimits {
    /// Operations one call (`select`, `score`, `prior`, or a whole driver run) may take.
    pub max_operations: u64,
    /// Wall-clock seconds one call may take: operations do not bound time when one of them
    /// copies or measures a large value.
    pub max_seconds: f64,
    /// How deeply script functions may call each other (recursion depth). Each level costs
    /// native stack: in a debug build about 64 levels fill a 2 MiB thread, so stay well below.
    pub max_call_levels: usize,
    /// How deeply expressions may nest at the top level of a script (checked when compiling).
    pub max_expr_depth: usize,
    /// How deeply expressions may nest inside functions (checked when compiling).
    pub max_function_expr_depth: usize,
    /// Longest string, in bytes (the strings inside one array or map count together).
    pub max_string_size: usize,
    /// Most elements of an array (nested arrays count their elements too).
    pub max_array_size: usize,
    /// Most entries of an object map (nested maps count too).
    pub max_map_size: usize,
}

impl ScriptLimits {
    /// The default operations limit: a few seconds of script work in a release build.
    pub const DEFAULT_MAX_OPERATIONS: u64 = 50_000_000;

    /// The default time limit of one call, in seconds.
    pub const DEFAULT_MAX_SECONDS: f64 = 10.0;

    /// The default size limit of arrays and maps. Rhai measures a whole array after each
    /// `push`, so building one of `n` elements takes time growing as `n²`: 65,536 pushes take
    /// about a second in a release build; a million would take minutes.
    pub(crate) const DEFAULT_MAX_ELEMENTS: usize = 1 << 16;

    /// [`max_seconds`](Self::max_seconds) as a duration (a limit too large to represent is
    /// none).
    pub(crate) fn time_limit(&self) -> Duration {
        Duration::try_from_secs_f64(self.max_seconds).unwrap_or(Duration::MAX)
    }

    /// Checks a time limit given by a user: a positive number of seconds.
    pub fn check_seconds(seconds: f64) -> Result<f64, String> {
        if seconds.is_finite() && seconds > 0.0 {
            Ok(seconds)
        } else {
            Err(format!("{seconds} is not a positive number of seconds"))
        }
    }

    /// The fields, with the time limit by its bits, for equality and hashing.
    fn key(&self) -> (u64, u64, usize, usize, usize, usize, usize, usize) {
        (
            self.max_operations,
            self.max_seconds.to_bits(),
            self.max_call_levels,
            self.max_expr_depth,
            self.max_function_expr_depth,
            self.max_string_size,
            self.max_array_size,
            self.max_map_size,
        )
    }
}

impl PartialEq for ScriptLimits {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}

impl Eq for ScriptLimits {}

impl Hash for ScriptLimits {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

impl Default for ScriptLimits {
    fn default() -> Self {
        ScriptLimits {
            max_operations: Self::DEFAULT_MAX_OPERATIONS,
            max_seconds: Self::DEFAULT_MAX_SECONDS,
            // Each script call level costs native stack (much more in debug builds); 24 levels
            // fit a 2 MiB worker thread in debug and leave room for any look-ahead recursion.
            max_call_levels: 24,
            max_expr_depth: 64,
            max_function_expr_depth: 48,
            max_string_size: 1 << 20,
            max_array_size: Self::DEFAULT_MAX_ELEMENTS,
            max_map_size: Self::DEFAULT_MAX_ELEMENTS,
        }
    }
}
