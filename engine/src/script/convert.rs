//! Turning script values into engine values, with errors a script author can act on.

use crate::location::Location;
use rhai::{Array, Dynamic, Engine, EvalAltResult, Position, Variant, FLOAT, INT};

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

/// Registers the read-only property `name` of `T`: its getter, and a setter that accepts the
/// value only if `unchanged` says it is the one the getter gives.
///
/// Rhai writes a property back after calling a method on it (`ctx.belief.expected_kl(j)` calls
/// the setter of `belief` with the belief the getter gave), in case the method changed it.
/// Without a setter that write-back fails on a slow path — it formats an error message and
/// tries an indexer, at every call — and a change (`ctx.history.push(x)`) is silently lost;
/// with this one it costs a comparison, and a change or an assignment is an error that says
/// the property is read-only.
pub(crate) fn register_read_only<T, V>(
    engine: &mut Engine,
    name: &'static str,
    get: fn(&T) -> V,
    unchanged: fn(&T, &V) -> bool,
) where
    T: Variant + Clone,
    V: Variant + Clone,
{
    engine.register_get(name, move |t: &mut T| get(t));
    register_write_back::<T, V>(engine, name, unchanged);
}

/// The setter half of [`register_read_only`], for a property whose getter is registered
/// elsewhere.
pub(crate) fn register_write_back<T, V>(
    engine: &mut Engine,
    name: &'static str,
    unchanged: fn(&T, &V) -> bool,
) where
    T: Variant + Clone,
    V: Variant + Clone,
{
    engine.register_set(name, move |t: &mut T, value: V| -> ApiResult<()> {
        if unchanged(t, &value) {
            Ok(())
        } else {
            Err(api_error(format!(
                "`{name}` is read-only: copy it into a variable (let x = ….{name};) to change the copy"
            )))
        }
    });
}

/// Whether `value` is an array of `len` elements (a read-only array's write-back: changes are
/// what the length shows; elements set in place on a copy are lost either way).
pub(crate) fn same_len(len: usize, value: &Array) -> bool {
    value.len() == len
}
