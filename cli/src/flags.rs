//! The command-line flags that error messages point to.
//!
//! The library's errors describe the problem and name the setting by its own name (a sweep-file
//! key, a field of the library's options): they are read by programs that embed the engine as
//! well, where a flag of this binary would mean nothing. Here, just before an error is printed,
//! the flag that sets the same thing is added: for the library's typed errors by their variant,
//! and for settings an error names in backticks (`max_operations`) by this table.

use lockbox::experiment::merge::MergeError;
use lockbox::experiment::RunError;

/// A setting as the library's messages write it, and the flags that set it (and where).
const SETTINGS: &[(&str, &str)] = &[
    (
        "`max_operations`",
        "--max-operations (run, script, replay, fit; max_operations in a sweep file)",
    ),
    (
        "`max_seconds`",
        "--max-seconds (run, script, replay, fit; max_seconds in a sweep file)",
    ),
    (
        "`robot_timeout`",
        "--robot-timeout (run --robot; robot_timeout in a sweep file)",
    ),
];

/// `err` with the flags that fix it: a last line `on the command line: …` where the error
/// (or one of its causes) names a setting this binary has a flag for.
pub fn with_flags(err: anyhow::Error) -> anyhow::Error {
    let hints = hints(&err);
    if hints.is_empty() {
        return err;
    }
    let text = format!("{err:#}");
    anyhow::anyhow!("{text}\n  on the command line: {}", hints.join("; "))
}

/// The flags `err` calls for, in the order of [`SETTINGS`] after its typed causes.
fn hints(err: &anyhow::Error) -> Vec<String> {
    let mut hints = Vec::new();
    for cause in err.chain() {
        if let Some(e) = cause.downcast_ref::<RunError>() {
            match e {
                RunError::TooLarge { shards, .. } => {
                    hints.push(format!("--shard I/N with N ≥ {shards}"));
                }
                RunError::Mismatch { .. } | RunError::Busy { .. } => {
                    hints.push("another --out".into());
                }
                _ => {}
            }
        }
        if let Some(MergeError::OutIsInput(_) | MergeError::OutHoldsOther(_)) =
            cause.downcast_ref::<MergeError>()
        {
            hints.push("another --out".into());
        }
    }
    let text = format!("{err:#}");
    hints.extend(
        SETTINGS
            .iter()
            .filter(|(key, _)| text.contains(key))
            .map(|(_, flag)| flag.to_string()),
    );
    hints
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_named_setting_gets_its_flag_and_other_errors_are_left_alone() {
        let err =
            anyhow::anyhow!("the script was stopped after 5 operations; raise `max_operations`");
        let shown = format!("{:#}", with_flags(err));
        assert!(shown.ends_with(
            "\n  on the command line: --max-operations (run, script, replay, fit; max_operations in a \
             sweep file)"
        ));
        let plain = format!("{:#}", with_flags(anyhow::anyhow!("no such file")));
        assert_eq!(plain, "no such file");
    }

    #[test]
    fn a_typed_error_deep_in_the_chain_gets_its_flag() {
        let err = anyhow::Error::new(RunError::TooLarge {
            what: "this sweep",
            gigabytes: 9.0,
            limit: 4.0,
            shards: 3,
        })
        .context("sweep big.toml");
        let shown = format!("{:#}", with_flags(err));
        assert!(
            shown.starts_with("sweep big.toml: this sweep would write"),
            "{shown}"
        );
        assert!(
            shown.ends_with("on the command line: --shard I/N with N ≥ 3"),
            "{shown}"
        );
    }
}
