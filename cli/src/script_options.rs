//! The script options shared by `lockbox run`, `replay`, `fit` and `script` (in sweep files
//! the keys `max_operations` and `max_seconds`), and where scripts' `print` and `debug` go.

use std::io::Write;

use lockbox::script::{set_output, ScriptLimits};

/// Limits of every strategy and prior script call.
#[derive(clap::Args, Clone, Debug)]
pub struct ScriptOptions {
    /// Operations one call of a strategy or prior script may take.
    #[arg(long, default_value_t = ScriptLimits::DEFAULT_MAX_OPERATIONS)]
    max_operations: u64,
    /// Wall-clock seconds one call of a strategy or prior script may take.
    #[arg(long, default_value_t = ScriptLimits::DEFAULT_MAX_SECONDS, value_parser = seconds)]
    max_seconds: f64,
}

impl ScriptOptions {
    /// The limits these options ask for.
    pub fn limits(&self) -> ScriptLimits {
        ScriptLimits {
            max_operations: self.max_operations,
            max_seconds: self.max_seconds,
            ..ScriptLimits::default()
        }
    }
}

fn seconds(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not a number of seconds"))?;
    ScriptLimits::check_seconds(value)
}

/// Sends `print` and `debug` of strategy and prior scripts to stderr, one line each, with the
/// script's file, line and the step.
pub fn print_to_stderr() {
    set_output(|message| {
        // A closed stderr is not worth a panic.
        let _ = writeln!(std::io::stderr().lock(), "{message}");
    });
}
