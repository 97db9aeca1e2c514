//! The verdicts of docs/fitting.md, "Verdicts": profile intervals against a likelihood known in
//! closed form and against the coverage they promise, the chance verdict on random data, and
//! the count of informative choices.

use super::super::*;
use crate::fit::likelihood::Policy;
use crate::fit::profile::DROP_95;
use crate::fit::simulate::simulate;
use crate::test_support::robot_layout;

/// Expert choices on a box of `N = 4` joints: `m` inside a one-joint choice set, `k` outside.
fn expert_choices(m: usize, k: usize) -> Vec<Choice> {
    let one = |chosen| Choice {
        n: 4,
        chosen,
        policy: Policy::Set(vec![0]),
    };
    (0..m)
        .map(|_| one(0))
        .chain((0..k).map(|_| one(1)))
        .collect()
}

#[test]
fn the_expert_profile_interval_is_where_its_closed_form_likelihood_drops_by_1_92() {
    // p(inside) = 1 − ε + ε/4 = 1 − cε with c = 3/4, p(outside) = ε/4, so
    // ln L(ε) = m ln(1 − cε) + k ln(ε/4), maximal where k/ε = m c / (1 − cε):
    // ε̂ = k / (c (m + k)) = 6 / (0.75 · 40) = 0.2.
    let (m, k) = (34, 6);
    let c = 0.75;
    let ln_l = |e: f64| m as f64 * (1.0 - c * e).ln() + k as f64 * (e / 4.0).ln();
    let fit = fit_choices(Kind::Expert, &expert_choices(m, k), true);
    let eps = fit.epsilon.unwrap();
    assert!((eps - 0.2).abs() < 1e-5, "ε̂ = {eps}");
    assert!((fit.log_likelihood - ln_l(0.2)).abs() < 1e-9);
    let p = fit.logit_epsilon_profile.unwrap();
    assert!(!p.open_low && !p.open_high, "{p:?}");
    let logistic = |v: f64| 1.0 / (1.0 + (-v).exp());
    let (lo, hi) = (logistic(p.low), logistic(p.high));
    assert!(lo < 0.2 && 0.2 < hi, "[{lo}, {hi}]");
    // At both ends the closed form is 1.92 below its maximum.
    for end in [lo, hi] {
        let drop = ln_l(0.2) - ln_l(end);
        assert!((drop - DROP_95).abs() < 1e-3, "drop {drop} at {end}");
    }
    // This likelihood is skewed (ε is near 0): the Wald interval on logit ε is not the profile's.
    let flags = fit.flags();
    assert!(
        flags.is_empty() || flags[0].contains("disagree"),
        "{flags:?}"
    );
}

#[test]
fn with_many_choices_the_wald_and_profile_intervals_agree() {
    // 3400 inside, 600 outside: ε̂ = 0.2 again, and the log-likelihood is close to quadratic
    // on the logit scale, so the two intervals agree (no flag).
    let fit = fit_choices(Kind::Expert, &expert_choices(3400, 600), true);
    assert!((fit.epsilon.unwrap() - 0.2).abs() < 1e-5);
    assert!(fit.flags().is_empty(), "{:?}", fit.flags());
}

#[test]
fn the_profile_interval_of_beta_covers_the_true_beta_in_most_seeds() {
    // The idea of `a_known_beta_is_within_one_standard_error_in_most_seeds` (the Wald interval
    // on ln β at ±1 se held in 12 of 20 seeds there), for the 95 % profile interval: it should
    // hold in about 19 of 20; at least 16 of 20 is asked, allowing for the small samples.
    let layout = robot_layout();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let beta: f64 = 4.0;
    let covered = (100..120)
        .filter(|&seed| {
            let data = simulate(&maxce, &layout, beta, 0.1, 10, 1, 30, seed).unwrap();
            let rows = fit_data(std::slice::from_ref(&maxce), &layout, &data, false).unwrap();
            let p = rows[0].fit.ln_beta_profile.unwrap();
            p.low <= beta.ln() && beta.ln() <= p.high
        })
        .count();
    eprintln!("the profile interval covered β in {covered} of 20 seeds");
    assert!(covered >= 16, "covered β in only {covered} of 20 seeds");
}

#[test]
fn on_random_choices_no_candidate_beats_chance() {
    // data/synthetic/robot-random.csv: 10 subjects choosing uniformly at random, 30 actions.
    let layout = robot_layout();
    let random = Candidate::new("random", "uniform", 1).unwrap();
    let data = simulate(&random, &layout, 4.0, 0.1, 10, 1, 30, 3).unwrap();
    let candidates = [
        random,
        Candidate::new("expert", "uniform", 1).unwrap(),
        Candidate::new("maxce", "uniform", 1).unwrap(),
        Candidate::new("minent", "adversarial", 1).unwrap(),
    ];
    let rows = fit_data(&candidates, &layout, &data, false).unwrap();
    for r in &rows[1..] {
        let p = r.fit.p_random().unwrap();
        assert!(p >= 0.05, "{} beats chance: p = {p}", r.candidate.name);
        // Every informative count is of the recorded choices.
        assert!(r.fit.informative.is_none_or(|n| n <= r.fit.n));
    }
    let csv: Vec<_> = rows.iter().map(FitRow::to_row).collect();
    let verdict = lockbox_results::fit_rows::chance_verdict(&csv.iter().collect::<Vec<_>>());
    assert!(verdict
        .unwrap()
        .starts_with("no candidate explains these data better than chance (likelihood ratio p = "),);
}

#[test]
fn the_untried_first_steps_are_not_informative() {
    // maxce on the robot box (5 joints) tries every joint first: of each 30-action trial at
    // least the first 5 choices, made while joints were untried, inform nothing about β.
    let layout = robot_layout();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&maxce, &layout, 4.0, 0.1, 4, 1, 30, 2).unwrap();
    let choices = all_choices(std::slice::from_ref(&maxce), &layout, &data).unwrap();
    for trial in &choices[0] {
        assert!(trial[..5].iter().all(|c| !evidence::informative(c)));
        let set_steps = trial
            .iter()
            .filter(|c| matches!(c.policy, Policy::Set(_)))
            .count();
        assert!(evidence::count_informative(trial) <= trial.len() - set_steps);
    }
    let rows = fit_data(std::slice::from_ref(&maxce), &layout, &data, false).unwrap();
    let n = rows[0].fit.informative.unwrap();
    assert!(n <= 4 * 25 && n > 0, "{n}");
}
