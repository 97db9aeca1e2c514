//! The tie rule (docs/model.md §3): when a score counts as equal to the best.
//!
//! One definition, used by the native strategies, the scripts' `argmax`/`argmin` and `tied`, the
//! expert's nearest-joint choice and the `classified` metric, so that no two of them can disagree
//! about what a tie is.
//!
//! The tolerance is relative to the best score but never below an absolute floor: `1e-12 ·
//! max(1, |best|)`. Scores that are equal in exact arithmetic differ by rounding, about `1e-17`
//! when they are all zero (every action uninformative). A purely relative tolerance would then
//! compare noise with noise and let rounding pick the joint; the floor makes them tie.

/// Tolerance under which a value ties with the best: relative, with an absolute floor.
pub const TIE_TOLERANCE: f64 = 1e-12;

/// Whether `value` ties with `best`: `|value − best| ≤ 1e-12 · max(1, |best|)`. Equal values
/// always tie, infinities included; nothing else ties with an infinite best.
#[inline]
pub fn tied(value: f64, best: f64) -> bool {
    value == best
        || (best.is_finite() && (value - best).abs() <= TIE_TOLERANCE * best.abs().max(1.0))
}

/// The indices of `values` tied with `best`, in order.
pub fn tied_with(values: &[f64], best: f64) -> Vec<usize> {
    (0..values.len())
        .filter(|&i| tied(values[i], best))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_ties_above_one() {
        assert!(tied(1.0 + 1e-13, 1.0));
        assert!(!tied(1.0 + 1e-11, 1.0));
        assert!(tied(1e6 + 1e-7, 1e6));
        assert!(!tied(1e6 + 1e-5, 1e6));
        assert!(tied(-1e6 - 1e-7, -1e6));
        assert_eq!(tied_with(&[0.5, 1.0, 1.0 - 1e-14, 0.9], 1.0), vec![1, 2]);
    }

    #[test]
    fn absolute_floor_below_one() {
        // Rounding noise around an exact 0 ties, whatever its relative size.
        assert!(tied(0.0, 0.0));
        assert!(tied(1.3e-17, -2.1e-17));
        assert!(tied(-4e-18, 3e-17));
        assert_eq!(
            tied_with(&[1e-17, -1e-17, 0.0, 2e-17], 2e-17),
            vec![0, 1, 2, 3]
        );
        // Small but real differences still count.
        assert!(tied(0.093 + 5e-13, 0.093));
        assert!(!tied(0.093 + 5e-12, 0.093));
        assert!(!tied(1e-11, 0.0));
    }

    #[test]
    fn infinities_tie_only_with_themselves() {
        assert!(tied(f64::INFINITY, f64::INFINITY));
        assert!(tied(f64::NEG_INFINITY, f64::NEG_INFINITY));
        assert!(!tied(5.0, f64::INFINITY));
        assert!(!tied(f64::INFINITY, 5.0));
        assert!(!tied(f64::NAN, 0.0));
    }
}
