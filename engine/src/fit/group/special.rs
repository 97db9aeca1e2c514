//! The special functions random-effects model selection needs: the digamma function, the
//! regularised incomplete gamma and beta functions, and Beta quantiles.
//!
//! `ln Γ` is libm's `lgamma` (as in the belief's `ln B`). The series and continued fractions
//! are the classical ones (Abramowitz & Stegun 6.5.29 and 6.5.31 for the gamma function,
//! 26.5.8 for the beta function), each evaluated to double precision; the tests check them
//! against closed forms.

/// `ln Γ(x)`.
pub(crate) fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// The digamma function `ψ(x) = d ln Γ(x) / dx` for `x > 0`: the recurrence
/// `ψ(x) = ψ(x + 1) − 1/x` up to `x ≥ 10`, then the asymptotic series (its first omitted
/// term is below 10⁻¹⁴ there).
pub(crate) fn digamma(mut x: f64) -> f64 {
    let mut shift = 0.0;
    while x < 10.0 {
        shift -= 1.0 / x;
        x += 1.0;
    }
    let inv2 = 1.0 / (x * x);
    // ψ(x) ≈ ln x − 1/(2x) − Σ B_2k / (2k x^2k), k = 1…5.
    let series = inv2
        * (1.0 / 12.0
            - inv2
                * (1.0 / 120.0
                    - inv2 * (1.0 / 252.0 - inv2 * (1.0 / 240.0 - inv2 * (1.0 / 132.0)))));
    shift + x.ln() - 0.5 / x - series
}

/// `ln P(a, x)`, the log of the regularised lower incomplete gamma function
/// `P(a, x) = γ(a, x) / Γ(a)`, for `a > 0`, `x ≥ 0`; computed in log space so that it stays
/// finite where `P` underflows (`x` far below `a`), `-inf` at `x = 0`.
pub(crate) fn ln_gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let log_prefix = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        // P(a, x) = x^a e^−x / Γ(a + 1) · Σ_n x^n / ((a + 1)…(a + n)).
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, 0.0);
        while term.abs() > sum.abs() * 1e-17 && n < 10_000.0 {
            n += 1.0;
            term *= x / (a + n);
            sum += term;
        }
        log_prefix + sum.ln()
    } else {
        // Q(a, x) = x^a e^−x / Γ(a) · 1 / (x + 1 − a − 1·(1 − a) / (x + 3 − a − …)), by the
        // modified Lentz method; P = 1 − Q.
        let q = (log_prefix + ln_continued_fraction_q(a, x)).exp();
        (-q).ln_1p()
    }
}

/// `ln` of the continued fraction of `Q(a, x)` (without its prefactor), for `x ≥ a + 1`.
fn ln_continued_fraction_q(a: f64, x: f64) -> f64 {
    let tiny = 1e-300;
    let mut b = x + 1.0 - a;
    let mut c = 1.0 / tiny;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..10_000 {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        d = an * d + b;
        if d.abs() < tiny {
            d = tiny;
        }
        c = b + an / c;
        if c.abs() < tiny {
            c = tiny;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h.ln()
}

/// The regularised incomplete beta function `I_x(a, b)`, the CDF of Beta(a, b) at `x`, for
/// `a, b > 0`: the continued fraction on whichever side of the mean converges fast, the other
/// by the symmetry `I_x(a, b) = 1 − I_{1−x}(b, a)`.
pub(crate) fn beta_cdf(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let log_prefix = a * x.ln() + b * (-x).ln_1p() - (ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b));
    if x < (a + 1.0) / (a + b + 2.0) {
        (log_prefix + beta_continued_fraction(x, a, b).ln()).exp() / a
    } else {
        1.0 - (log_prefix + beta_continued_fraction(1.0 - x, b, a).ln()).exp() / b
    }
}

/// The continued fraction of `I_x(a, b)` (without its prefactor `x^a (1−x)^b / (a B(a, b))`),
/// by the modified Lentz method.
fn beta_continued_fraction(x: f64, a: f64, b: f64) -> f64 {
    let tiny = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    if d.abs() < tiny {
        d = tiny;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..10_000 {
        let m = m as f64;
        let even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        let odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        for coefficient in [even, odd] {
            d = 1.0 + coefficient * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = 1.0 + coefficient / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// The `p`-quantile of Beta(a, b), by bisection on [`beta_cdf`] (monotone, so bisection cannot
/// fail; 200 halvings reach the resolution of a double anywhere in (0, 1)).
pub(crate) fn beta_quantile(p: f64, a: f64, b: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if beta_cdf(mid, a, b) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digamma_matches_closed_forms() {
        // ψ(1) = −γ (Euler–Mascheroni); ψ(1/2) = −γ − 2 ln 2; ψ(n + 1) = ψ(n) + 1/n.
        let euler = 0.577_215_664_901_532_9;
        assert!((digamma(1.0) + euler).abs() < 1e-13);
        assert!((digamma(0.5) + euler + 2.0 * 2f64.ln()).abs() < 1e-13);
        assert!((digamma(4.0) - (1.0 + 0.5 + 1.0 / 3.0 - euler)).abs() < 1e-13);
        // Large x: ψ(x) ≈ ln x − 1/(2x).
        assert!((digamma(1e6) - (1e6f64.ln() - 0.5e-6)).abs() < 1e-13);
    }

    #[test]
    fn incomplete_gamma_matches_closed_forms() {
        // P(1, x) = 1 − e^−x; P(2, x) = 1 − (1 + x) e^−x; on both sides of the series/fraction
        // switch at x = a + 1.
        for x in [1e-8f64, 0.3, 1.0, 1.9, 2.1, 5.0, 30.0] {
            let p1 = -(-x).exp_m1();
            assert!((ln_gamma_p(1.0, x).exp() - p1).abs() < 1e-14 * p1.max(1e-300) + 1e-16);
            let p2 = 1.0 - (1.0 + x) * (-x).exp();
            if p2 > 1e-10 {
                assert!((ln_gamma_p(2.0, x).exp() - p2).abs() < 1e-13, "x = {x}");
            }
        }
        // Far in the lower tail P(a, x) ≈ x^a e^−x / Γ(a + 1): finite in log space.
        let ln_p = ln_gamma_p(50.0, 1e-3);
        let approx = 50.0 * 1e-3f64.ln() - 1e-3 - ln_gamma(51.0);
        assert!((ln_p - approx).abs() < 1e-4, "{ln_p} vs {approx}");
        assert_eq!(ln_gamma_p(3.0, 0.0), f64::NEG_INFINITY);
    }

    #[test]
    fn incomplete_beta_matches_closed_forms() {
        // I_x(1, 1) = x; I_x(2, 1) = x²; I_x(1, 3) = 1 − (1 − x)³; I_{1/2}(a, a) = 1/2.
        for x in [0.01, 0.2, 0.5, 0.7, 0.99] {
            assert!((beta_cdf(x, 1.0, 1.0) - x).abs() < 1e-14);
            assert!((beta_cdf(x, 2.0, 1.0) - x * x).abs() < 1e-14);
            assert!((beta_cdf(x, 1.0, 3.0) - (1.0 - (1.0 - x).powi(3))).abs() < 1e-14);
        }
        for a in [0.5, 3.0, 40.0] {
            assert!((beta_cdf(0.5, a, a) - 0.5).abs() < 1e-13);
        }
    }

    #[test]
    fn beta_quantiles_invert_the_cdf() {
        // Beta(2, 1) has CDF x²: its 0.25-quantile is 0.5; Beta(1, 1) is uniform.
        assert!((beta_quantile(0.25, 2.0, 1.0) - 0.5).abs() < 1e-12);
        assert!((beta_quantile(0.975, 1.0, 1.0) - 0.975).abs() < 1e-12);
        for (a, b) in [(1.0, 9.0), (7.5, 3.5), (101.0, 2.0)] {
            for p in [0.025, 0.5, 0.975] {
                let q = beta_quantile(p, a, b);
                assert!(
                    (beta_cdf(q, a, b) - p).abs() < 1e-10,
                    "Beta({a}, {b}) at {p}"
                );
            }
        }
    }
}
