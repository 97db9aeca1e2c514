//! Tests of no difference between paired samples, and Holm's correction over several.
//!
//! Every p-value is two-sided. The exact tests are the ones scipy computes, so the Python
//! cross-check (reports/python) can compare digit for digit: McNemar's exact test and the
//! sign test are `scipy.stats.binomtest(k, n, 0.5)`, the signed-rank test
//! `scipy.stats.wilcoxon` (zero differences dropped).

/// The exact two-sided p-value of `k` successes in `n` fair coin flips:
/// `min(1, 2·P(X ≤ min(k, n−k)))`, `X ~ Binomial(n, ½)`; 1 for `n = 0`.
///
/// Summed in log space, since `2⁻ⁿ` underflows past a thousand pairs. For p = ½ this is the
/// same number as scipy's `binomtest`, which sums the outcomes no likelier than `k`.
pub fn binomial_two_sided(k: usize, n: usize) -> f64 {
    let k = k.min(n - k.min(n));
    if n == 0 {
        return 1.0;
    }
    let ln2 = std::f64::consts::LN_2;
    // ln C(n, i) by the ratio C(n, i+1) / C(n, i) = (n − i) / (i + 1).
    let mut ln_c = 0.0;
    let mut terms = Vec::with_capacity(k + 1);
    for i in 0..=k {
        if i > 0 {
            ln_c += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        terms.push(ln_c - n as f64 * ln2);
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tail = top.exp() * terms.iter().map(|t| (t - top).exp()).sum::<f64>();
    (2.0 * tail).min(1.0)
}

/// McNemar's exact test of paired successes: `a_only` pairs where only the first policy opened
/// the box, `b_only` where only the second did; concordant pairs carry no information.
pub fn mcnemar_exact(a_only: usize, b_only: usize) -> f64 {
    binomial_two_sided(a_only, a_only + b_only)
}

/// The sign test of paired differences: how many are positive and negative (zeros dropped).
pub fn sign_test(positive: usize, negative: usize) -> f64 {
    binomial_two_sided(positive, positive + negative)
}

/// Up to this many non-zero differences the signed-rank p-value is exact; beyond, the normal
/// approximation (as scipy switches at 50).
pub const WILCOXON_EXACT_MAX: usize = 50;

/// The Wilcoxon signed-rank test of paired differences.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignedRank {
    /// Non-zero differences (zeros are dropped, scipy's `zero_method="wilcox"`).
    pub n: usize,
    /// The sum of the ranks of the positive differences (ties get their mean rank).
    pub w_plus: f64,
    /// The two-sided p-value.
    pub p: f64,
    /// Whether `p` is exact (the permutation distribution of the signs) or the normal
    /// approximation.
    pub exact: bool,
}

/// Ranks `1 … n` of `values`, ties sharing their mean rank.
fn mid_ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // Positions start … end−1 hold ranks start+1 … end: their mean.
        let rank = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        start = end;
    }
    ranks
}

/// The Wilcoxon signed-rank test of `differences` (finite; zeros dropped).
///
/// Up to [`WILCOXON_EXACT_MAX`] non-zero differences the p-value is exact: the distribution of
/// the positive rank sum when each sign is a fair coin, by dynamic programming over the
/// doubled (so integer) mid-ranks, which keeps it exact with ties too. Beyond, the normal
/// approximation with the tie correction of the variance and no continuity correction,
/// `scipy.stats.wilcoxon(d, method="asymptotic")`. `None` without non-zero differences.
pub fn signed_rank(differences: &[f64]) -> Option<SignedRank> {
    let nonzero: Vec<f64> = differences.iter().copied().filter(|d| *d != 0.0).collect();
    let n = nonzero.len();
    if n == 0 {
        return None;
    }
    let ranks = mid_ranks(&nonzero.iter().map(|d| d.abs()).collect::<Vec<_>>());
    let w_plus: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(d, _)| **d > 0.0)
        .map(|(_, r)| r)
        .sum();
    let exact = n <= WILCOXON_EXACT_MAX;
    let p = if exact {
        // dist[s]: probability that the positive doubled ranks sum to s.
        let doubled: Vec<usize> = ranks.iter().map(|r| (2.0 * r).round() as usize).collect();
        let total: usize = doubled.iter().sum();
        let mut dist = vec![0.0; total + 1];
        dist[0] = 1.0;
        let mut reach = 0;
        for &r in &doubled {
            reach += r;
            for s in (0..=reach).rev() {
                let with = if s >= r { dist[s - r] } else { 0.0 };
                dist[s] = 0.5 * dist[s] + 0.5 * with;
            }
        }
        let w = (2.0 * w_plus).round() as usize;
        let below: f64 = dist[..=w].iter().sum();
        let above: f64 = dist[w..].iter().sum();
        (2.0 * below.min(above)).min(1.0)
    } else {
        let nf = n as f64;
        let mean = nf * (nf + 1.0) / 4.0;
        // Each group of t tied ranks lowers the variance by (t³ − t) / 48.
        let mut sorted = ranks.clone();
        sorted.sort_by(f64::total_cmp);
        let mut ties = 0.0;
        let mut i = 0;
        while i < n {
            let j = sorted[i..].iter().take_while(|r| **r == sorted[i]).count();
            ties += (j.pow(3) - j) as f64;
            i += j;
        }
        let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - ties / 48.0;
        let z = (w_plus - mean) / var.sqrt();
        (2.0 * normal_upper_tail(z.abs())).min(1.0)
    };
    Some(SignedRank {
        n,
        w_plus,
        p,
        exact,
    })
}

/// `P(Z > z)` for a standard normal Z: `erfc(z/√2)/2`.
pub fn normal_upper_tail(z: f64) -> f64 {
    let x = z / std::f64::consts::SQRT_2;
    if x >= 0.0 {
        0.5 * erfc(x)
    } else {
        1.0 - 0.5 * erfc(-x)
    }
}

/// `erfc(x)` for `x ≥ 0`, to about 1e-12 relative: below 2 as `1 − erf(x)` from erf's
/// Taylor series (terms shrink below 1e-17 before 60 of them), beyond by the continued
/// fraction `erfc(x) = e^{−x²}/√π · 1/(x + ½/(x + 1/(x + (3/2)/(x + …))))`, evaluated from
/// its 120th term back (it converges fast there). A p-value of the normal approximation then
/// agrees with scipy's to far more digits than it is ever read.
fn erfc(x: f64) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    if x < 2.0 {
        let mut term = x;
        let mut sum = x;
        for n in 1..200 {
            term *= -x * x / f64::from(n);
            let add = term / f64::from(2 * n + 1);
            sum += add;
            if add.abs() < 1e-17 {
                break;
            }
        }
        1.0 - 2.0 / sqrt_pi * sum
    } else {
        let mut tail = x;
        for k in (1..=120).rev() {
            tail = x + f64::from(k) / 2.0 / tail;
        }
        (-x * x).exp() / sqrt_pi / tail
    }
}

/// Holm's step-down adjustment of `p` (one family of tests): sorted ascending, the i-th
/// smallest (from 0) is multiplied by `m − i`, and each adjusted value is at least the one
/// before, capped at 1. Rejecting where the adjusted p is below α controls the chance of any
/// false rejection in the family at α.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (i, &k) in order.iter().enumerate() {
        running = running.max(((m - i) as f64 * p[k]).min(1.0));
        adjusted[k] = running;
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomial_by_hand() {
        // 1 of 10: P(X ≤ 1) = (1 + 10)/1024, doubled 22/1024.
        assert!((binomial_two_sided(1, 10) - 22.0 / 1024.0).abs() < 1e-15);
        // 9 of 10 mirrors it; 5 of 10 caps at 1; no flips at all is no evidence.
        assert!((binomial_two_sided(9, 10) - 22.0 / 1024.0).abs() < 1e-15);
        assert_eq!(binomial_two_sided(5, 10), 1.0);
        assert_eq!(binomial_two_sided(0, 0), 1.0);
        // 0 of 3000: 2·2⁻³⁰⁰⁰ underflows to 0 without overflowing on the way.
        assert_eq!(binomial_two_sided(0, 3000), 0.0);
        // McNemar with 0 and 6 discordant pairs: 2/64.
        assert!((mcnemar_exact(0, 6) - 2.0 / 64.0).abs() < 1e-15);
        assert_eq!(sign_test(3, 3), 1.0);
    }

    #[test]
    fn mid_ranks_share_ties() {
        assert_eq!(mid_ranks(&[3.0, 1.0, 3.0, 2.0]), [3.5, 1.0, 3.5, 2.0]);
    }

    #[test]
    fn signed_rank_exact_by_hand() {
        // d = 1, 2, 3, −4: ranks 1, 2, 3, 4; W+ = 6. The 16 sign patterns give W+ = the sum of
        // a subset of {1, 2, 3, 4}; sums 6 … 10 occur 2, 2, 1, 1, 1 times, so P(W+ ≥ 6) = 7/16
        // and p = 2·7/16 = 0.875.
        let t = signed_rank(&[1.0, 2.0, 3.0, -4.0]).unwrap();
        assert_eq!((t.n, t.w_plus, t.exact), (4, 6.0, true));
        assert!((t.p - 0.875).abs() < 1e-15);
        // All five positive, zeros dropped: W+ = 15, P(W+ ≥ 15) = 1/32, p = 2/32.
        let t = signed_rank(&[0.5, 1.0, 0.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!((t.n, t.w_plus), (5, 15.0));
        assert!((t.p - 2.0 / 32.0).abs() < 1e-15);
        // Ties: |d| = 1, 1, 2 → ranks 1.5, 1.5, 3; d = 1, −1, 2 gives W+ = 4.5. The eight
        // sign patterns give W+ ∈ {0, 1.5, 1.5, 3, 3, 4.5, 4.5, 6}: P(W+ ≥ 4.5) = 3/8, p = 6/8.
        let t = signed_rank(&[1.0, -1.0, 2.0]).unwrap();
        assert_eq!(t.w_plus, 4.5);
        assert!((t.p - 0.75).abs() < 1e-15);
        assert_eq!(signed_rank(&[0.0, 0.0]), None);
    }

    #[test]
    fn signed_rank_normal_approximation_by_hand() {
        // 60 differences 1 … 60, the first 20 negative: W+ = Σ 21…60 = 1620; mean
        // 60·61/4 = 915; variance 60·61·121/24 = 18452.5, no ties; z = 705/135.84 = 5.1899.
        let d: Vec<f64> = (1..=60)
            .map(|i| if i <= 20 { -f64::from(i) } else { f64::from(i) })
            .collect();
        let t = signed_rank(&d).unwrap();
        assert!(!t.exact && t.w_plus == 1620.0);
        let z: f64 = 705.0 / 18452.5_f64.sqrt();
        assert!((t.p - 2.0 * normal_upper_tail(z)).abs() < 1e-15);
        // 2·P(Z > 5.189930) = erfc(5.189930/√2) = 2.103730203792555e-7 (libm's erfc).
        assert!(
            (t.p / 2.103_730_203_792_555e-7 - 1.0).abs() < 1e-12,
            "{}",
            t.p
        );
    }

    #[test]
    fn normal_tail_against_libm() {
        // The values of 0.5·erfc(z/√2) from C's libm (Python's math.erfc).
        let close = |z: f64, want: f64| {
            let got = normal_upper_tail(z);
            assert!(
                (got / want - 1.0).abs() < 1e-11,
                "z {z}: {got} against {want}"
            );
        };
        close(0.0, 0.5);
        close(1.0, 0.158_655_253_931_457_07);
        close(-1.0, 0.841_344_746_068_542_9);
        close(1.959_963_984_540_054, 0.025);
        close(3.0, 0.001_349_898_031_630_095_7);
        close(2.0, 0.022_750_131_948_179_195);
        close(2.9, 0.001_865_813_300_384_037_3);
        close(3.5355, 2.035_021_225_950_715e-4);
        close(7.0, 1.279_812_543_885_835e-12);
    }

    #[test]
    fn holm_by_hand() {
        // p = 0.01, 0.04, 0.03, 0.5 (m = 4): sorted 0.01·4 = 0.04, 0.03·3 = 0.09,
        // 0.04·2 = 0.08 → 0.09 (monotone), 0.5·1 = 0.5.
        let adj = holm(&[0.01, 0.04, 0.03, 0.5]);
        let expected = [0.04, 0.09, 0.09, 0.5];
        for (a, e) in adj.iter().zip(expected) {
            assert!((a - e).abs() < 1e-12, "{adj:?}");
        }
        assert_eq!(holm(&[0.6, 0.7]), [1.0, 1.0]);
        assert!(holm(&[]).is_empty());
    }
}
