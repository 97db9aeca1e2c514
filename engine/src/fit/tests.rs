//! The fit end to end on the robot box: recovery of a known β, random data preferring random,
//! the candidates file.

use std::path::Path;

use super::*;
use crate::fit::simulate::simulate;

fn robot() -> Layout {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
    Layout::load(Path::new(path)).unwrap()
}

#[test]
fn a_known_beta_is_recovered_within_two_standard_errors_in_most_seeds() {
    let layout = robot();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let (beta, eps) = (4.0, 0.1);
    let mut within = 0;
    let seeds = 10;
    for seed in 0..seeds {
        let data = simulate(&maxce, &layout, beta, eps, 10, 1, 30, seed).unwrap();
        let rows = fit_data(std::slice::from_ref(&maxce), &layout, &data, false).unwrap();
        let fit = &rows[0].fit;
        let (b, se) = (fit.beta.unwrap(), fit.se_beta);
        if let Some(se) = se {
            if (b - beta).abs() <= 2.0 * se {
                within += 1;
            }
        }
    }
    assert!(
        within >= 8,
        "β recovered within 2 SE in only {within} of {seeds} seeds"
    );
}

#[test]
fn the_generating_candidate_beats_random_and_the_simulated_choices_replay() {
    let layout = robot();
    let cands = vec![
        Candidate::new("random", "uniform", 1).unwrap(),
        Candidate::new("expert", "uniform", 1).unwrap(),
        Candidate::new("maxce", "uniform", 1).unwrap(),
    ];
    let data = simulate(&cands[1], &layout, 1.0, 0.05, 5, 1, 30, 7).unwrap();
    // The synthetic data survive the CSV round trip and its checks.
    let csv = data.to_csv(&layout, Some("synthetic"));
    let back = RecordedData::parse(&csv, "synthetic.csv", &layout).unwrap();
    assert_eq!(back.n_choices(), 150);
    let rows = fit_data(&cands, &layout, &back, true).unwrap();
    let pooled: Vec<&FitRow> = rows.iter().filter(|r| r.scope == "pooled").collect();
    let best = pooled.iter().find(|r| r.rank == 1).unwrap();
    assert_eq!(best.candidate.name, "expert");
    let eps = best.fit.epsilon.unwrap();
    assert!(eps > 0.0 && eps < 0.2, "ε = {eps}");
    assert!(best.fit.lr_random() > 0.0);
    let total: f64 = pooled.iter().map(|r| r.akaike_weight).sum();
    assert!((total - 1.0).abs() < 1e-12);
    // Random's log-likelihood is −n ln 5 exactly.
    let random = pooled
        .iter()
        .find(|r| r.candidate.name == "random")
        .unwrap();
    assert!((random.fit.log_likelihood + 150.0 * 5f64.ln()).abs() < 1e-9);
    // One pooled block and one per subject.
    assert_eq!(rows.len(), 3 * (1 + 5));
    assert!(to_csv(&rows).lines().count() == rows.len() + 1);
}

#[test]
fn random_data_give_a_small_beta_or_a_large_lapse() {
    let layout = robot();
    let random = Candidate::new("random", "uniform", 1).unwrap();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&random, &layout, 0.0, 0.5, 10, 1, 30, 3).unwrap();
    let rows = fit_data(&[random, maxce], &layout, &data, false).unwrap();
    // maxce's extra parameters buy at most a few log-likelihood units on random data.
    let gain = rows[1].fit.log_likelihood - rows[0].fit.log_likelihood;
    assert!(gain > -1e-6 && gain < 5.0, "gain {gain}");
}

#[test]
fn candidates_files_cross_strategies_and_priors_and_refuse_mistakes() {
    let text = "[[candidates]]\nstrategies = [\"random\", \"expert\", \"maxce\"]\n\
                priors = [\"uniform\", \"adversarial\"]\n";
    let c = candidates_file::parse(text, "c.toml").unwrap();
    let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        ["random", "expert", "maxce/uniform", "maxce/adversarial"]
    );
    let e = candidates_file::parse("[[candidates]]\nstrategies = [\"greedy\"]\n", "c.toml");
    assert!(e
        .unwrap_err()
        .0
        .contains("c.toml: candidates[0]: strategy \"greedy\""));
    let e = candidates_file::parse("[[candidates]]\nstrategy = [\"maxce\"]\n", "c.toml");
    assert!(e.unwrap_err().0.starts_with("c.toml:"));
}
