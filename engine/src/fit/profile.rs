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
//! Each end is found from the Wald guess by a safeguarded Newton search on the profile
//! (`interval_newton`), kept inside the bracket between the optimum and the edge (the Illinois
//! rule on the bracket's secant when a step would leave it), the maximum over the other
//! coordinate warm-started from the previous point; after its first step, Newton's method on the
//! two equations of the end (`end_newton`: one evaluation a step instead of an inner search)
//! takes over where it converges. Over `ln β` the inner maximum need not be unique, so a point
//! judged outside, and an end found, are checked against eight starts across its box; over
//! `logit ε` it is (the likelihood is concave in `ε`). The edge is evaluated first, unless the
//! caller's ceiling says it lies below the drop: a profile within the drop there leaves the side
//! open. Round 3's golden-section and Illinois searches (`interval`) are kept for the tests.

use super::optimize::{grid, maximise_other, Inner};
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

/// The 95 % profile-likelihood interval of coordinate `i`, as [`interval`] defines it, by
/// `local` (value, gradient and Hessian) with `f`'s maximum `max` at `x_hat`: each end by a
/// safeguarded Newton search on the profile from the Wald guess `x̂ ± 1.96 se` (when `se` is
/// known), kept inside the bracket between the optimum and the edge, to a drop within 10⁻⁷ of
/// 1.92. `ceiling(edge)` bounds the profile from above at an edge of coordinate `i`
/// (`+∞` where nothing is known): an edge whose ceiling is below the drop is outside without
/// being searched.
pub(crate) fn interval_newton(
    local: &dyn Fn(&[f64]) -> Local,
    bounds: &[(f64, f64)],
    x_hat: &[f64],
    max: f64,
    i: usize,
    se: Option<f64>,
    ceiling: &dyn Fn(f64) -> f64,
) -> ProfileInterval {
    let target = max - DROP_95;
    let warm = if bounds.len() == 2 { x_hat[1 - i] } else { 0.0 };
    let (lo, hi) = bounds[i];
    // The inner search stops at a Newton step below 10⁻⁶: the profile value is then within
    // ~10⁻¹² of its maximum, far inside the root search's 10⁻⁷.
    let inner = |t: f64, guess: f64| maximise_other(local, bounds, i, t, guess, 1e-6, i == 0);
    // `local` at `x_i = t` and the other coordinate `s`.
    let point = |t: f64, s: f64| {
        let mut x = [0.0; 2];
        x[i] = t;
        x[1 - i] = s;
        local(&x)
    };
    // The starts across the other box (its edges included: the optimiser's [`grid`]).
    let starts = || grid(bounds[1 - i], 8);
    // The profile at `t` from the inner search started at `guess`; at a point judged outside
    // (below the drop), the inner maximum over `ln β` may be another mode than the one followed
    // from the optimum, so the eight starts are tried and a higher value searched from. Over
    // `logit ε` the maximum is unique (the likelihood is concave in `ε`).
    let eval = |t: f64, guess: f64| -> Inner {
        let mut best = inner(t, guess);
        if best.value - target < 1e-7 && bounds.len() == 2 && i == 1 {
            for s0 in starts() {
                if point(t, s0).value > best.value + 1e-9 {
                    let other = inner(t, s0);
                    if other.value > best.value {
                        best = other;
                    }
                }
            }
        }
        best
    };
    // Whether one of the starts is higher than `(t, value)`.
    let higher_elsewhere =
        |(t, value): (f64, f64)| starts().any(|s0| point(t, s0).value > value + 1e-9);
    let side = |edge: f64, sign: f64| -> (f64, bool) {
        // The edge first: a profile within the drop there leaves the side open (even where it
        // dips below the drop on the way).
        let bound = ceiling(edge);
        let p_edge = if bound < target {
            bound
        } else {
            eval(edge, warm).value
        };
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
        for step in 0..ROOT_STEPS {
            let guess = last.1 + last.2 * (t - last.0);
            let Inner {
                value: p,
                other: s_t,
                slope: dp,
                drift: ds,
                ..
            } = eval(t, guess);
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
            // After the first step (from the Wald guess, on the profile itself), Newton on the
            // two equations of the end, one evaluation a step; where it does not converge
            // inside the bracket, or one of the starts across the other box is higher there
            // (another mode of `ln β`), this search goes on.
            if step == 0 && bounds.len() == 2 {
                let guess = last.1 + last.2 * (t - last.0);
                if let Some(end) = end_newton(local, bounds, i, target, (a, b), [t, guess]) {
                    if i == 0 || !higher_elsewhere(end) {
                        return (end.0, false);
                    }
                }
            }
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

/// An end of a profile interval of coordinate `i` by Newton's method on the two equations that
/// hold there, `f(x) = target` and `∂f/∂x_j = 0` (the other coordinate at its maximum), from
/// `start = [x_i, x_j]`: each step costs one evaluation of `local`, where a root search on the
/// profile costs an inner search per point. Where the other coordinate is on an edge of its box
/// with its slope pointing out, it stays there and only the first equation is solved. `None`
/// (for the safeguarded search to take over) when a step leaves the bracket `(a, b)` of `x_i`,
/// the other coordinate's curvature is not negative, or 16 steps do not converge; else the end
/// and `f` there.
fn end_newton(
    local: &dyn Fn(&[f64]) -> Local,
    bounds: &[(f64, f64)],
    i: usize,
    target: f64,
    (a, b): (f64, f64),
    start: [f64; 2],
) -> Option<(f64, f64)> {
    let j = 1 - i;
    let (lo, hi) = bounds[j];
    let (mut t, mut s) = (start[0], start[1].clamp(lo, hi));
    for _ in 0..16 {
        if (t - a) * (t - b) >= 0.0 {
            return None;
        }
        let mut x = [0.0; 2];
        x[i] = t;
        x[j] = s;
        let l = local(&x);
        let f = l.value - target;
        let (gi, gj, hji, hjj) = (l.grad[i], l.grad[j], l.hess[j][i], l.hess[j][j]);
        if !(f.is_finite() && gi.is_finite() && gj.is_finite()) {
            return None;
        }
        let held = (s <= lo && gj <= 0.0) || (s >= hi && gj >= 0.0);
        if !held && (hjj >= 0.0 || hjj.is_nan()) {
            return None;
        }
        // The same tolerances as the safeguarded search: a drop within 10⁻⁷ of the target, the
        // other coordinate within a Newton step of 10⁻⁶ of its maximum.
        if f.abs() < 1e-7 && (held || (gj / hjj).abs() < 1e-6) {
            return Some((t, l.value));
        }
        // [[∂f/∂x_i, ∂f/∂x_j], [∂²f/∂x_j∂x_i, ∂²f/∂x_j²]] (dt, ds) = −(f − target, ∂f/∂x_j).
        let (dt, ds) = if held {
            (-f / gi, 0.0)
        } else {
            let det = gi * hjj - gj * hji;
            ((gj * gj - f * hjj) / det, (hji * f - gi * gj) / det)
        };
        if !(dt.is_finite() && ds.is_finite()) {
            return None;
        }
        let scale = (dt.abs().max(ds.abs()) / 2.0).max(1.0);
        t += dt / scale;
        s = (s + ds / scale).clamp(lo, hi);
    }
    None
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

    /// The quadratic of `the_other_coordinate_is_maximised_over`, with its derivatives.
    fn quadratic(x: &[f64]) -> Local {
        let (a, b) = (x[0] - 1.0, x[1] + 2.0);
        Local {
            value: -0.5 * (4.0 * a * a + 2.0 * a * b + 2.0 * b * b),
            grad: [-(4.0 * a + b), -(a + 2.0 * b)],
            hess: [[-4.0, -1.0], [-1.0, -2.0]],
        }
    }

    #[test]
    fn newtons_ends_are_the_quadratics_exactly() {
        // The ends 1 ± 1.959964 √(2/7) and −2 ± 1.959964 √(4/7), to a drop within 10⁻⁷.
        let local = quadratic;
        let bounds = [(-10.0, 10.0), (-10.0, 10.0)];
        let z = 1.959_963_984_540_054;
        for (i, centre, var) in [(0, 1.0, 2.0 / 7.0), (1, -2.0, 4.0 / 7.0)] {
            let half = z * f64::sqrt(var);
            for se in [None, Some(0.5)] {
                let iv = interval_newton(&local, &bounds, &[1.0, -2.0], 0.0, i, se, &|_| {
                    f64::INFINITY
                });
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
        let none = |_: f64| f64::INFINITY;
        let iv = interval_newton(
            &rising,
            &[(-3.0, 5.0)],
            &[5.0],
            -(-5f64).exp(),
            0,
            None,
            &none,
        );
        assert!(iv.open_high && iv.high == 5.0, "{iv:?}");
        let expected = -(DROP_95 + (-5f64).exp()).ln();
        assert!((iv.low - expected).abs() < 1e-6, "{iv:?} vs {expected}");
    }

    #[test]
    fn an_edge_whose_ceiling_is_below_the_drop_gives_the_same_end_unsearched() {
        // The `quadratic`: telling the search that
        // the upper edge of x₁ lies below the drop (as the lapse ceiling does at ε → 1) leaves
        // both ends where they were and evaluates nothing at that edge.
        let calls = std::cell::RefCell::new(Vec::new());
        let local = |x: &[f64]| {
            calls.borrow_mut().push([x[0], x[1]]);
            quadratic(x)
        };
        let bounds = [(-10.0, 10.0), (-10.0, 10.0)];
        let unknown = |_: f64| f64::INFINITY;
        let below = |edge: f64| if edge >= 10.0 { -100.0 } else { f64::INFINITY };
        let searched = interval_newton(&local, &bounds, &[1.0, -2.0], 0.0, 1, Some(0.7), &unknown);
        assert!(calls.borrow().iter().any(|x| x[1] == 10.0));
        calls.borrow_mut().clear();
        let skipped = interval_newton(&local, &bounds, &[1.0, -2.0], 0.0, 1, Some(0.7), &below);
        assert!(calls.borrow().iter().all(|x| x[1] != 10.0));
        assert!(
            (skipped.high - searched.high).abs() < 1e-9,
            "{skipped:?} vs {searched:?}"
        );
        assert_eq!(skipped.low, searched.low);
        assert!(!skipped.open_high);
    }
}
