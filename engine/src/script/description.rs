//! The box's public description as scripts read it, the same in a strategy's `ctx` and a
//! prior's: joints, names, kinds, ranges, open limits, locations, goals.

use rhai::{Array, Dynamic, Engine, Variant, FLOAT, INT};

use super::convert::{float_array, joint, joint_array, location_array, ApiResult};
use crate::robot::{BoxDescription, JointInfo};

/// Joint `j` of `description`, if it has one.
fn info(description: &BoxDescription, j: INT) -> ApiResult<&JointInfo> {
    Ok(&description.joints[joint(j, description.n_joints())?])
}

/// Registers the description's properties on the context type `T`, read through `of`.
pub(crate) fn register<T: Variant + Clone>(engine: &mut Engine, of: fn(&T) -> &BoxDescription) {
    engine
        .register_get("joints", move |c: &mut T| joint_array(0..of(c).n_joints()))
        .register_get("names", move |c: &mut T| -> Array {
            of(c)
                .joints
                .iter()
                .map(|j| Dynamic::from(j.name.clone()))
                .collect()
        })
        .register_fn("name", move |c: &mut T, j: INT| -> ApiResult<String> {
            Ok(info(of(c), j)?.name.clone())
        })
        .register_get("kinds", move |c: &mut T| -> Array {
            of(c)
                .joints
                .iter()
                .map(|j| Dynamic::from(j.kind.name().to_string()))
                .collect()
        })
        .register_fn("kind", move |c: &mut T, j: INT| -> ApiResult<String> {
            Ok(info(of(c), j)?.kind.name().to_string())
        })
        // `[lo, hi]`, in degrees (revolute) or millimetres (prismatic).
        .register_fn("range", move |c: &mut T, j: INT| -> ApiResult<Array> {
            let (lo, hi) = info(of(c), j)?.limits;
            Ok(float_array(&[lo, hi]))
        })
        .register_fn("open_limit", move |c: &mut T, j: INT| -> ApiResult<FLOAT> {
            Ok(info(of(c), j)?.open_limit())
        })
        .register_fn(
            "closed_limit",
            move |c: &mut T, j: INT| -> ApiResult<FLOAT> { Ok(info(of(c), j)?.closed_limit()) },
        )
        .register_get("locations", move |c: &mut T| -> Array {
            location_array(&of(c).locations())
        })
        .register_fn(
            "distance",
            move |c: &mut T, i: INT, k: INT| -> ApiResult<FLOAT> {
                let d = of(c);
                let (i, k) = (joint(i, d.n_joints())?, joint(k, d.n_joints())?);
                Ok(d.distance(i, k))
            },
        )
        .register_get("goals", move |c: &mut T| {
            joint_array(of(c).goals.iter().copied())
        });
}
