//! Named parameters of strategy and prior scripts.
//!
//! A script declares its parameters and their defaults with `fn params() { #{ c: 0.5 } }`
//! (evaluated once, when it is loaded) and reads them as `ctx.params.c` — Rhai functions see only
//! their arguments, so the parameters travel in `ctx`. Values are given on the command line
//! (`--param c=0.5`) or in a sweep file (`params = { c = [0.1, 0.5] }`, a list being a grid
//! axis); a value for a parameter the script does not declare is an error, and so is a value of
//! another type than the default's (an integer where the default is a float is taken as that
//! float).

use std::collections::BTreeMap;
use std::fmt;

use rhai::{Dynamic, ImmutableString, Map, FLOAT, INT};
use serde::{Deserialize, Serialize};

use super::convert::describe;
use super::errors::ScriptLoadError;
use super::host::engine::{Script, ScriptLimits};

/// One parameter value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// An integer.
    Int(i64),
    /// A float.
    Float(f64),
    /// `true` or `false`.
    Bool(bool),
    /// Anything else, as text.
    Str(String),
}

impl ParamValue {
    /// A command-line value: an integer, else a float, else a boolean, else the text itself.
    pub fn parse(text: &str) -> ParamValue {
        if let Ok(i) = text.parse::<i64>() {
            ParamValue::Int(i)
        } else if let Some(x) = text.parse::<f64>().ok().filter(|x| x.is_finite()) {
            ParamValue::Float(x)
        } else if let Ok(b) = text.parse::<bool>() {
            ParamValue::Bool(b)
        } else {
            ParamValue::Str(text.to_string())
        }
    }

    /// The value as a script sees it.
    pub(crate) fn to_dynamic(&self) -> Dynamic {
        match self {
            ParamValue::Int(i) => Dynamic::from(*i as INT),
            ParamValue::Float(x) => Dynamic::from(*x as FLOAT),
            ParamValue::Bool(b) => Dynamic::from(*b),
            ParamValue::Str(s) => Dynamic::from(ImmutableString::from(s.as_str())),
        }
    }
}

impl fmt::Display for ParamValue {
    /// As labels show it: `3`, `0.5`, `1.0` (a float keeps its point), `true`, `text`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Float(x) => write!(f, "{x:?}"),
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Str(s) => write!(f, "{s}"),
        }
    }
}

/// Parameter values by name, in name order.
pub type Params = BTreeMap<String, ParamValue>;

/// Parses `name=value` (as `--param` takes it).
pub fn parse_assignment(text: &str) -> Result<(String, ParamValue), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("{text:?}: write name=value, e.g. c=0.5"))?;
    let name = name.trim();
    if !rhai::is_valid_identifier(name) {
        return Err(format!(
            "{text:?}: {name:?} is not a parameter name (letters, digits and _, as in ctx.params.{name})"
        ));
    }
    Ok((name.to_string(), ParamValue::parse(value.trim())))
}

/// The label of a strategy or prior given `params`: `ucb(c=0.1)`, names in order; `name` alone
/// without parameters.
pub fn label(name: &str, params: &Params) -> String {
    if params.is_empty() {
        return name.to_string();
    }
    let given: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    format!("{name}({})", given.join(","))
}

/// Why given parameters do not fit a script's declaration.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ParamMismatch {
    /// The script does not declare it.
    Undeclared {
        /// The parameter.
        name: String,
        /// What the script declares, comma-separated (or "no parameters").
        declared: String,
    },
    /// Its value is of another type than the default.
    WrongType {
        /// The parameter.
        name: String,
        /// The default, described.
        default: String,
        /// The value given, described.
        given: String,
    },
}

impl fmt::Display for ParamMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamMismatch::Undeclared { name, declared } => write!(
                f,
                "parameter {name:?} is not declared by the script (its fn params() declares {declared}); declare it there with a default, e.g. #{{ {name}: 1.0 }}"
            ),
            ParamMismatch::WrongType {
                name,
                default,
                given,
            } => write!(
                f,
                "parameter {name:?}: the script's default is {default}, and {given} is not of that type"
            ),
        }
    }
}

/// The parameters a script runs with: its `declared` defaults, overridden by `given`.
pub fn merge(declared: &Map, given: &Params) -> Result<Map, ParamMismatch> {
    let mut merged = declared.clone();
    for (name, value) in given {
        let Some(default) = declared.get(name.as_str()) else {
            let mut names: Vec<&str> = declared.keys().map(|k| k.as_str()).collect();
            names.sort_unstable();
            return Err(ParamMismatch::Undeclared {
                name: name.clone(),
                declared: if names.is_empty() {
                    "no parameters".to_string()
                } else {
                    names.join(", ")
                },
            });
        };
        let value = fitted(default, value).ok_or_else(|| ParamMismatch::WrongType {
            name: name.clone(),
            default: describe(default),
            given: describe(&value.to_dynamic()),
        })?;
        merged.insert(name.as_str().into(), value);
    }
    Ok(merged)
}

/// The parameters `script` runs with: what its `fn params()` declares (evaluated now), with
/// `given` applied.
pub(crate) fn of_script(
    script: &Script,
    given: &Params,
    limits: &ScriptLimits,
) -> Result<Map, ScriptLoadError> {
    let declared = match script.declared("params", limits)? {
        None => {
            if let Some(name) = given.keys().next() {
                let (line, column) = script.position_of("params");
                return Err(ScriptLoadError::Params {
                    path: script.shown.clone(),
                    line,
                    column,
                    message: format!(
                        "parameter {name:?} is not declared by the script: it has no fn params(); declare its parameters there with their defaults, e.g. fn params() {{ #{{ {name}: 1.0 }} }}"
                    ),
                });
            }
            Map::new()
        }
        Some(value) => {
            let shown = describe(&value);
            value.try_cast::<Map>().ok_or_else(|| {
                script.declaration_error(
                    "params",
                    format!(
                        "fn params() returned {shown}; it must return an object map of the \
                         parameters and their defaults, e.g. #{{ c: 0.5 }}"
                    ),
                )
            })?
        }
    };
    merge(&declared, given).map_err(|mismatch| {
        let (line, column) = script.position_of("params");
        ScriptLoadError::Params {
            path: script.shown.clone(),
            line,
            column,
            message: mismatch.to_string(),
        }
    })
}

/// `value` as the type of `default` (an integer becomes a float where the default is one; a
/// default of `()` takes anything), or `None` if it is of another type.
fn fitted(default: &Dynamic, value: &ParamValue) -> Option<Dynamic> {
    let fits = match value {
        _ if default.is_unit() => true,
        ParamValue::Int(i) if default.is_float() => return Some(Dynamic::from(*i as FLOAT)),
        ParamValue::Int(_) => default.is_int(),
        ParamValue::Float(_) => default.is_float(),
        ParamValue::Bool(_) => default.is_bool(),
        ParamValue::Str(_) => default.is_string(),
    };
    fits.then(|| value.to_dynamic())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_line_values_parse_as_int_float_bool_or_text() {
        assert_eq!(ParamValue::parse("3"), ParamValue::Int(3));
        assert_eq!(ParamValue::parse("0.5"), ParamValue::Float(0.5));
        assert_eq!(ParamValue::parse("1e-3"), ParamValue::Float(1e-3));
        assert_eq!(ParamValue::parse("true"), ParamValue::Bool(true));
        assert_eq!(ParamValue::parse("left"), ParamValue::Str("left".into()));
        assert_eq!(
            parse_assignment(" c = 0.5").unwrap(),
            ("c".to_string(), ParamValue::Float(0.5))
        );
        assert!(parse_assignment("c").is_err());
        assert!(parse_assignment("2c=1").is_err());
    }

    #[test]
    fn labels_list_the_parameters_in_name_order() {
        let mut p = Params::new();
        assert_eq!(label("ucb", &p), "ucb");
        p.insert("k".into(), ParamValue::Int(2));
        p.insert("c".into(), ParamValue::Float(1.0));
        assert_eq!(label("ucb", &p), "ucb(c=1.0,k=2)");
    }

    #[test]
    fn given_values_override_declared_defaults_of_the_same_type() {
        let mut declared = Map::new();
        declared.insert("c".into(), Dynamic::from(0.5));
        declared.insert("depth".into(), Dynamic::from(3_i64));
        let mut given = Params::new();
        given.insert("c".into(), ParamValue::Int(1));
        let merged = merge(&declared, &given).unwrap();
        assert_eq!(merged["c"].as_float(), Ok(1.0));
        assert_eq!(merged["depth"].as_int(), Ok(3));
        given.insert("depth".into(), ParamValue::Float(2.5));
        assert!(matches!(
            merge(&declared, &given),
            Err(ParamMismatch::WrongType { .. })
        ));
        let mut unknown = Params::new();
        unknown.insert("d".into(), ParamValue::Int(1));
        let err = merge(&declared, &unknown).unwrap_err().to_string();
        assert!(
            err.contains("\"d\"") && err.contains("declares c, depth"),
            "{err}"
        );
    }
}
