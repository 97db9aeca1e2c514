//! How a value is spelled in a results file, in one place: configurations, booleans, missing
//! values and floats (infinities included), and which older spellings are still read.
//!
//! The spellings are chosen so that pandas' `read_csv` and R's `read.csv`, with their default
//! options, read every column with its meaning (docs/results-format.md, "Column types"):
//!
//! - a **configuration** is `c` followed by one `0`/`1` per joint, joint 0 first (`c0100`:
//!   joint 1 open). A bare bit string such as `0100` is a number to both readers (pandas reads
//!   the float `100.0`), which loses the leading zeros and the joint count; the prefix makes it
//!   text, keeps it one fixed-width token per configuration (sortable, comparable by eye with
//!   the next row's), and a closed box is `c0000`, never an empty field, which means missing;
//! - a **boolean** is `true` or `false` (pandas: `bool`, R: `logical`); files written before
//!   this spelling used `1`/`0` for `observed`, `moved` and `truly_locked`, still read;
//! - a **missing value** is an empty field (pandas: `NaN`, R: `NA`);
//! - a **float** is the shortest text that reads back to the same number, and an infinity is
//!   `Inf` or `-Inf`, which pandas and R both read as infinite (Rust's `inf` is read by pandas
//!   but spelled differently from R's own output); `inf`, as older files wrote it, still reads;
//! - a **hypothesis** (what locks one joint) is `none` (no joint locks it), `j2` (joint 2
//!   decides) or `j1+j3` (the parent set {1, 3} decides), joints by index: one notation for
//!   `beliefs.csv`, the `map` of `steps.csv` (`none;j0;j1;j1+j2`, joint 0 first), scripts'
//!   `b.hypotheses` and every page. A word and a prefixed index are text to every reader (a bare
//!   `2` would be a number, `-` a missing value to some); older files' `-`/`2`/`1+3` in `map`
//!   and scripts' old `I` still read.
//!
//! ```
//! use lockbox_results::codec;
//!
//! assert_eq!(codec::config_text("0100"), "c0100");
//! assert_eq!(codec::config_bits("c0100"), Ok("0100"));
//! assert_eq!(codec::config_bits("0100"), Ok("0100")); // the old spelling
//! assert_eq!(codec::float_text(f64::INFINITY), "Inf");
//! assert_eq!(codec::float_text(0.1 + 0.2), "0.30000000000000004");
//! assert_eq!(codec::bool_from_text("1"), Some(true)); // the old spelling
//! ```

use std::fmt::Write as _;

/// The hypothesis "no joint locks it".
pub const NO_LOCKER: &str = "none";

/// The prefix of a joint's index in a hypothesis: `j2`.
pub const JOINT_PREFIX: char = 'j';

/// Appends hypothesis `parents` (joint indices, ascending) to `text`: `none`, `j2`, `j1+j3`.
/// Writing into a caller's string keeps the `map` of every step of every sweep one allocation.
pub fn push_hypothesis(text: &mut String, parents: impl IntoIterator<Item = usize>) {
    let start = text.len();
    for (i, k) in parents.into_iter().enumerate() {
        if i > 0 {
            text.push('+');
        }
        text.push(JOINT_PREFIX);
        // Writing into a String cannot fail.
        let _ = write!(text, "{k}");
    }
    if text.len() == start {
        text.push_str(NO_LOCKER);
    }
}

/// Hypothesis `parents` as text: `none`, `j2`, `j1+j3` ([`push_hypothesis`]).
pub fn hypothesis_text(parents: impl IntoIterator<Item = usize>) -> String {
    let mut text = String::new();
    push_hypothesis(&mut text, parents);
    text
}

/// The parents of a hypothesis's text, in the current spelling (`none`, `j2`, `j1+j3`) or an
/// older one (`-` and `2`, `1+3` of `map` before this notation; `I` of scripts). Anything else
/// is refused with what a hypothesis looks like.
pub fn hypothesis_parents(text: &str) -> Result<Vec<usize>, String> {
    if matches!(text, NO_LOCKER | "-" | "I") {
        return Ok(Vec::new());
    }
    let refused = || {
        format!(
            "hypothesis {text:?} is not `none`, `j2` (joint 2 decides) or `j1+j3` (joints by \
             index; files written before this notation have `-`, `2`, `1+3`)"
        )
    };
    text.split('+')
        .map(|part| {
            let digits = part.strip_prefix(JOINT_PREFIX).unwrap_or(part);
            if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
                return Err(refused());
            }
            digits.parse().map_err(|_| refused())
        })
        .collect()
}

/// A `map` field (one hypothesis per joint, joint 0 first, joined by `;`) in the current
/// spelling, from either spelling: `-;0;1+2` and `none;j0;j1+j2` both give `none;j0;j1+j2`.
pub fn map_current(text: &str) -> Result<String, String> {
    let mut out = String::with_capacity(text.len() * 2);
    for (j, part) in text.split(';').enumerate() {
        if j > 0 {
            out.push(';');
        }
        push_hypothesis(&mut out, hypothesis_parents(part)?);
    }
    Ok(out)
}

/// The first character of a configuration's field: what makes `c0100` text to any reader.
pub const CONFIG_PREFIX: char = 'c';

/// A configuration's field from its bits (`0`/`1` per joint, joint 0 first): `c0100`.
pub fn config_text(bits: &str) -> String {
    let mut text = String::with_capacity(bits.len() + 1);
    text.push(CONFIG_PREFIX);
    text.push_str(bits);
    text
}

/// The bits of a configuration's field: `c0100` (the current spelling) or `0100` (files written
/// before the prefix) give `0100`. Anything else — other characters, a prefix without bits — is
/// refused with what a configuration looks like.
pub fn config_bits(text: &str) -> Result<&str, String> {
    let bits = text.strip_prefix(CONFIG_PREFIX).unwrap_or(text);
    if bits.is_empty() || bits.chars().any(|c| c != '0' && c != '1') {
        return Err(format!(
            "configuration {text:?} is not `c` and one 0/1 per joint, joint 0 first \
             (`c0100`: joint 1 open; files written before the prefix have `0100`)"
        ));
    }
    Ok(bits)
}

/// A boolean's field: `true` or `false`.
pub fn bool_text(value: bool) -> &'static str {
    if value {
        "true"
    } else {
        "false"
    }
}

/// A boolean read back: `true`/`false`, or `1`/`0` as files written before `true`/`false` have
/// them; `None` for anything else (an empty field is a missing value, decided by the caller).
pub fn bool_from_text(text: &str) -> Option<bool> {
    match text {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// The spelling of an infinity, or `None` for a finite number or NaN (which Rust writes `NaN`,
/// as pandas and R do): the floats whose field [`float_text`] does not take from `Display`.
pub fn infinity_text(value: f64) -> Option<&'static str> {
    if value == f64::INFINITY {
        Some("Inf")
    } else if value == f64::NEG_INFINITY {
        Some("-Inf")
    } else {
        None
    }
}

/// A float's field in a sweep's files: Rust's `Display`, the shortest text that reads back to
/// the same number, never in exponent form (`2`, `0.00000000000000001`), infinities `Inf` and
/// `-Inf`.
pub fn float_text(value: f64) -> String {
    match infinity_text(value) {
        Some(text) => text.to_owned(),
        None => value.to_string(),
    }
}

/// A float's field in a fit's files: the shortest round-trip digits with an exponent for very
/// small or large values (an Akaike weight of 10⁻¹⁷⁰ is `1.15e-170`, not 170 zeros), as Rust's
/// `Debug` writes them (`2.0`, `0.5`); infinities `Inf` and `-Inf`.
pub fn float_text_compact(value: f64) -> String {
    match infinity_text(value) {
        Some(text) => text.to_owned(),
        None => format!("{value:?}"),
    }
}

/// A float read back from either of the spellings above, or an older file's: anything
/// `str::parse::<f64>` accepts (`2`, `2.0`, `1e-17`, `Inf`, `inf`, `-Inf`, `NaN`).
pub fn float_from_text(text: &str) -> Option<f64> {
    text.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configurations_gain_a_prefix_and_both_spellings_read() {
        assert_eq!(config_text("0000"), "c0000");
        assert_eq!(config_text("1"), "c1");
        for bits in ["0", "1", "0100", "1111", "0000000000"] {
            assert_eq!(config_bits(&config_text(bits)), Ok(bits));
            assert_eq!(config_bits(bits), Ok(bits), "old spelling {bits}");
        }
        for bad in ["", "c", "c012", "x0100", "0100 ", "C0100", "cc01"] {
            let err = config_bits(bad).unwrap_err();
            assert!(err.contains("one 0/1 per joint"), "{bad}: {err}");
        }
    }

    #[test]
    fn hypotheses_have_one_spelling_and_the_old_ones_read() {
        assert_eq!(hypothesis_text([]), "none");
        assert_eq!(hypothesis_text([2]), "j2");
        assert_eq!(hypothesis_text([1, 3]), "j1+j3");
        assert_eq!(hypothesis_text([10, 11]), "j10+j11");
        for (text, parents) in [
            ("none", vec![]),
            ("-", vec![]),
            ("I", vec![]),
            ("j2", vec![2]),
            ("2", vec![2]),
            ("j1+j3", vec![1, 3]),
            ("1+3", vec![1, 3]),
            ("j10", vec![10]),
        ] {
            assert_eq!(hypothesis_parents(text), Ok(parents), "{text}");
        }
        for bad in ["", "j", "x2", "j-1", "1+", "+", "J2", "none+j1", "j2 "] {
            let err = hypothesis_parents(bad).unwrap_err();
            assert!(err.contains("joints by"), "{bad}: {err}");
        }
        assert_eq!(map_current("-;0;-;1+2").unwrap(), "none;j0;none;j1+j2");
        assert_eq!(
            map_current("none;j0;none;j1+j2").unwrap(),
            "none;j0;none;j1+j2"
        );
        assert!(map_current("-;0;;1").is_err());
    }

    #[test]
    fn booleans_are_words_and_old_digits_still_read() {
        assert_eq!((bool_text(true), bool_text(false)), ("true", "false"));
        assert_eq!(bool_from_text(bool_text(true)), Some(true));
        assert_eq!(bool_from_text(bool_text(false)), Some(false));
        assert_eq!(
            (bool_from_text("1"), bool_from_text("0")),
            (Some(true), Some(false))
        );
        for bad in ["", "2", "True", "yes", "t"] {
            assert_eq!(bool_from_text(bad), None, "{bad}");
        }
    }

    #[test]
    fn infinities_are_spelled_for_pandas_and_r_and_every_float_reads_back() {
        assert_eq!(float_text(f64::INFINITY), "Inf");
        assert_eq!(float_text(f64::NEG_INFINITY), "-Inf");
        assert_eq!(float_text_compact(f64::INFINITY), "Inf");
        assert_eq!(float_text_compact(f64::NEG_INFINITY), "-Inf");
        assert_eq!(float_text(f64::NAN), "NaN");
        assert_eq!(float_text(2.0), "2");
        assert_eq!(float_text_compact(2.0), "2.0");
        assert_eq!(float_text(1e-17), "0.00000000000000001");
        assert_eq!(float_text_compact(1.15e-170), "1.15e-170");
        for x in [
            0.0,
            -0.0,
            2.0,
            0.1 + 0.2,
            1e-17,
            1e300,
            5e-324,
            -6.5,
            f64::MAX,
        ] {
            for text in [float_text(x), float_text_compact(x)] {
                let back = float_from_text(&text).unwrap();
                assert_eq!(back.to_bits(), x.to_bits(), "{text}");
            }
        }
        for (text, x) in [
            ("Inf", f64::INFINITY),
            ("inf", f64::INFINITY),
            ("-Inf", f64::NEG_INFINITY),
            ("-inf", f64::NEG_INFINITY),
        ] {
            assert_eq!(float_from_text(text), Some(x), "{text}");
        }
        assert!(float_from_text("NaN").unwrap().is_nan());
        assert_eq!(float_from_text(""), None);
    }
}
