//! Profile-likelihood intervals (docs/fitting.md, "Intervals"): the 95 % likelihood-ratio
//! interval of one parameter is every value at which the log-likelihood, maximised over the
//! other parameters, is within `χ²₁(0.95) / 2 ≈ 1.92` of the maximum.
//!
//! Unlike the Wald interval (the estimate ± 1.96 standard errors from the curvature at the
//! optimum), it follows the likelihood's real shape: it is not symmetric on the fitted scale
//! when the likelihood is not quadratic, and it says so when the likelihood does not drop by
//! 1.92 before an edge of the box (the interval is *open* there: the data do not bound that
//! side). In a large-sample quadratic case the two agree (tested).
//!
//! Both searches are one-dimensional Newton searches on the analytic derivatives
//! (`interval_newton`): each end from the Wald guess, safeguarded inside the bracket between
//! the optimum and the edge (the Illinois rule on the bracket's secant when a step would leave
//! it); the maximum over the other coordinate warm-started from the previous point, with six
//! more starts across its box wherever a point is judged outside, since in `ln β` the profile
//! need not be unimodal. The edge is evaluated first: a profile within the drop there leaves the
//! side open. Round 3's golden-section and Illinois searches (`interval`) are kept for the tests.

use super::table::Local;

/// The drop of the log-likelihood at the ends of a 95 % likelihood-ratio interval:
/// `χ²₁(0.95) / 2`, with `χ²₁(0.95) = 1.959964² = 3.841459`.
pub(crate) const DROP_95: f64 = 3.841_458_820_694_124 / 2.0;

/// A profile-likelihood interval of one coordinate, on the scale it is fitted on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileInterval {
    /// The lower end (the box's lower edge when open there).
    pub low: f64,
    /// The upper end (the box's upper edge when open there).
    pub high: f64,
    /// Whether the log-likelihood stays within the drop down to the box's lower edge.
    pub open_low: bool,
    /// Whether it stays within the drop up to the box's upper edge.
    pub open_high: bool,
}

#[cfg(test)]
/// Iterations of the golden-section search: the box of 24 (logit ε) or 14 (ln β) shrinks by
/// 0.618²⁴ to about 3·10⁻⁴, which moves a profile value by about its square, ~10⁻⁷.
const GOLDEN_STEPS: usize = 24;

/// Iterations of the Illinois root search (superlinear; the crossing is bracketed).
const ROOT_STEPS: usize = 40;

#[cfg(test)]
/// The crossing is accepted once the profile is within this of the target: an end of the
/// interval is where the log-likelihood has dropped by 1.92 ± 10⁻³, a shift of the end by
/// about 5·10⁻⁴ of a standard error.
const ROOT_TOLERANCE: f64 = 1e-3;

#[cfg(test)]
/// The maximum of `g` over `[lo, hi]` by golden-section search (`g` unimodal there).
fn golden_max(g: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut gc, mut gd) = (g(c), g(d));
    for _ in 0..GOLDEN_STEPS {
        if gc >= gd {
            b = d;
            d = c;
            gd = gc;
            c = b - ratio * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + ratio * (b - a);
            gd = g(d);
        }
    }
    // The edges themselves: a maximum on the box's edge (ε → 0) is where golden section ends
    // closest to, not at.
    [gc, gd, g(lo), g(hi)]
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
/// The profile log-likelihood of coordinate `i` at value `t`: `f` with `x_i = t`, maximised
/// over the other coordinate (at most one other: the fits have one or two parameters).
pub(crate) fn profile_at(
    f: &dyn Fn(&[f64]) -> f64,
    bounds: &[(f64, f64)],
    i: usize,
    t: f64,
) -> f64 {
    match bounds.len() {
        1 => f(&[t]),
        2 => {
            let other = 1 - i;
            let at = |s: f64| {
                let mut x = [0.0; 2];
                x[i] = t;
                x[other] = s;
                let v = f(&x);
                if v.is_nan() {
                    f64::NEG_INFINITY
                } else {
                    v
                }
            };
            golden_max(&at, bounds[other].0, bounds[other].1)
        }
        n => unreachable!("fits have one or two parameters, not {n}"),
    }
}

#[cfg(test)]
/// The 95 % profile-likelihood interval of coordinate `i` of `f`, maximal `max` at `x_hat`,
/// within the box `bounds`.
pub(crate) fn interval(
    f: &dyn Fn(&[f64]) -> f64,
    bounds: &[(f64, f64)],
    x_hat: &[f64],
    max: f64,
    i: usize,
) -> ProfileInterval {
    let target = max - DROP_95;
    let g = |t: f64| profile_at(f, bounds, i, t) - target;
    let (lo, hi) = bounds[i];
    let side = |edge: f64| -> (f64, bool) {
        if g(edge) >= 0.0 {
            return (edge, true);
        }
        (crossing(&g, x_hat[i], edge), false)
    };
    let (low, open_low) = side(lo);
    let (high, open_high) = side(hi);
    ProfileInterval {
        low,
        high,
        open_low,
        open_high,
    }
}

#[cfg(test)]
/// The `t` between `inside` (where `g ≥ 0`, or nearly: the optimum) and `outside` (where
/// `g < 0`) at which `g` crosses 0, by the Illinois method.
fn crossing(g: &dyn Fn(f64) -> f64, inside: f64, outside: f64) -> f64 {
    let (mut a, mut b) = (inside, outside);
    // At the optimum g = DROP_95 > 0 up to the search's precision; never let it read negative.
    let (mut ga, mut gb) = (g(a).max(f64::MIN_POSITIVE), g(b));
    let mut side = 0;
    let mut t = b;
    for _ in 0..ROOT_STEPS {
        t = (a * gb - b * ga) / (gb - ga);
        let gt = g(t);
        if gt.abs() < ROOT_TOLERANCE {
            break;
        }
        if gt > 0.0 {
            a = t;
            ga = gt;
            if side == -1 {
                gb /= 2.0;
            }
            side = -1;
        } else {
            b = t;
            gb = gt;
            if side == 1 {
                ga /= 2.0;
            }
            side = 1;
        }
    }
    t
}

/// The profile log-likelihood of coordinate `i` at `t`, by `local` (value, gradient and
/// Hessian): `(P(t), the other coordinate's maximiser, P'(t))`. The other coordinate is found
/// by a one-dimensional damped Newton search from `warm` within its box; `P'(t)` is `∂f/∂x_i`
/// there (the envelope theorem).
fn profile_local(
    local: &dyn Fn(&[f64]) -> Local,
    bounds: &[(f64, f64)],
    i: usize,
    t: f64,
    warm: f64,
) -> (f64, f64, f64, f64) {
    if bounds.len() == 1 {
        let l = local(&[t]);
        return (l.value, 0.0, l.grad[0], 0.0);
    }
    let j = 1 - i;
    let (lo, hi) = bounds[j];
    let point = |s: f64| {
        let mut x = [0.0; 2];
        x[i] = t;
        x[j] = s;
        local(&x)
    };
    let mut s = warm.clamp(lo, hi);
    let mut l = point(s);
    for _ in 0..100 {
        let (g, h) = (l.grad[j], l.hess[j][j]);
        if (s <= lo && g <= 0.0) || (s >= hi && g >= 0.0) {
            break;
        }
        let step = if h < 0.0 { -g / h } else { g.signum() }.clamp(-2.0, 2.0);
        // Newton converges quadratically: a step this small leaves the value within ~10⁻¹².
        if h < 0.0 && step.abs() < 1e-6 {
            break;
        }
        let mut r = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let y = (s + r * step).clamp(lo, hi);
            let ly = point(y);
            if !ly.value.is_nan() && ly.value >= l.value {
                accepted = Some((y, ly));
                break;
            }
            r /= 2.0;
        }
        let Some((y, ly)) = accepted else { break };
        let moved = (y - s).abs();
        s = y;
        l = ly;
        if moved < 1e-10 {
            break;
        }
    }
    // How the maximiser moves with t (the implicit function theorem), to warm-start the next.
    let ds = if l.hess[j][j] < 0.0 {
        -l.hess[i][j] / l.hess[j][j]
    } else {
        0.0
    };
    (l.value, s, l.grad[i], ds)
}

/// The 95 % profile-likelihood interval of coordinate `i`, as [`interval`] defines it, by
/// `local` (value, gradient and Hessian) with `f`'s maximum `max` at `x_hat`: each end by a
/// safeguarded Newton search on the profile from the Wald guess `x̂ ± 1.96 se` (when `se` is
/// known), kept inside the bracket between the optimum and the edge, to a drop within 10⁻⁷ of
/// 1.92.
pub(crate) fn interval_newton(
    local: &dyn Fn(&[f64]) -> Local,
    bounds: &[(f64, f64)],
    x_hat: &[f64],
    max: f64,
    i: usize,
    se: Option<f64>,
) -> ProfileInterval {
    let target = max - DROP_95;
    let warm = if bounds.len() == 2 { x_hat[1 - i] } else { 0.0 };
    let (lo, hi) = bounds[i];
    // The profile at `t` from the inner search started at `guess`; at a point judged outside
    // (below the drop), the inner maximum may be another mode than the one followed from the
    // optimum, so six more starts across the other box (its edges included) are tried and a
    // higher value searched from.
    let eval = |t: f64, guess: f64| {
        let mut best = profile_local(local, bounds, i, t, guess);
        if best.0 - target < 1e-7 && bounds.len() == 2 {
            let j = 1 - i;
            let (olo, ohi) = bounds[j];
            for k in 0..=5 {
                let s0 = olo + (ohi - olo) * k as f64 / 5.0;
                let mut x = [0.0; 2];
                x[i] = t;
                x[j] = s0;
                if local(&x).value > best.0 + 1e-9 {
                    let other = profile_local(local, bounds, i, t, s0);
                    if other.0 > best.0 {
                        best = other;
                    }
                }
            }
        }
        best
    };
    let side = |edge: f64, sign: f64| -> (f64, bool) {
        // The edge first: a profile within the drop there leaves the side open (even where it
        // dips below the drop on the way).
        let (p_edge, _, _, _) = eval(edge, warm);
        if p_edge - target >= 0.0 {
            return (edge, true);
        }
        let (mut a, mut ga) = (x_hat[i], DROP_95);
        let (mut b, mut gb) = (edge, p_edge - target);
        let inside = |t: f64, a: f64, b: f64| (t - a) * (t - b) < 0.0;
        let wald = se.map(|se| x_hat[i] + sign * 1.959_963_984_540_054 * se);
        let mut t = match wald {
            Some(w) if inside(w, a, b) => w,
            _ => (a * gb - b * ga) / (gb - ga),
        };
        // The last point's t, maximiser and its slope, to predict the next maximiser.
        let mut last = (x_hat[i], warm, 0.0);
        // Which end the last step kept: −1 the outer (`b`), 1 the inner (`a`).
        let mut kept = 0;
        for _ in 0..ROOT_STEPS {
            let guess = last.1 + last.2 * (t - last.0);
            let (p, s_t, dp, ds) = eval(t, guess);
            last = (t, s_t, ds);
            let gt = p - target;
            if gt.abs() < 1e-7 || (b - a).abs() < 1e-12 {
                break;
            }
            // The Illinois rule: an end kept twice running has its value halved, so that the
            // bracket's secant does not creep towards the other.
            if gt > 0.0 {
                (a, ga) = (t, gt);
                if kept == -1 {
                    gb /= 2.0;
                }
                kept = -1;
            } else {
                (b, gb) = (t, gt);
                if kept == 1 {
                    ga /= 2.0;
                }
                kept = 1;
            }
            let next = t - gt / dp;
            t = if dp.is_finite() && dp != 0.0 && inside(next, a, b) {
                next
            } else {
                let secant = (a * gb - b * ga) / (gb - ga);
                if inside(secant, a, b) {
                    secant
                } else {
                    (a + b) / 2.0
                }
            };
        }
        (t, false)
    };
    let (low, open_low) = side(lo, -1.0);
    let (high, open_high) = side(hi, 1.0);
    ProfileInterval {
        low,
        high,
        open_low,
        open_high,
    }
}

/// How far the Wald interval's ends may be from the profile interval's, as a fraction of the
/// profile interval's width on the fitted scale, before the two are said to disagree.
pub(crate) const DISAGREEMENT: f64 = 0.25;

/// Whether the Wald interval `x ± 1.96 se` (on the fitted scale) and the profile interval `p`
/// disagree: an end more than [`DISAGREEMENT`] of `p`'s width from `p`'s. An open profile
/// interval is flagged as open, not compared.
pub(crate) fn disagree(p: &ProfileInterval, x: f64, se: f64) -> bool {
    if p.open_low || p.open_high {
        return false;
    }
    let z = 1.959_963_984_540_054;
    let tolerance = DISAGREEMENT * (p.high - p.low);
    (x - z * se - p.low).abs() > tolerance || (x + z * se - p.high).abs() > tolerance
}

#[cfg(test)]
mod tests {
    use super::*;

    // The ends are found to a drop of 1.92 ± 10⁻³ (`ROOT_TOLERANCE`): within 10⁻³ here, where
    // the log-likelihood falls by more than 1 per unit at the ends.

    #[test]
    fn a_quadratic_gives_the_wald_interval() {
        // −(x − 1)² / (2σ²) with σ = 0.5: the 1.92 drop is at 1 ± 1.959964 σ.
        let f = |x: &[f64]| -(x[0] - 1.0).powi(2) / (2.0 * 0.25);
        let iv = interval(&f, &[(-10.0, 10.0)], &[1.0], 0.0, 0);
        let half = 1.959_963_984_540_054 * 0.5;
        assert!((iv.low - (1.0 - half)).abs() < 1e-3, "{iv:?}");
        assert!((iv.high - (1.0 + half)).abs() < 1e-3, "{iv:?}");
        assert!(!iv.open_low && !iv.open_high);
    }

    #[test]
    fn the_other_coordinate_is_maximised_over() {
        // −½ xᵀ A x, A = [[4, 1], [1, 2]] about (1, −2): profiling out x₁ leaves a quadratic in
        // x₀ with variance (A⁻¹)₀₀ = 2/7, so the interval is 1 ± 1.959964 √(2/7).
        let f = |x: &[f64]| {
            let (a, b) = (x[0] - 1.0, x[1] + 2.0);
            -0.5 * (4.0 * a * a + 2.0 * a * b + 2.0 * b * b)
        };
        let bounds = [(-10.0, 10.0), (-10.0, 10.0)];
        let iv = interval(&f, &bounds, &[1.0, -2.0], 0.0, 0);
        let half = 1.959_963_984_540_054 * (2.0f64 / 7.0).sqrt();
        assert!((iv.low - (1.0 - half)).abs() < 1e-3, "{iv:?}");
        assert!((iv.high - (1.0 + half)).abs() < 1e-3, "{iv:?}");
        let iv = interval(&f, &bounds, &[1.0, -2.0], 0.0, 1);
        let half = 1.959_963_984_540_054 * (4.0f64 / 7.0).sqrt();
        assert!((iv.low - (-2.0 - half)).abs() < 1e-3, "{iv:?}");
        assert!((iv.high - (-2.0 + half)).abs() < 1e-3, "{iv:?}");
    }

    #[test]
    fn a_likelihood_flat_towards_an_edge_leaves_the_interval_open_there() {
        // Rises to 0 at the upper edge and never drops by 1.92 before it: open above; below,
        // −e^{−x}… crosses −1.92 at x = −ln 1.92.
        let f = |x: &[f64]| -(-x[0]).exp() + (-5f64).exp();
        let iv = interval(&f, &[(-3.0, 5.0)], &[5.0], f(&[5.0]), 0);
        assert!(iv.open_high && iv.high == 5.0, "{iv:?}");
        assert!(!iv.open_low);
        let expected = -(DROP_95 + (-5f64).exp()).ln();
        assert!((iv.low - expected).abs() < 1e-3, "{iv:?} vs {expected}");
    }

    #[test]
    fn newtons_ends_are_the_quadratics_exactly() {
        // The quadratic of `the_other_coordinate_is_maximised_over`, with its derivatives: the
        // ends 1 ± 1.959964 √(2/7) and −2 ± 1.959964 √(4/7), to a drop within 10⁻⁷.
        let local = |x: &[f64]| {
            let (a, b) = (x[0] - 1.0, x[1] + 2.0);
            Local {
                value: -0.5 * (4.0 * a * a + 2.0 * a * b + 2.0 * b * b),
                grad: [-(4.0 * a + b), -(a + 2.0 * b)],
                hess: [[-4.0, -1.0], [-1.0, -2.0]],
            }
        };
        let bounds = [(-10.0, 10.0), (-10.0, 10.0)];
        let z = 1.959_963_984_540_054;
        for (i, centre, var) in [(0, 1.0, 2.0 / 7.0), (1, -2.0, 4.0 / 7.0)] {
            let half = z * f64::sqrt(var);
            for se in [None, Some(0.5)] {
                let iv = interval_newton(&local, &bounds, &[1.0, -2.0], 0.0, i, se);
                assert!((iv.low - (centre - half)).abs() < 1e-6, "{iv:?}");
                assert!((iv.high - (centre + half)).abs() < 1e-6, "{iv:?}");
                assert!(!iv.open_low && !iv.open_high);
            }
        }
        // Rising to an edge: open there.
        let rising = |x: &[f64]| Local {
            value: -(-x[0]).exp(),
            grad: [(-x[0]).exp(), 0.0],
            hess: [[-(-x[0]).exp(), 0.0], [0.0, 0.0]],
        };
        let iv = interval_newton(&rising, &[(-3.0, 5.0)], &[5.0], -(-5f64).exp(), 0, None);
        assert!(iv.open_high && iv.high == 5.0, "{iv:?}");
        let expected = -(DROP_95 + (-5f64).exp()).ln();
        assert!((iv.low - expected).abs() < 1e-6, "{iv:?} vs {expected}");
    }
}
