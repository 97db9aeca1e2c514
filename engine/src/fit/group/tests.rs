//! Random-effects BMS against hand-computed cases, an independent Gibbs sampler and a
//! known-frequency simulation; families against their definition.

use rand::Rng;

use super::families::{partitions, FamilyEntry, Partition};
use super::special::{beta_cdf, beta_quantile, digamma, ln_gamma};
use super::*;
use crate::fit::Candidate;
use crate::rng::{rng_from_seed, TrialRng};
use crate::script::api::sample::ln_gamma_sample;

/// A subjects × 2 table where each subject's evidence is overwhelmingly for one model:
/// `winners[n]` gets 0, the other −1000.
fn decisive(winners: &[usize]) -> Vec<f64> {
    winners
        .iter()
        .flat_map(|&w| {
            if w == 0 {
                [0.0, -1000.0]
            } else {
                [-1000.0, 0.0]
            }
        })
        .collect()
}

#[test]
fn decisive_evidence_counts_subjects() {
    // 7 subjects certainly of model 0, 3 of model 1: g is 0/1, so α = α₀ + counts = (8, 4),
    // frequencies 8/12 and 4/12, intervals the Beta(8, 4) quantiles, EP₀ = 1 − I_{1/2}(8, 4).
    let table = decisive(&[0, 0, 1, 0, 0, 1, 0, 1, 0, 0]);
    let r = rfx(&table, &[1.0, 1.0]);
    assert!((r.alpha[0] - 8.0).abs() < 1e-12 && (r.alpha[1] - 4.0).abs() < 1e-12);
    assert!((r.frequency[0] - 2.0 / 3.0).abs() < 1e-12);
    let (lo, hi) = r.interval[0];
    assert!((beta_cdf(lo, 8.0, 4.0) - 0.025).abs() < 1e-10);
    assert!((beta_cdf(hi, 8.0, 4.0) - 0.975).abs() < 1e-10);
    // I_{1/2}(8, 4) = Σ_{j=8}^{11} C(11, j) / 2¹¹ = (165 + 55 + 11 + 1) / 2048 = 232/2048.
    let ep0 = 1.0 - 232.0 / 2048.0;
    assert!((r.exceedance[0] - ep0).abs() < 1e-9, "{:?}", r.exceedance);
    // F₀ = Σ_n (0 − ln 2) (the −1000 entries add e^−1000 ≈ 0), and
    // F₁ = ln Γ(2) + Σ_n E[ln r_{m_n}] + ln B(8, 4) − 7 E[ln r₀] − 3 E[ln r₁] = ln B(8, 4)
    // (the g are exact, so their entropy is 0 and E ln r cancels).
    assert!((r.null_evidence + 10.0 * 2f64.ln()).abs() < 1e-9);
    let ln_b = ln_gamma(8.0) + ln_gamma(4.0) - ln_gamma(12.0);
    assert!((r.free_energy - ln_b).abs() < 1e-9);
    // BOR = 1 / (1 + e^(F₁ − F₀)) and PXP = (1 − BOR) EP + BOR / 2.
    let bor = 1.0 / (1.0 + (ln_b + 10.0 * 2f64.ln()).exp());
    assert!((r.bor - bor).abs() < 1e-12);
    assert!((r.protected_exceedance[0] - ((1.0 - bor) * ep0 + bor / 2.0)).abs() < 1e-9);
}

#[test]
fn one_model_for_everyone_leaves_little_risk() {
    // 30 subjects all decisively of model 0: α = (31, 1), EP₀ = 1 − 2⁻³¹, and the null
    // (equal frequencies) is all but excluded: BOR = 1 / (1 + B(31, 1) 2³⁰) = 1 / (1 + 2³⁰/31).
    let r = rfx(&decisive(&[0; 30]), &[1.0, 1.0]);
    assert!((r.alpha[0] - 31.0).abs() < 1e-12);
    assert!((r.exceedance[0] - (1.0 - 0.5f64.powi(31))).abs() < 1e-9);
    let bor = 1.0 / (1.0 + 2f64.powi(30) / 31.0);
    assert!((r.bor - bor).abs() < 1e-15, "{} vs {bor}", r.bor);
    assert!(r.protected_exceedance[0] > 0.999_999);
}

#[test]
fn equal_evidence_gives_equal_frequencies_and_a_high_risk() {
    // Every subject's evidence the same under all 3 models: g = 1/3 everywhere, α = 1 + N/3,
    // EP = PXP = 1/3, and the null model explains the data as well with no free frequencies.
    let n = 20.0;
    let table = vec![-12.5; 20 * 3];
    let r = rfx(&table, &[1.0; 3]);
    let a = 1.0 + n / 3.0;
    for k in 0..3 {
        assert!((r.alpha[k] - a).abs() < 1e-9);
        assert!((r.frequency[k] - 1.0 / 3.0).abs() < 1e-12);
        assert!((r.exceedance[k] - 1.0 / 3.0).abs() < 1e-9);
        assert!((r.protected_exceedance[k] - 1.0 / 3.0).abs() < 1e-9);
    }
    // F₀ = N ℓ exactly; F₁ = ln Γ(3) + N (ℓ + E ln r + ln 3) + 3 ln Γ(a) − ln Γ(3a)
    //      − 3 (a − 1) E ln r, with E ln r = ψ(a) − ψ(3a) (g = 1/3 has entropy ln 3).
    let e = digamma(a) - digamma(3.0 * a);
    let f1 = ln_gamma(3.0) + n * (-12.5 + e + 3f64.ln()) + 3.0 * ln_gamma(a)
        - ln_gamma(3.0 * a)
        - 3.0 * (a - 1.0) * e;
    assert!((r.null_evidence - n * -12.5).abs() < 1e-9);
    assert!(
        (r.free_energy - f1).abs() < 1e-9,
        "{} vs {f1}",
        r.free_energy
    );
    assert!(r.bor > 0.9, "BOR {}", r.bor);
}

#[test]
fn evidence_shifted_per_subject_changes_nothing() {
    // Only differences between a subject's models matter: adding c_n to a row changes F₀ and
    // F₁ by Σ c_n each and nothing else.
    let table = vec![-3.0, -4.0, -2.5, -8.0, -7.5, -7.0, -1.0, -1.5, -0.5];
    let shifted: Vec<f64> = table
        .iter()
        .enumerate()
        .map(|(i, l)| l + [10.0, -50.0, 3.0][i / 3])
        .collect();
    let (a, b) = (rfx(&table, &[1.0; 3]), rfx(&shifted, &[1.0; 3]));
    for k in 0..3 {
        assert!((a.alpha[k] - b.alpha[k]).abs() < 1e-9);
    }
    assert!((a.bor - b.bor).abs() < 1e-9);
}

/// Dirichlet(α) draw.
fn dirichlet(alpha: &[f64], rng: &mut TrialRng) -> Vec<f64> {
    let ln_g: Vec<f64> = alpha.iter().map(|&a| ln_gamma_sample(a, rng)).collect();
    let max = ln_g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let g: Vec<f64> = ln_g.iter().map(|l| (l - max).exp()).collect();
    let total: f64 = g.iter().sum();
    g.iter().map(|x| x / total).collect()
}

/// An independent implementation of the same posterior: a Gibbs sampler over `(r, m)`,
/// alternating `m_n ~ Cat(r_k exp(ℓ_nk))` and `r ~ Dir(α₀ + counts)` (Stephan et al. 2009 and
/// Rigoux et al. 2014 use it to check the variational approximation). Returns the posterior
/// mean of `r` and the fraction of draws in which each model's frequency was the largest.
fn gibbs(table: &[f64], k: usize, sweeps: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = rng_from_seed(seed);
    let mut r = vec![1.0 / k as f64; k];
    let (mut mean, mut wins) = (vec![0.0; k], vec![0.0; k]);
    let burn_in = sweeps / 10;
    for sweep in 0..sweeps {
        let mut counts = vec![1.0; k];
        for row in table.chunks_exact(k) {
            let w: Vec<f64> = row.iter().zip(&r).map(|(l, p)| l + p.ln()).collect();
            let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let p: Vec<f64> = w.iter().map(|x| (x - max).exp()).collect();
            let mut u = rng.gen::<f64>() * p.iter().sum::<f64>();
            let mut m = k - 1;
            for (j, pj) in p.iter().enumerate() {
                if u < *pj {
                    m = j;
                    break;
                }
                u -= pj;
            }
            counts[m] += 1.0;
        }
        r = dirichlet(&counts, &mut rng);
        if sweep >= burn_in {
            for j in 0..k {
                mean[j] += r[j];
            }
            let best = (0..k).max_by(|&a, &b| r[a].total_cmp(&r[b])).unwrap();
            wins[best] += 1.0;
        }
    }
    let kept = (sweeps - burn_in) as f64;
    (
        mean.iter().map(|m| m / kept).collect(),
        wins.iter().map(|w| w / kept).collect(),
    )
}

#[test]
fn variational_posterior_agrees_with_a_gibbs_sampler() {
    // 16 subjects, 3 models, evidence gaps of a few nats: ambiguous enough that g is not 0/1.
    let mut rng = rng_from_seed(5);
    let mut table = Vec::new();
    for n in 0..16 {
        let truth = [0, 0, 1, 0, 2, 0, 1, 0][n % 8];
        for k in 0..3 {
            let gap = if k == truth { 2.0 } else { 0.0 };
            table.push(gap + rng.gen::<f64>() * 2.0 - 1.0);
        }
    }
    let vb = rfx(&table, &[1.0; 3]);
    let (mean, ep) = gibbs(&table, 3, 40_000, 9);
    // Measured: VB frequencies (0.586, 0.282, 0.132) against the sampler's (0.581, 0.279,
    // 0.139); exceedance probabilities (0.926, 0.069, 0.005) against (0.840, 0.140, 0.020).
    // The means agree; the mean-field posterior is narrower than the exact one (q(r) ignores
    // that r and the assignments are correlated), so VB's exceedance probability of the
    // leader is larger — the known overconfidence of the approximation (Rigoux et al. 2014).
    for k in 0..3 {
        assert!(
            (vb.frequency[k] - mean[k]).abs() < 0.01,
            "{:?} vs {mean:?}",
            vb.frequency
        );
        assert!(
            (vb.exceedance[k] - ep[k]).abs() < 0.1,
            "{:?} vs {ep:?}",
            vb.exceedance
        );
    }
    assert!(vb.exceedance[0] > ep[0] && ep[0] > 0.8);
}

/// `N` synthetic subjects of two models: each subject's model is 0 with probability `r`; its
/// evidence for its own model exceeds the other's by `gap` plus Normal noise of s.d. 1 (so a
/// few subjects point the wrong way).
fn known_frequency(r: f64, n: usize, gap: f64, rng: &mut TrialRng) -> Vec<f64> {
    let mut table = Vec::with_capacity(2 * n);
    for _ in 0..n {
        let own = if rng.gen::<f64>() < r { 0 } else { 1 };
        let u1: f64 = rng.gen::<f64>().max(f64::MIN_POSITIVE);
        let noise = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * rng.gen::<f64>()).cos();
        let d = gap + noise;
        table.extend(if own == 0 { [d, 0.0] } else { [0.0, d] });
    }
    table
}

#[test]
fn a_known_frequency_is_recovered_within_its_interval() {
    // r = 0.7, 40 subjects, a gap of 3 nats: the 95 % interval on r₀ covered 0.7 in 91 of 100
    // seeds (measured; the seeds are fixed, so the count is too), and the mean estimate over
    // seeds was 0.713. A 95 % interval should cover in about 95 of 100 (Binomial(100, 0.95)
    // gives 91 or fewer one time in 30); at least 85 is asserted, which a wrong interval (one
    // from the wrong Beta, or half as wide) does not reach.
    let (seeds, mut covered, mut sum) = (100, 0, 0.0);
    for seed in 0..seeds {
        let mut rng = rng_from_seed(1_000 + seed);
        let r = rfx(&known_frequency(0.7, 40, 3.0, &mut rng), &[1.0, 1.0]);
        let (lo, hi) = r.interval[0];
        if lo <= 0.7 && 0.7 <= hi {
            covered += 1;
        }
        sum += r.frequency[0];
    }
    assert!(covered >= 85, "covered in {covered} of {seeds} seeds");
    assert!(
        (sum / seeds as f64 - 0.7).abs() < 0.02,
        "mean {}",
        sum / 100.0
    );
}

#[test]
fn interval_quantiles_are_the_beta_marginal() {
    let r = rfx(&[0.0, -1.0, -2.0, 0.5, -0.1, 0.3], &[1.0, 1.0, 1.0]);
    let total: f64 = r.alpha.iter().sum();
    for k in 0..3 {
        let (lo, hi) = r.interval[k];
        assert_eq!(lo, beta_quantile(0.025, r.alpha[k], total - r.alpha[k]));
        assert_eq!(hi, beta_quantile(0.975, r.alpha[k], total - r.alpha[k]));
        assert!(lo < r.frequency[k] && r.frequency[k] < hi);
    }
    assert!((r.exceedance.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    assert!((r.protected_exceedance.iter().sum::<f64>() - 1.0).abs() < 1e-9);
}

fn candidates(specs: &[(&str, &str)]) -> Vec<Candidate> {
    specs
        .iter()
        .map(|(s, p)| Candidate::new(s, p, 1).unwrap())
        .collect()
}

fn shape(p: &Partition) -> Vec<(String, Vec<usize>)> {
    p.families
        .iter()
        .map(|f| (f.name.clone(), f.members.clone()))
        .collect()
}

#[test]
fn built_in_partitions_group_by_strategy_and_prior() {
    let c = candidates(&[
        ("random", "uniform"),
        ("maxce", "uniform"),
        ("maxce", "adversarial"),
        ("minent", "uniform"),
    ]);
    let p = partitions(&c, &[], "c.toml").unwrap();
    let names: Vec<&str> = p.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["candidates", "strategy", "prior"]);
    let s = |name: &str, m: &[usize]| (name.to_string(), m.to_vec());
    assert_eq!(
        shape(&p[1]),
        [s("random", &[0]), s("maxce", &[1, 2]), s("minent", &[3])]
    );
    // random reads no prior: it is its own family.
    assert_eq!(
        shape(&p[2]),
        [
            s("random", &[0]),
            s("uniform", &[1, 3]),
            s("adversarial", &[2])
        ]
    );
    // One prior only, one candidate per strategy: both partitions are left out.
    let p = partitions(
        &candidates(&[("maxce", "uniform"), ("minent", "uniform")]),
        &[],
        "c",
    )
    .unwrap();
    assert_eq!(p.len(), 1);
}

#[test]
fn user_families_match_patterns_and_refuse_overlaps() {
    let c = candidates(&[
        ("random", "uniform"),
        ("maxce", "uniform"),
        ("maxce2", "uniform"),
        ("minent", "uniform"),
    ]);
    let entry = |name: &str, members: &[&str], partition: Option<&str>| FamilyEntry {
        name: name.into(),
        members: members.iter().map(|m| m.to_string()).collect(),
        partition: partition.map(str::to_string),
    };
    let user = [
        entry("cross-entropy", &["maxce*"], None),
        entry("entropy", &["minent/uniform"], None),
        entry("belief", &["m*"], Some("reads belief")),
        entry("no belief", &["random"], Some("reads belief")),
    ];
    let p = partitions(&c, &user, "c.toml").unwrap();
    let fam = p.iter().find(|p| p.name == "families").unwrap();
    assert_eq!(fam.families[0].members, [1, 2]);
    assert_eq!(fam.families[1].members, [3]);
    let belief = p.iter().find(|p| p.name == "reads belief").unwrap();
    assert_eq!(belief.families[0].members, [1, 2, 3]);

    let err = |user: &[FamilyEntry]| partitions(&c, user, "c.toml").unwrap_err().0;
    let e = err(&[
        entry("a", &["maxce*"], None),
        entry("b", &["maxce2*"], None),
    ]);
    assert!(
        e.contains("c.toml: families[1]: maxce2/uniform in family \"a\""),
        "{e}"
    );
    let e = err(&[
        entry("a", &["nothing*"], None),
        entry("b", &["random"], None),
    ]);
    assert!(
        e.contains("families[0]: members: \"nothing*\" matches no candidate"),
        "{e}"
    );
    let e = err(&[entry("a", &["random"], None)]);
    assert!(e.contains("partition \"families\" has one family"), "{e}");
    let e = err(&[entry("a", &["random"], Some("prior"))]);
    assert!(e.contains("partition \"prior\" is built in"), "{e}");
    let e = err(&[
        entry("a", &["random", "maxce*", "random"], None),
        entry("b", &["minent/uniform"], None),
    ]);
    assert!(
        e.contains("families[0]: members: \"random\" is listed twice in family \"a\""),
        "{e}"
    );
    let e = err(&[
        entry("a", &["random"], Some(" ")),
        entry("b", &["maxce*"], Some(" ")),
    ]);
    assert!(
        e.contains("families[0]: partition = \" \": give the partition a name"),
        "{e}"
    );
    // Past the limit of tables, refused before any pattern is matched.
    let many: Vec<FamilyEntry> = (0..=families::MAX_FAMILY_TABLES)
        .map(|i| entry("a", &["random"], Some(&format!("p{i}"))))
        .collect();
    let e = err(&many);
    assert!(
        e.contains("c.toml: families: 1001 [[families]] tables are more than the 1000"),
        "{e}"
    );
}

#[test]
fn a_family_is_compared_on_the_mean_of_its_members_evidence() {
    // Two families {0, 1} and {2}: a subject's family evidence is ln((e^ℓ₀ + e^ℓ₁)/2) and ℓ₂,
    // so the family comparison is rfx on that table.
    let table: [f64; 9] = [-1.0, -3.0, -2.0, -5.0, -4.0, -4.5, 0.0, -0.2, -6.0];
    let family_table: Vec<f64> = table
        .chunks(3)
        .flat_map(|r| [((r[0].exp() + r[1].exp()) / 2.0).ln(), r[2]])
        .collect();
    let names: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let rows = fit_rows(&names, &table);
    let partition = Partition {
        name: "families".into(),
        families: vec![
            families::Family {
                name: "ab".into(),
                members: vec![0, 1],
            },
            families::Family {
                name: "c".into(),
                members: vec![2],
            },
        ],
    };
    let out = compare(&rows, &names, &[partition], Evidence::Bic);
    let expected = rfx(&family_table, &[1.0, 1.0]);
    assert_eq!(out.len(), 2);
    assert_eq!(out[0].members, "a;b");
    assert_eq!(out[0].subjects, 3);
    assert!((out[0].alpha - expected.alpha[0]).abs() < 1e-12);
    assert!((out[1].protected_exceedance - expected.protected_exceedance[1]).abs() < 1e-12);
    assert_eq!(out[0].bor, out[1].bor);
}

/// Per-subject rows of a random candidate (k = 0, so −BIC/2 = ln L) with the given log
/// likelihoods, subjects × candidates.
fn fit_rows(names: &[String], table: &[f64]) -> Vec<FitRow> {
    let mut rows = Vec::new();
    for (n, row) in table.chunks(names.len()).enumerate() {
        for (name, &l) in names.iter().zip(row) {
            let mut candidate = Candidate::new("random", "uniform", 1).unwrap();
            candidate.name = name.clone();
            rows.push(FitRow {
                scope: "subject",
                subject: format!("s{n}"),
                candidate,
                fit: crate::fit::ParamFit {
                    log_likelihood: l,
                    k: 0,
                    n: 10,
                    beta: None,
                    se_beta: None,
                    ln_beta: None,
                    epsilon: None,
                    se_epsilon: None,
                    degenerate: None,
                    log_likelihood_random: l,
                    informative: None,
                    ln_beta_profile: None,
                    logit_epsilon_profile: None,
                },
                akaike_weight: 0.0,
                schwarz_weight: 0.0,
                rank: 1,
            });
        }
    }
    rows
}

#[test]
fn bic_and_aic_evidence_penalise_parameters() {
    // One subject, n = 10 choices: −BIC/2 = ln L − (k/2) ln 10, −AIC/2 = ln L − k.
    let names = vec!["a".to_string()];
    let mut rows = fit_rows(&names, &[-5.0]);
    rows[0].fit.k = 2;
    assert!((Evidence::Bic.of(&rows[0]) - (-5.0 - 10f64.ln())).abs() < 1e-12);
    assert!((Evidence::Aic.of(&rows[0]) - (-7.0)).abs() < 1e-12);
}
