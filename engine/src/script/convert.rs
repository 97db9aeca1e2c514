//! Turning script values into engine values, with errors a script author can act on.

use crate::location::Location;
use rhai::{Array, Dynamic, EvalAltResult, Position, FLOAT, INT};

/// The result type of registered functions.
pub(crate) type ApiResult<T> = Result<T, Box<EvalAltResult>>;

/// A run-time error raised by the API; Rhai fills in the position of the call.
pub(crate) fn api_error(message: impl Into<String>) -> Box<EvalAltResult> {
    EvalAltResult::ErrorRuntime(message.into().into(), Position::NONE).into()
}

/// Joint `j` as an index, if the box has it.
pub(crate) fn joint(j: INT, n: usize) -> ApiResult<usize> {
    match usize::try_from(j) {
        Ok(index) if index < n => Ok(index),
        _ => Err(api_error(format!(
            "joint {j} does not exist: the box has {n} joints, 0 to {}",
            n.saturating_sub(1)
        ))),
    }
}

/// A number (integer or float) as `f64`.
pub(crate) fn number(value: &Dynamic) -> Option<f64> {
    if let Ok(x) = value.as_float() {
        Some(x)
    } else {
        value.as_int().ok().map(|i| i as FLOAT)
    }
}

/// An array of numbers as `f64`s; `what` names the caller in the error.
pub(crate) fn numbers(values: &Array, what: &str) -> ApiResult<Vec<f64>> {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            number(v).ok_or_else(|| {
                api_error(format!(
                    "{what}: element {i} is {}, not a number",
                    describe(v)
                ))
            })
        })
        .collect()
}

/// An array of joint indices; `what` names the caller in the error.
pub(crate) fn joints(values: &Array, n: usize, what: &str) -> ApiResult<Vec<usize>> {
    values
        .iter()
        .map(|v| match v.as_int() {
            Ok(j) => joint(j, n).map_err(|_| {
                api_error(format!(
                    "{what}: {j} is not a joint of this box (0 to {})",
                    n.saturating_sub(1)
                ))
            }),
            Err(_) => Err(api_error(format!(
                "{what}: {} is not a joint index",
                describe(v)
            ))),
        })
        .collect()
}

/// Joint indices as a script array.
pub(crate) fn joint_array(joints: impl IntoIterator<Item = usize>) -> Array {
    joints
        .into_iter()
        .map(|j| Dynamic::from(j as INT))
        .collect()
}

/// Numbers as a script array.
pub(crate) fn float_array(values: &[f64]) -> Array {
    values.iter().map(|&x| Dynamic::from(x)).collect()
}

/// Joint locations as a script array of `[x, y]` (or `[x, y, z]`) arrays.
pub(crate) fn location_array(locations: &[Location]) -> Array {
    locations
        .iter()
        .map(|p| Dynamic::from(float_array(p.coordinates())))
        .collect()
}

/// A value as a message shows it: `"left" (a string)`, `2.5 (a float)`, `() (nothing)`.
pub(crate) fn describe(value: &Dynamic) -> String {
    if value.is_unit() {
        return "() (nothing: does every path return a value?)".to_string();
    }
    if value.is_string() {
        return format!("{value:?} (a string)");
    }
    let kind = match value.type_name() {
        "i64" => return value.to_string(),
        "f64" => "a float",
        "bool" => "a boolean",
        "array" => "an array",
        "map" => "an object map",
        other => return format!("{value} (a {other})"),
    };
    format!("{value} ({kind})")
}
