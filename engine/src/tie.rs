//! The tie rule (docs/model.md §3): when two scores count as equal.
//!
//! One definition, used by the native strategies, the scripts' `argmax`/`argmin`, the expert's
//! nearest-joint choice and the `classified` metric, so that no two of them can disagree about
//! what a tie is.

/// Relative tolerance under which two values count as tied.
pub const TIE_TOLERANCE: f64 = 1e-12;

/// Whether `a` and `b` are equal within the relative tie tolerance: `|a − b| ≤ 1e-12 ·
/// max(|a|, |b|)` (exactly equal values, infinities included, always tie).
#[inline]
pub fn tied(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= TIE_TOLERANCE * a.abs().max(b.abs())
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
    fn relative_ties() {
        assert!(tied(1.0, 1.0 + 1e-13));
        assert!(!tied(1.0, 1.0 + 1e-11));
        assert!(tied(f64::INFINITY, f64::INFINITY));
        assert!(tied(0.0, 0.0));
        assert_eq!(tied_with(&[0.5, 1.0, 1.0 - 1e-14, 0.9], 1.0), vec![1, 2]);
    }
}
