//! Maximum likelihood on the unbounded scales `u = ln β`, `v = logit ε`, on the analytic
//! gradient and Hessian inside a box: for the belief candidates, climbs on the profile over
//! `ln β` from a grid (`maximise_profiled`; the inner maximum over `logit ε` is unique because
//! the likelihood is concave in `ε`); for the expert's one coordinate, damped Newton searches
//! from three starts (`maximise_newton`). The observed information (minus the Hessian) is
//! inverted by a small dense solve. Round 3's Nelder–Mead search with a central-difference
//! Hessian (`maximise`) is kept for the tests, as the reference the maxima are checked against.
//!
//! The box keeps the fit finite where the likelihood is flat towards a limit (β → 0 when scores
//! carry no information, ε → 0 when the subject never lapses); a fit that ends on the box's
//! edge, or whose information is not positive definite, is reported as degenerate rather than
//! given standard errors it does not have.

use nalgebra::{DMatrix, DVector};

use super::table::Local;

/// The box of `ln β`: β from e^−8 ≈ 3·10⁻⁴ to e^6 ≈ 403.
pub(crate) const LN_BETA_RANGE: (f64, f64) = (-8.0, 6.0);
/// The box of `logit ε`: ε from about 6·10⁻⁶ to 1 − 6·10⁻⁶.
pub(crate) const LOGIT_EPS_RANGE: (f64, f64) = (-12.0, 12.0);

/// A fitted parameter as a coordinate of the search: its box and how a verdict names it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Param {
    /// Its name on the natural scale (`β`, `ε`).
    pub(crate) name: &'static str,
    /// The box on the fitted scale.
    pub(crate) range: (f64, f64),
    /// What "at its lower edge" means on the natural scale.
    pub(crate) lower: &'static str,
    /// What "at its upper edge" means.
    pub(crate) upper: &'static str,
}

/// `β`, fitted as `ln β` on [`LN_BETA_RANGE`].
pub(crate) const BETA: Param = Param {
    name: "β",
    range: LN_BETA_RANGE,
    lower: "β at its lower edge (β ≈ e⁻⁸)",
    upper: "β at its upper edge (β ≈ e⁶ ≈ 403)",
};

/// `ε`, fitted as `logit ε` on [`LOGIT_EPS_RANGE`].
pub(crate) const EPSILON: Param = Param {
    name: "ε",
    range: LOGIT_EPS_RANGE,
    lower: "ε at its lower edge 0 (ε ≈ 6·10⁻⁶)",
    upper: "ε at its upper edge 1 (ε ≈ 1 − 6·10⁻⁶)",
};

/// The distance to an edge of the box at which a fit counts as on it.
const EDGE: f64 = 1e-2;

/// A maximum of a function on a box.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Optimum {
    /// The argument.
    pub(crate) x: Vec<f64>,
    /// The maximised value.
    pub(crate) value: f64,
    /// Standard errors of each coordinate from the inverse observed information (`None` when
    /// degenerate).
    pub(crate) se: Option<Vec<f64>>,
    /// Why the fit is degenerate, if it is, naming the parameters: on the box's edge ("β at
    /// its lower edge (β ≈ e⁻⁸)"), or the information is not positive definite ("information
    /// not positive definite in β and ε").
    pub(crate) degenerate: Option<String>,
}

#[cfg(test)]
/// Maximises `f` over the box of `params` from each of `starts`; the best end point wins.
pub(crate) fn maximise(
    f: &dyn Fn(&[f64]) -> f64,
    params: &[Param],
    starts: &[Vec<f64>],
) -> Optimum {
    let bounds: Vec<(f64, f64)> = params.iter().map(|p| p.range).collect();
    let clamp = |x: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(&bounds)
            .map(|(&v, &(lo, hi))| v.clamp(lo, hi))
            .collect()
    };
    let g = |x: &[f64]| -> f64 {
        let y = f(&clamp(x));
        if y.is_nan() {
            f64::NEG_INFINITY
        } else {
            y
        }
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    for start in starts {
        let (x, v) = nelder_mead(&g, &clamp(start));
        let x = clamp(&x);
        if best.as_ref().is_none_or(|(_, b)| v > *b) {
            best = Some((x, v));
        }
    }
    let (x, value) = best.expect("at least one start");
    let information = |x: &[f64]| -hessian(&g, x);
    optimum(params, x, value, &information)
}

/// The [`Optimum`] at `x` (value `value`): degenerate on the box's edge (within [`EDGE`]) or
/// when the observed `information` there is not positive definite, else with the standard
/// errors of its inverse.
fn optimum(
    params: &[Param],
    x: Vec<f64>,
    value: f64,
    information: &dyn Fn(&[f64]) -> DMatrix<f64>,
) -> Optimum {
    let dim = x.len();
    let edges: Vec<&str> = (0..dim)
        .filter_map(|i| {
            let (lo, hi) = params[i].range;
            if x[i] - lo < EDGE {
                Some(params[i].lower)
            } else if hi - x[i] < EDGE {
                Some(params[i].upper)
            } else {
                None
            }
        })
        .collect();
    let mut degenerate = (!edges.is_empty()).then(|| edges.join(" and "));
    let mut se = None;
    if dim > 0 && degenerate.is_none() {
        match information(&x).cholesky() {
            Some(chol) => {
                let cov = chol.inverse();
                se = Some((0..dim).map(|i| cov[(i, i)].sqrt()).collect());
            }
            None => {
                // Named with "and", not a comma: the reason is a CSV field, never quoted.
                let names: Vec<&str> = params.iter().map(|p| p.name).collect();
                degenerate = Some(format!(
                    "information not positive definite in {}",
                    names.join(" and ")
                ));
            }
        }
    }
    Optimum {
        x,
        value,
        se,
        degenerate,
    }
}

/// Maximises over the box of `params` the function whose value, gradient and Hessian `local`
/// gives (docs/fitting.md, "Fitting"): the value at each of `starts`, then a damped,
/// box-projected Newton search from each, best first, the best end point winning; the standard
/// errors come from the analytic observed information there. The edge and not-positive-definite
/// rules are [`maximise`]'s.
pub(crate) fn maximise_newton(
    local: &dyn Fn(&[f64]) -> Local,
    params: &[Param],
    starts: &[Vec<f64>],
) -> Optimum {
    let bounds: Vec<(f64, f64)> = params.iter().map(|p| p.range).collect();
    let dim = params.len();
    let clamp = |x: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(&bounds)
            .map(|(&v, &(lo, hi))| v.clamp(lo, hi))
            .collect()
    };
    let mut scored: Vec<(Vec<f64>, Local)> = starts
        .iter()
        .map(|s| {
            let x = clamp(s);
            let l = local(&x);
            (x, l)
        })
        .collect();
    // The best first; equal values keep the starts' order.
    scored.sort_by(|a, b| finite(b.1.value).total_cmp(&finite(a.1.value)));
    // A search that comes within 10⁻³ of an end point already found is on its way there and
    // is stopped (most starts share one or two maxima).
    let mut ends: Vec<(Vec<f64>, Local)> = Vec::new();
    for (x, l) in scored {
        if let Some(end) = newton(local, &bounds, x, l, &ends) {
            ends.push(end);
        }
    }
    let (x, l) = ends
        .into_iter()
        .reduce(|best, e| if e.1.value > best.1.value { e } else { best })
        .expect("at least one start");
    let information = |_: &[f64]| DMatrix::from_fn(dim, dim, |i, j| -l.hess[i][j]);
    optimum(params, x, l.value, &information)
}

/// The maximum over coordinate `1 − i` of a two-coordinate function with `x_i = t` held,
/// found by [`maximise_other`]: the value there, the other coordinate's maximiser, and the
/// derivatives there.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Inner {
    /// The maximised value, the profile `P(t)`.
    pub(crate) value: f64,
    /// The other coordinate's maximiser.
    pub(crate) other: f64,
    /// `P'(t)`: `∂f/∂x_i` at the maximiser (the envelope theorem).
    pub(crate) slope: f64,
    /// `P''(t)`: `∂²f/∂x_i²` less `(∂²f/∂x_i∂x_j)² / ∂²f/∂x_j²` where the maximiser is inside
    /// its box (the implicit function theorem), `∂²f/∂x_i²` where it is held on an edge.
    pub(crate) curvature: f64,
    /// How the maximiser would move with `t`, `−∂²f/∂x_i∂x_j / ∂²f/∂x_j²` (0 where
    /// `∂²f/∂x_j² ≥ 0`), to warm-start the search at a nearby `t`.
    pub(crate) drift: f64,
    /// `local` at the maximiser.
    pub(crate) at: Local,
}

/// A point of a one-dimensional [`climb`]: the function's value, slope and curvature there.
trait Slope {
    /// `(value, slope, curvature)`.
    fn slope(&self) -> (f64, f64, f64);
}

/// Below this, a Newton step (where the curvature is negative) is taken without checking that
/// the value rises: so close to a maximum the function is quadratic, and its value changes by
/// less than its own rounding (a fit's log-likelihood of thousands sums terms to ~10⁻¹²), so
/// comparing values would only halve steps at random.
const TRUSTED_STEP: f64 = 1e-4;

/// A one-dimensional damped Newton climb within `(lo, hi)` from `x` (where `at` gave `p`),
/// `at(y, &p)` evaluating at `y` from the last point `p` (which it may use to warm-start):
/// a coordinate on an edge whose slope points out of the box stays there; elsewhere the step is
/// `step(x, &p)` when given, else the Newton step where the curvature is negative, else the
/// slope's sign; each at most 2, halved until the value does not fall (unless below
/// [`TRUSTED_STEP`]). It stops once a Newton step is below `tolerance`, or (`None`) as soon
/// as `abandon(x)`. The end point, and whether it is held on an edge.
fn climb<P: Slope + Copy>(
    at: &dyn Fn(f64, &P) -> P,
    step: &dyn Fn(f64, &P) -> Option<f64>,
    (lo, hi): (f64, f64),
    mut x: f64,
    mut p: P,
    tolerance: f64,
    abandon: &dyn Fn(f64) -> bool,
) -> Option<(f64, P, bool)> {
    for _ in 0..100 {
        if abandon(x) {
            return None;
        }
        let (value, slope, curvature) = p.slope();
        if (x <= lo && slope <= 0.0) || (x >= hi && slope >= 0.0) {
            return Some((x, p, true));
        }
        let (d, newton) = match step(x, &p) {
            Some(d) => (d, true),
            None if curvature < 0.0 => ((-slope / curvature).clamp(-2.0, 2.0), true),
            None => (slope.signum(), false),
        };
        if newton && d.abs() < tolerance {
            break;
        }
        let mut r = 1.0;
        let mut accepted = None;
        for _ in 0..40 {
            let y = (x + r * d).clamp(lo, hi);
            let py = at(y, &p);
            if (newton && d.abs() < TRUSTED_STEP) || finite(py.slope().0) >= finite(value) {
                accepted = Some((y, py));
                break;
            }
            r /= 2.0;
        }
        let Some((y, py)) = accepted else { break };
        let moved = (y - x).abs();
        (x, p) = (y, py);
        if moved < 1e-12 {
            break;
        }
    }
    Some((x, p, false))
}

impl Slope for (f64, Local, usize) {
    /// `(s, local there, j)`: the value, and its derivatives in coordinate `j`.
    fn slope(&self) -> (f64, f64, f64) {
        let (_, l, j) = self;
        (l.value, l.grad[*j], l.hess[*j][*j])
    }
}

impl Slope for (f64, Inner) {
    /// `(u, the profile there)`.
    fn slope(&self) -> (f64, f64, f64) {
        (self.1.value, self.1.slope, self.1.curvature)
    }
}

/// The maximum of `local`'s function over coordinate `j = 1 − i` within `bounds`, with
/// `x_i = t`: a [`climb`] from `warm`, stopped once a Newton step is below `tolerance` (the
/// value is then within about `tolerance²` of the maximum). For one coordinate, `local` at `t`.
///
/// When the other coordinate is `logit ε` of a function concave in `ε` (`concave_in_epsilon`:
/// a lapse mixture's log-likelihood at fixed `β`), the Newton step is taken in `ε` itself and
/// mapped back: on the logit scale the likelihood approaches an edge like `e^v`, where Newton
/// crawls by steps of 1, while in `ε` a concave function's step lands on the edge at once.
pub(crate) fn maximise_other(
    local: &dyn Fn(&[f64]) -> Local,
    bounds: &[(f64, f64)],
    i: usize,
    t: f64,
    warm: f64,
    tolerance: f64,
    concave_in_epsilon: bool,
) -> Inner {
    if bounds.len() == 1 {
        let l = local(&[t]);
        return Inner {
            value: l.value,
            other: 0.0,
            slope: l.grad[0],
            curvature: l.hess[0][0],
            drift: 0.0,
            at: l,
        };
    }
    let j = 1 - i;
    let point = |s: f64| {
        let mut x = [0.0; 2];
        x[i] = t;
        x[j] = s;
        (s, local(&x), j)
    };
    let at = |s: f64, _: &(f64, Local, usize)| point(s);
    let step = |s: f64, p: &(f64, Local, usize)| {
        let (_, g, h) = p.slope();
        concave_in_epsilon
            .then(|| epsilon_step(s, g, h, bounds[j]))
            .flatten()
    };
    let s = warm.clamp(bounds[j].0, bounds[j].1);
    let (s, (_, l, _), held) = climb(&at, &step, bounds[j], s, point(s), tolerance, &|_| false)
        .expect("a climb that is never abandoned");
    let (hii, hij, hjj) = (l.hess[i][i], l.hess[i][j], l.hess[j][j]);
    let inside = !held && hjj < 0.0;
    Inner {
        value: l.value,
        other: s,
        slope: l.grad[i],
        curvature: if inside { hii - hij * hij / hjj } else { hii },
        drift: if hjj < 0.0 { -hij / hjj } else { 0.0 },
        at: l,
    }
}

/// The Newton step in `ε = 1 / (1 + e^{−v})` from `v`, as a step in `v` within `(lo, hi)`, for
/// a function whose slope and curvature in `v` are `g` and `h` (`None` where it is not concave
/// in `ε` there). With `e = ε (1 − ε)`, `∂f/∂ε = g / e` and `∂²f/∂ε² = (h − (1 − 2ε) g) / e²`.
fn epsilon_step(v: f64, g: f64, h: f64, (lo, hi): (f64, f64)) -> Option<f64> {
    let sigmoid = |x: f64| 1.0 / (1.0 + (-x).exp());
    let eps = sigmoid(v);
    let e = eps * (1.0 - eps);
    let (d1, d2) = (g / e, (h - (1.0 - 2.0 * eps) * g) / (e * e));
    if !(d2 < 0.0 && d1.is_finite()) {
        return None;
    }
    let target = eps - d1 / d2;
    let to = if target <= sigmoid(lo) {
        lo
    } else if target >= sigmoid(hi) {
        hi
    } else {
        (target / (1.0 - target)).ln()
    };
    Some(to - v)
}

/// Where a Newton step below this in `ln β` stops [`maximise_profiled`]'s search, and below
/// which its inner search over `logit ε` stops: Newton converges quadratically, so the value is
/// then within about 10⁻¹⁶ of the maximum.
const PROFILE_TOLERANCE: f64 = 1e-8;

/// How many `ln β` [`maximise_profiled`] first evaluates the profile at: every ½ across the
/// box, close enough that two maxima of a per-subject profile (they can be 1 apart) do not
/// share an interval without its cubic showing it.
const GRID_POINTS: usize = 29;

/// `n` evenly spaced points across `(lo, hi)`, its edges included: the [`GRID_POINTS`] of
/// [`maximise_profiled`], and the 8 of them (every 2 in `ln β`, the same `β`, whose softmax the
/// table has kept) at which the profile over `ε` looks for other modes of `ln β`.
pub(crate) fn grid((lo, hi): (f64, f64), n: usize) -> impl Iterator<Item = f64> {
    let last = (n - 1) as f64;
    (0..n).map(move |k| lo + (hi - lo) * k as f64 / last)
}

/// The interior maxima, as fractions `s ∈ (0, 1)` of the way, of the cubic that has the values
/// `p0`, `p1` and the slopes `m0`, `m1` (per unit of the interval) at the ends of an interval:
/// where a function sampled at the two ends would peak between them, even where both slopes
/// have the same sign (a maximum and a minimum inside).
fn hermite_maxima(p0: f64, m0: f64, p1: f64, m1: f64) -> Vec<f64> {
    // h'(s) = a s² + b s + c of the Hermite cubic; a maximum where h' = 0 and h'' = 2as + b < 0.
    let a = 6.0 * (p0 - p1) + 3.0 * (m0 + m1);
    let b = 6.0 * (p1 - p0) - 4.0 * m0 - 2.0 * m1;
    let c = m0;
    let roots = if a.abs() < 1e-12 * (b.abs() + c.abs()) {
        vec![-c / b]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            Vec::new()
        } else {
            let r = disc.sqrt();
            vec![(-b - r) / (2.0 * a), (-b + r) / (2.0 * a)]
        }
    };
    roots
        .into_iter()
        .filter(|&s| s > 0.0 && s < 1.0 && 2.0 * a * s + b < 0.0)
        .collect()
}

/// Maximises over the box of `[β, ε]` the function whose value, gradient and Hessian in
/// `(ln β, logit ε)` `local` gives, on the profile over `ln β` (docs/fitting.md, "Fitting"):
/// `P(u) = max_v f(u, v)`. For a lapse mixture `f` is concave in `ε` at every `β`, so the
/// inner maximum over `logit ε` is unique and cheap (the softmax at one `β` is computed once
/// for all of its `ε`); all the search's cost is the number of `β` it visits.
///
/// `P` is evaluated at a [`grid`] of [`GRID_POINTS`] `ln β`; from each point at least as high
/// as its neighbours and from each maximum between two points that their values and slopes
/// imply ([`hermite_maxima`]), highest first, a [`climb`] on `P` (its slope and curvature from
/// the envelope and implicit function theorems) goes to a maximum, and is stopped where it
/// comes within 10⁻³ of one already found; the highest wins, the lowest `β` among equals. Where
/// `P` at the lower edge of `β` is within 10⁻⁹ (relative) of that maximum, the likelihood does not depend on `β`
/// (scores that carry no information) and the lower edge, the least committal, is reported.
/// Standard errors and the degenerate verdicts are [`maximise`]'s, from the analytic Hessian
/// at the maximum.
pub(crate) fn maximise_profiled(local: &dyn Fn(&[f64]) -> Local, params: &[Param; 2]) -> Optimum {
    let bounds = [params[0].range, params[1].range];
    let profile_to = |u: f64, warm: f64, tolerance: f64| {
        (
            u,
            maximise_other(local, &bounds, 0, u, warm, tolerance, true),
        )
    };
    let profile = |u: f64, warm: f64| profile_to(u, warm, PROFILE_TOLERANCE);
    // The grid only chooses the starts, so its inner searches stop earlier (a value within
    // ~10⁻¹⁰ of the inner maximum); each start, and the lower edge, is searched to the full
    // tolerance.
    let mut grid: Vec<(f64, Inner)> = Vec::with_capacity(GRID_POINTS);
    // Each inner search starts from the last point's maximiser (ε ≈ 0.05 at first).
    let mut warm = -3.0;
    for u in self::grid(bounds[0], GRID_POINTS) {
        let p = profile_to(u, warm, 1e-5);
        warm = p.1.other;
        grid.push(p);
    }
    let value = |p: &(f64, Inner)| finite(p.1.value);
    let (lo, hi) = bounds[0];
    // The starts: each grid point at least as high as its neighbours or held on an edge, and
    // each maximum of the cubics through neighbouring points' values and slopes; highest first
    // (equals lowest β first).
    let mut starts: Vec<(f64, Inner)> = Vec::new();
    for k in 0..grid.len() {
        let (u, p) = grid[k];
        let higher = |n: Option<&(f64, Inner)>| n.is_some_and(|n| value(n) > value(&grid[k]));
        let peak = !higher(k.checked_sub(1).and_then(|b| grid.get(b))) && !higher(grid.get(k + 1));
        let held = (u <= lo && p.slope <= 0.0) || (u >= hi && p.slope >= 0.0);
        if peak || held {
            // Searched again to the full tolerance from the grid's looser maximiser.
            starts.push(profile(u, p.other));
        }
        if let Some(&(u1, p1)) = grid.get(k + 1) {
            let width = u1 - u;
            if p.value.is_finite() && p1.value.is_finite() {
                let inside = hermite_maxima(p.value, p.slope * width, p1.value, p1.slope * width);
                for f in inside {
                    let y = u + f * width;
                    starts.push(profile(y, p.other + (p1.other - p.other) * f));
                }
            }
        }
    }
    starts.sort_by(|a, b| value(b).total_cmp(&value(a)));
    let at = |y: f64, p: &(f64, Inner)| profile(y, p.1.other + p.1.drift * (y - p.0));
    let ends = std::cell::RefCell::new(Vec::<(f64, Inner)>::new());
    // A climb that comes within 10⁻³ of a maximum already found is on its way there.
    let abandon = |u: f64| ends.borrow().iter().any(|e| (e.0 - u).abs() < 1e-3);
    for start in starts {
        let end = climb(
            &at,
            &|_, _| None,
            bounds[0],
            start.0,
            start,
            PROFILE_TOLERANCE,
            &abandon,
        );
        if let Some((_, end, _)) = end {
            ends.borrow_mut().push(end);
        }
    }
    let best = ends
        .into_inner()
        .into_iter()
        .reduce(|best, e| if value(&e) > value(&best) { e } else { best })
        .expect("a highest point of the grid");
    let edge = profile(grid[0].0, grid[0].1.other);
    let (u, p) = if value(&edge) >= value(&best) - 1e-9 * value(&best).abs().max(1.0) {
        edge
    } else {
        best
    };
    let l = p.at;
    let information = |_: &[f64]| DMatrix::from_fn(2, 2, |i, j| -l.hess[i][j]);
    optimum(params, vec![u, p.other], l.value, &information)
}

/// `v`, with NaN read as `−∞`.
fn finite(v: f64) -> f64 {
    if v.is_nan() {
        f64::NEG_INFINITY
    } else {
        v
    }
}

/// The damped Newton search of [`maximise_newton`] from `x` (where `local` is `l`), or `None`
/// once it comes within 10⁻³ of one of `ends` (in every coordinate): a
/// coordinate on an edge whose gradient points out of the box is held there; the others take
/// the Newton step (the Hessian shifted until negative definite, each coordinate's step at
/// most 2), halved until the value does not fall (after ten halvings, a gradient step instead);
/// it stops when the Newton step is below 10⁻⁸ or a full step moves less than 10⁻¹⁰.
fn newton(
    local: &dyn Fn(&[f64]) -> Local,
    bounds: &[(f64, f64)],
    mut x: Vec<f64>,
    mut l: Local,
    ends: &[(Vec<f64>, Local)],
) -> Option<(Vec<f64>, Local)> {
    let dim = x.len();
    for _ in 0..200 {
        let near = |e: &(Vec<f64>, Local)| (0..dim).all(|i| (e.0[i] - x[i]).abs() < 1e-3);
        if ends.iter().any(near) {
            return None;
        }
        let free: Vec<usize> = (0..dim)
            .filter(|&i| {
                let (lo, hi) = bounds[i];
                !((x[i] <= lo && l.grad[i] <= 0.0) || (x[i] >= hi && l.grad[i] >= 0.0))
            })
            .collect();
        if free.is_empty() {
            break;
        }
        let (step, shifted) = newton_step(&l, &free);
        // Newton converges quadratically: from a step this small the next lands within
        // ~10⁻¹⁶ of the maximum, and the value moves by ~10⁻¹⁶.
        if !shifted && step.iter().all(|s| s.abs() < 1e-8) {
            break;
        }
        // The Newton direction, halved at most ten times; then the gradient's (at most 0.5 in
        // any coordinate), halved until the value does not fall.
        let top = free.iter().map(|&i| l.grad[i].abs()).fold(0.0, f64::max);
        let ascent: Vec<f64> = free
            .iter()
            .map(|&i| l.grad[i] * 0.5 / top.max(f64::MIN_POSITIVE))
            .collect();
        let mut accepted = None;
        'search: for (direction, halvings) in [(&step, 10), (&ascent, 40)] {
            let mut t = 1.0;
            for _ in 0..=halvings {
                let mut y = x.clone();
                for (k, &i) in free.iter().enumerate() {
                    y[i] = (x[i] + t * direction[k]).clamp(bounds[i].0, bounds[i].1);
                }
                let ly = local(&y);
                if finite(ly.value) >= l.value {
                    accepted = Some((y, ly, t == 1.0 && std::ptr::eq(direction, &step)));
                    break 'search;
                }
                t /= 2.0;
            }
        }
        let Some((y, ly, full)) = accepted else { break };
        let moved = (0..dim).map(|i| (y[i] - x[i]).abs()).fold(0.0, f64::max);
        x = y;
        l = ly;
        if moved < 1e-12 || (full && moved < 1e-10) {
            break;
        }
    }
    Some((x, l))
}

/// The Newton step on the coordinates `free` at `l`: `(−H)⁻¹ ∇`, with `−H` shifted by a
/// multiple of the identity until positive definite, each coordinate at most 2; and whether it
/// was shifted or shortened.
fn newton_step(l: &Local, free: &[usize]) -> (Vec<f64>, bool) {
    let n = free.len();
    let g = DVector::from_fn(n, |k, _| l.grad[free[k]]);
    let info = DMatrix::from_fn(n, n, |a, b| -l.hess[free[a]][free[b]]);
    let scale = info.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-8);
    let mut shift = 0.0;
    let mut step = g.clone();
    for _ in 0..60 {
        let m = &info + DMatrix::identity(n, n) * shift;
        if let Some(chol) = m.cholesky() {
            step = chol.solve(&g);
            break;
        }
        shift = if shift == 0.0 {
            1e-6 * scale
        } else {
            shift * 4.0
        };
    }
    let biggest = step.iter().map(|v| v.abs()).fold(0.0, f64::max);
    if biggest > 2.0 {
        step *= 2.0 / biggest;
    }
    (step.iter().copied().collect(), shift > 0.0 || biggest > 2.0)
}

#[cfg(test)]
/// The Hessian of `f` at `x` by central differences (step 10⁻³ on these unit-scale
/// coordinates).
pub(crate) fn hessian(f: &dyn Fn(&[f64]) -> f64, x: &[f64]) -> DMatrix<f64> {
    let h = 1e-3;
    let dim = x.len();
    let at = |di: usize, si: f64, dj: usize, sj: f64| {
        let mut y = x.to_vec();
        y[di] += si * h;
        y[dj] += sj * h;
        f(&y)
    };
    let mut m = DMatrix::zeros(dim, dim);
    let f0 = f(x);
    for i in 0..dim {
        let mut e = x.to_vec();
        e[i] += h;
        let fp = f(&e);
        e[i] -= 2.0 * h;
        let fm = f(&e);
        m[(i, i)] = (fp - 2.0 * f0 + fm) / (h * h);
        for j in 0..i {
            let v = (at(i, 1.0, j, 1.0) - at(i, 1.0, j, -1.0) - at(i, -1.0, j, 1.0)
                + at(i, -1.0, j, -1.0))
                / (4.0 * h * h);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
    m
}

#[cfg(test)]
/// Nelder–Mead maximisation from `start` (standard coefficients, initial steps of 1, at most
/// 400 iterations or until the simplex's values agree to 10⁻¹⁰).
fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, start: &[f64]) -> (Vec<f64>, f64) {
    let dim = start.len();
    if dim == 0 {
        return (Vec::new(), f(start));
    }
    let mut simplex: Vec<(Vec<f64>, f64)> = (0..=dim)
        .map(|k| {
            let mut x = start.to_vec();
            if k > 0 {
                x[k - 1] += 1.0;
            }
            let v = f(&x);
            (x, v)
        })
        .collect();
    for _ in 0..400 {
        simplex.sort_by(|a, b| b.1.total_cmp(&a.1));
        if (simplex[0].1 - simplex[dim].1).abs() < 1e-10 && simplex[0].1.is_finite() {
            break;
        }
        let centroid: Vec<f64> = (0..dim)
            .map(|i| simplex[..dim].iter().map(|p| p.0[i]).sum::<f64>() / dim as f64)
            .collect();
        let towards = |t: f64| -> Vec<f64> {
            (0..dim)
                .map(|i| centroid[i] + t * (simplex[dim].0[i] - centroid[i]))
                .collect()
        };
        let reflected = towards(-1.0);
        let fr = f(&reflected);
        if fr > simplex[0].1 {
            let expanded = towards(-2.0);
            let fe = f(&expanded);
            simplex[dim] = if fe > fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr > simplex[dim - 1].1 {
            simplex[dim] = (reflected, fr);
        } else {
            let contracted = towards(0.5);
            let fc = f(&contracted);
            if fc > simplex[dim].1 {
                simplex[dim] = (contracted, fc);
            } else {
                let best = simplex[0].0.clone();
                for p in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> = (0..dim)
                        .map(|i| best[i] + 0.5 * (p.0[i] - best[i]))
                        .collect();
                    let v = f(&x);
                    *p = (x, v);
                }
            }
        }
    }
    simplex.sort_by(|a, b| b.1.total_cmp(&a.1));
    simplex.swap_remove(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_quadratic_maximum_and_its_standard_errors() {
        // −½ xᵀ A x with A = [[4, 1], [1, 2]] around (1, −2): the inverse of A is the covariance.
        let f = |x: &[f64]| {
            let (a, b) = (x[0] - 1.0, x[1] + 2.0);
            -0.5 * (4.0 * a * a + 2.0 * a * b + 2.0 * b * b)
        };
        let wide = |name| Param {
            name,
            range: (-10.0, 10.0),
            lower: "low",
            upper: "high",
        };
        let o = maximise(
            &f,
            &[wide("a"), wide("b")],
            &[vec![0.0, 0.0], vec![3.0, 3.0]],
        );
        assert!((o.x[0] - 1.0).abs() < 1e-4 && (o.x[1] + 2.0).abs() < 1e-4);
        let se = o.se.unwrap();
        // A⁻¹ = [[2, −1], [−1, 4]] / 7.
        assert!((se[0] - (2.0f64 / 7.0).sqrt()).abs() < 1e-4);
        assert!((se[1] - (4.0f64 / 7.0).sqrt()).abs() < 1e-4);
    }

    #[test]
    fn a_maximum_on_the_edge_is_degenerate_and_named() {
        // Increasing in ln β: β ends at its upper edge.
        let f = |x: &[f64]| x[0];
        let o = maximise(&f, &[BETA], &[vec![0.0]]);
        assert!((o.x[0] - LN_BETA_RANGE.1).abs() < 1e-9);
        assert_eq!(
            o.degenerate.as_deref(),
            Some("β at its upper edge (β ≈ e⁶ ≈ 403)")
        );
        assert!(o.se.is_none());
        // Decreasing in both: both at their lower edges, named in order.
        let f = |x: &[f64]| -x[0] - x[1];
        let o = maximise(&f, &[BETA, EPSILON], &[vec![0.0, 0.0]]);
        assert_eq!(
            o.degenerate.as_deref(),
            Some("β at its lower edge (β ≈ e⁻⁸) and ε at its lower edge 0 (ε ≈ 6·10⁻⁶)")
        );
    }

    #[test]
    fn a_flat_direction_is_named_as_not_positive_definite() {
        // Peaked in ln β at 1, flat in logit ε: the information is singular.
        let f = |x: &[f64]| -(x[0] - 1.0).powi(2);
        let o = maximise(&f, &[BETA, EPSILON], &[vec![0.0, 0.0]]);
        assert_eq!(
            o.degenerate.as_deref(),
            Some("information not positive definite in β and ε")
        );
    }

    #[test]
    fn the_cubic_shows_a_peak_between_two_rising_points() {
        // A symmetric bump (values 0, slopes ±1): its peak halfway.
        let at = hermite_maxima(0.0, 1.0, 0.0, -1.0);
        assert_eq!(at.len(), 1);
        assert!((at[0] - 0.5).abs() < 1e-12, "{at:?}");
        // Slopes 3 at both ends, values 0 and 0.1: h' = 17.4 s² − 17.4 s + 3 vanishes at
        // s = (17.4 ± √93.96) / 34.8, the lower root a maximum (h'' = 34.8 s − 17.4 < 0).
        let at = hermite_maxima(0.0, 3.0, 0.1, 3.0);
        let expected = (17.4 - 93.96f64.sqrt()) / 34.8;
        assert_eq!(at.len(), 1);
        assert!((at[0] - expected).abs() < 1e-12, "{at:?} vs {expected}");
        // A straight rise has none.
        assert!(hermite_maxima(0.0, 1.0, 1.0, 1.0).is_empty());
    }

    /// `g(u) − (v − c)² / 2` with its derivatives, `g` two Gaussian bumps: a narrow higher one
    /// at 1.0 and a wide lower one at 2.3.
    fn two_bumps(x: &[f64]) -> Local {
        let bump = |u: f64, centre: f64, width: f64, height: f64| {
            let d = u - centre;
            let e = height * (-d * d / width).exp();
            (
                e,
                -2.0 * d / width * e,
                (4.0 * d * d / (width * width) - 2.0 / width) * e,
            )
        };
        let (a, da, dda) = bump(x[0], 1.0, 0.05, 1.0);
        let (b, db, ddb) = bump(x[0], 2.3, 0.1, 0.9);
        let c = -2.0;
        Local {
            value: a + b - (x[1] - c).powi(2) / 2.0,
            grad: [da + db, -(x[1] - c)],
            hess: [[dda + ddb, 0.0], [0.0, -1.0]],
        }
    }

    #[test]
    fn the_profile_search_finds_the_higher_of_two_maxima() {
        let o = maximise_profiled(&two_bumps, &[BETA, EPSILON]);
        // The narrow bump's maximum, moved a little by the wide one's tail.
        let scan = (0..200_001)
            .map(|k| 0.5 + k as f64 * 1e-5)
            .max_by(|a, b| {
                two_bumps(&[*a, -2.0])
                    .value
                    .total_cmp(&two_bumps(&[*b, -2.0]).value)
            })
            .expect("points");
        assert!((o.x[0] - scan).abs() < 1e-4, "{:?} vs {scan}", o.x);
        assert!((o.x[1] + 2.0).abs() < 1e-6, "{:?}", o.x);
        assert!(o.value >= two_bumps(&[scan, -2.0]).value - 1e-12);
        assert!(o.degenerate.is_none() && o.se.is_some());
    }

    #[test]
    fn the_profile_search_holds_an_edge_where_the_likelihood_rises_to_it() {
        // Rising in ln β all the way to its upper edge, peaked in logit ε at 1: degenerate at
        // β's upper edge, ε found.
        let rising = |x: &[f64]| Local {
            value: x[0] - (x[1] - 1.0).powi(2),
            grad: [1.0, -2.0 * (x[1] - 1.0)],
            hess: [[0.0, 0.0], [0.0, -2.0]],
        };
        let o = maximise_profiled(&rising, &[BETA, EPSILON]);
        assert_eq!(o.x[0], LN_BETA_RANGE.1);
        assert!((o.x[1] - 1.0).abs() < 1e-6, "{:?}", o.x);
        assert_eq!(o.degenerate.as_deref(), Some(BETA.upper));
    }

    #[test]
    fn the_epsilon_step_of_a_concave_lapse_likelihood_lands_on_its_maximum() {
        // f = ln(0.5 + 0.5 ε) + ln(1 − 0.9 ε), concave in ε: f' = 0 where
        // 0.5 (1 − 0.9 ε) = 0.9 (0.5 + 0.5 ε), at ε = 1/18. Its slope and curvature in v = logit ε
        // are f' e and f'' e² + f' e (1 − 2ε), e = ε (1 − ε).
        let in_v = |v: f64, d1: &dyn Fn(f64) -> f64, d2: &dyn Fn(f64) -> f64| {
            let eps = 1.0 / (1.0 + (-v).exp());
            let e = eps * (1.0 - eps);
            (
                d1(eps) * e,
                d2(eps) * e * e + d1(eps) * e * (1.0 - 2.0 * eps),
            )
        };
        let d1 = |eps: f64| 0.5 / (0.5 + 0.5 * eps) - 0.9 / (1.0 - 0.9 * eps);
        let d2 = |eps: f64| -0.25 / (0.5 + 0.5 * eps).powi(2) - 0.81 / (1.0 - 0.9 * eps).powi(2);
        let mut v = 3.0;
        for _ in 0..8 {
            let (g, h) = in_v(v, &d1, &d2);
            v += epsilon_step(v, g, h, LOGIT_EPS_RANGE).expect("concave");
        }
        assert!((v - (1.0f64 / 17.0).ln()).abs() < 1e-12, "{v}");
        // Falling in ε everywhere (f = ln(1 − 0.5 ε)): one step lands on the lower edge.
        let (g, h) = in_v(0.0, &|e| -0.5 / (1.0 - 0.5 * e), &|e| {
            -0.25 / (1.0 - 0.5 * e).powi(2)
        });
        let step = epsilon_step(0.0, g, h, LOGIT_EPS_RANGE).expect("concave");
        assert_eq!(step, LOGIT_EPS_RANGE.0);
    }
}
