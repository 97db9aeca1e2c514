//! Maximum likelihood on the unbounded scales `u = ln β`, `v = logit ε`: damped Newton searches
//! from several deterministic starts inside a box on the analytic gradient and Hessian
//! (`maximise_newton`), then the observed information (minus that Hessian) inverted by a small
//! dense solve. Round 3's Nelder–Mead search with a central-difference Hessian (`maximise`)
//! is kept for the tests, as the reference Newton's maxima are checked against.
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
}
