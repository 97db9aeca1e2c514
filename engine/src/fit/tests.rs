//! The fit end to end on the robot box: recovery of a known β, random data preferring random,
//! the candidates file.

use std::path::Path;

use super::likelihood::log_likelihood;
use super::*;
use crate::fit::simulate::simulate;
use crate::recorded::RecordedTrial;
use crate::script::{ScriptHost, ScriptLimits};
use crate::test_support::robot_layout;

#[test]
fn a_known_beta_is_recovered_within_two_standard_errors_in_most_seeds() {
    let layout = robot_layout();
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
    let layout = robot_layout();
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
    let layout = robot_layout();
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

#[test]
fn candidates_files_are_sized_and_ranged_before_any_work() {
    for k in [0, 4, 9] {
        let text = format!("[[candidates]]\nstrategies = [\"maxce\"]\nparents = [1, {k}]\n");
        let e = candidates_file::parse(&text, "c.toml").unwrap_err().0;
        assert!(
            e.contains("c.toml: candidates[0]: parents: ")
                && e.contains(&format!("{k} is not a parent-set size")),
            "{e}"
        );
    }
    // 10 × 10 × 10 × 10 × 10 × 10 parameter points of one script: a million candidates.
    let values = "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]";
    let text = format!(
        "[[candidates]]\nstrategies = [\"strategies/maxce.rhai\"]\n[candidates.params]\n\
         a = {values}\nb = {values}\nc = {values}\nd = {values}\ne = {values}\nf = {values}\n"
    );
    let e = candidates_file::parse(&text, "c.toml").unwrap_err().0;
    assert!(
        e.contains("the grid holds 1000000 candidates") && e.contains("more than the 1000"),
        "{e}"
    );
}

fn strategies_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../strategies")
}

#[test]
fn a_known_beta_is_within_one_standard_error_in_most_seeds() {
    // On the scale it is fitted on, ln β̂ ± se(ln β) is an approximate 68 % interval: it should
    // hold in about 14 of 20 seeds; "most" is more than half.
    let layout = robot_layout();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let beta: f64 = 4.0;
    let within = (100..120)
        .filter(|&seed| {
            let data = simulate(&maxce, &layout, beta, 0.1, 10, 1, 30, seed).unwrap();
            let rows = fit_data(std::slice::from_ref(&maxce), &layout, &data, false).unwrap();
            let (u, se) = rows[0].fit.ln_beta.unwrap();
            se.is_some_and(|se| (u - beta.ln()).abs() <= se)
        })
        .count();
    eprintln!("ln β within 1 SE in {within} of 20 seeds");
    assert!(within > 10, "ln β within 1 SE in only {within} of 20 seeds");
}

#[test]
fn the_maxce_script_gives_the_native_maxce_likelihood() {
    let layout = robot_layout();
    let native = Candidate::new("maxce", "adversarial", 1).unwrap();
    let path = strategies_dir().join("maxce.rhai");
    let script = Candidate::new(path.to_str().unwrap(), "adversarial", 1).unwrap();
    assert_eq!(
        script.kind,
        Kind::Script {
            untried: crate::strategy::UntriedScores::InfiniteWhenUninformative
        }
    );
    assert_eq!(script.name, "maxce.rhai/adversarial");
    let data = simulate(&native, &layout, 4.0, 0.1, 4, 1, 30, 5).unwrap();
    let both = [native, script];
    let choices = all_choices(&both, &layout, &data).unwrap();
    let ll = |c: usize, beta: f64, logit: f64| {
        let flat: Vec<Choice> = choices[c].iter().flatten().cloned().collect();
        log_likelihood(&flat, beta, logit)
    };
    for (beta, logit) in [(0.5, -2.0), (4.0, -2.2), (30.0, 1.0)] {
        assert!((ll(0, beta, logit) - ll(1, beta, logit)).abs() < 1e-12);
    }
    let rows = fit_data(&both, &layout, &data, false).unwrap();
    assert!((rows[0].fit.log_likelihood - rows[1].fit.log_likelihood).abs() < 1e-12);
    assert_eq!(rows[0].fit.beta, rows[1].fit.beta);
    // Equal AIC: a tie, one rank, the script first by name ('.' sorts before '/').
    assert_eq!((rows[0].rank, rows[1].rank), (1, 1));
    let order: Vec<&str> = ranked(&rows.iter().collect::<Vec<_>>())
        .iter()
        .map(|r| r.candidate.name.as_str())
        .collect();
    assert_eq!(order, ["maxce.rhai/adversarial", "maxce/adversarial"]);
}

#[test]
fn constant_scores_fit_beta_near_zero_and_like_random() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flat.rhai");
    std::fs::write(
        &path,
        "fn untried_first() { false }\nfn score(ctx, j) { 1.5 }\n",
    )
    .unwrap();
    let layout = robot_layout();
    let flat = Candidate::new(path.to_str().unwrap(), "uniform", 1).unwrap();
    let random = Candidate::new("random", "uniform", 1).unwrap();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&maxce, &layout, 4.0, 0.1, 3, 1, 30, 9).unwrap();
    let rows = fit_data(&[random, flat], &layout, &data, false).unwrap();
    let (r, f) = (&rows[0].fit, &rows[1].fit);
    assert!((f.log_likelihood - r.log_likelihood).abs() < 1e-9);
    assert!((r.log_likelihood + 90.0 * 5f64.ln()).abs() < 1e-9);
    // The likelihood is flat in β: β → 0 (the edge of its range), no standard errors, and
    // the fit says why.
    assert!(f.beta.unwrap() < 1e-3, "β = {:?}", f.beta);
    assert!(f.degenerate.is_some() && f.se_beta.is_none());
    // … naming β and its edge, not a coordinate; no choice informs β, and β's profile
    // interval is the whole range, open at both ends.
    let why = f.degenerate.as_deref().unwrap();
    assert!(why.starts_with("β at its lower edge (β ≈ e⁻⁸)"), "{why}");
    assert_eq!(f.informative, Some(0));
    let p = f.ln_beta_profile.unwrap();
    assert!(p.open_low && p.open_high, "{p:?}");
    let flags = f.flags().join("; ");
    assert!(
        flags.contains("β's profile interval open at its lower edge"),
        "{flags}"
    );
    assert!(
        flags.contains("0 informative choices (fewer than 10)"),
        "{flags}"
    );
    // Random has no parameter to test, the flat candidate's likelihood ratio is 0: p = 1.
    assert_eq!(r.p_random(), None);
    assert!((f.p_random().unwrap() - 1.0).abs() < 1e-6);
}

#[test]
fn select_scripts_and_bad_grids_are_refused_naming_file_and_table() {
    let random = strategies_dir().join("random.rhai");
    let text = format!(
        "[[candidates]]\nstrategies = [{:?}]\n",
        random.to_str().unwrap()
    );
    let e = candidates_file::parse(&text, "c.toml").unwrap_err().0;
    assert!(
        e.starts_with("c.toml: candidates[0]:") && e.contains("fn select"),
        "{e}"
    );
    let e = candidates_file::parse(
        "[[candidates]]\nstrategies = [\"maxce\"]\nparams = { k = [1, 2] }\n",
        "c.toml",
    )
    .unwrap_err()
    .0;
    assert!(
        e.starts_with("c.toml: candidates[0]:") && e.contains("takes no params"),
        "{e}"
    );
    let e = candidates_file::parse(
        "[[candidates]]\nstrategies = [\"maxce\"]\nalpha = [0.5, -1]\n",
        "c.toml",
    )
    .unwrap_err()
    .0;
    assert!(
        e.starts_with("c.toml: candidates[0]: alpha and beta"),
        "{e}"
    );
    let e = candidates_file::parse(
        "[[candidates]]\nstrategies = [\"maxce\"]\nmodel = \"studdy\"\n",
        "c.toml",
    )
    .unwrap_err()
    .0;
    assert!(
        e.starts_with("c.toml: candidates[0]: unknown belief model"),
        "{e}"
    );
}

#[test]
fn a_grid_crosses_script_parameters_and_belief_settings_with_readable_names() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("scaled.rhai"),
        "fn params() { #{ k: 1 } }\nfn score(ctx, j) { ctx.params.k * ctx.belief.expected_kl(j) }\n",
    )
    .unwrap();
    let text = "[[candidates]]\nstrategies = [\"scaled.rhai\"]\nparams = { k = [1, 2] }\n\
                [[candidates]]\nstrategies = [\"random\", \"expert\", \"maxce\"]\n\
                alpha = [0.1, 0.5]\nmodel = [\"exact\", \"study\"]\n";
    let c = candidates_file::parse_in(text, "c.toml", Some(dir.path()), &ScriptHost::default())
        .unwrap();
    let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "scaled.rhai(k=1)/uniform",
            "scaled.rhai(k=2)/uniform",
            "random",
            "expert",
            "expert/study",
            "maxce/uniform",
            "maxce/uniform/study",
            "maxce/uniform/Beta(0.5,0.5)",
            "maxce/uniform/Beta(0.5,0.5)/study",
        ]
    );
    // Scaling every score by k is the same model with β/k: the same maximum likelihood.
    let layout = robot_layout();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&maxce, &layout, 4.0, 0.1, 4, 1, 30, 21).unwrap();
    let rows = fit_data(&c[..2], &layout, &data, false).unwrap();
    let (a, b) = (&rows[0].fit, &rows[1].fit);
    assert!((a.log_likelihood - b.log_likelihood).abs() < 1e-6);
    assert!((a.beta.unwrap() / b.beta.unwrap() - 2.0).abs() < 1e-2);
    // Study-model candidates replay and fit (the untried joints of maxce/study score +∞).
    let rows = fit_data(&c[3..], &layout, &data, false).unwrap();
    assert!(rows.iter().all(|r| r.fit.log_likelihood.is_finite()));
}

#[test]
fn the_output_files_agree_with_the_fits() {
    let layout = robot_layout();
    let cands = vec![
        Candidate::new("random", "uniform", 1).unwrap(),
        Candidate::new("expert", "uniform", 1).unwrap(),
        Candidate::new("maxce", "uniform", 1).unwrap(),
    ];
    let data = simulate(&cands[2], &layout, 4.0, 0.1, 3, 2, 10, 4).unwrap();
    let fitted = fit_all(&cands, &layout, &data, true).unwrap();
    let choices = output::choices_csv(&cands, &fitted, &data, &layout);
    let mut reader = csv::Reader::from_reader(choices.as_bytes());
    assert_eq!(
        reader.headers().unwrap(),
        lockbox_results::fit_rows::ChoiceRow::COLUMNS
    );
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(records.len(), data.n_choices() * cands.len());
    // Steps count from 1 within each trial; joints are named as in the layout.
    assert_eq!(&records[0][2], "1");
    assert_eq!(&records[3 * 9][2], "10");
    assert_eq!(&records[3 * 10][2], "1");
    assert!(layout.joint_index(&records[0][3]).is_some());
    // The log of each candidate's probabilities sums to its pooled log-likelihood.
    for (c, cand) in cands.iter().enumerate() {
        let sum: f64 = records
            .iter()
            .filter(|r| &r[4] == cand.name.as_str())
            .map(|r| r[5].parse::<f64>().unwrap().ln())
            .sum();
        assert!(
            (sum - fitted.rows[c].fit.log_likelihood).abs() < 1e-6,
            "{}",
            cand.name
        );
    }
    let subjects = output::subjects_csv(&fitted.rows);
    let lines: Vec<&str> = subjects.lines().collect();
    assert_eq!(lines.len(), 1 + 3);
    assert!(lines[1].starts_with("s0,20,"));
    let fits = to_csv(&fitted.rows);
    let mut reader = csv::Reader::from_reader(fits.as_bytes());
    assert_eq!(reader.headers().unwrap(), FITS_COLUMNS);
    let best: Vec<String> = reader
        .records()
        .map(|r| r.unwrap()[23].to_owned())
        .collect();
    assert!(best.iter().all(|b| b == "true" || b == "false"), "{best:?}");
    let best = best.iter().filter(|b| *b == "true").count();
    assert_eq!(
        best, 4,
        "one best row in the pooled block and in each subject's"
    );
}

fn tiny_recovery(subjects: usize) -> recover::Recovery {
    let text = format!(
        "layouts = [\"robot.toml\"]\nbeta = 4.0\nepsilon = 0.05\nsubjects = {subjects}\n\
         steps = 30\nseed = 2\n[[generators]]\nstrategies = [\"random\", \"expert\"]\n"
    );
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../lockboxes");
    recover::Recovery::parse(&text, "r.toml", Some(&base), &ScriptHost::default()).unwrap()
}

#[test]
fn a_tiny_recovery_assigns_most_subjects_to_their_generator() {
    let study = tiny_recovery(6);
    let outcomes = recover::run(&study, &|_, _| {}).unwrap();
    assert_eq!(outcomes.len(), 12);
    let cells = recover::confusion(&study, &outcomes);
    // Every generator × candidate pair, zeros included, fractions summing to 1 per generator.
    assert_eq!(cells.len(), 4);
    for g in ["random", "expert"] {
        let total: f64 = cells
            .iter()
            .filter(|c| c.generator == g)
            .map(|c| c.fraction)
            .sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
    let right = recover::correct_per_layout(&study, &outcomes);
    assert_eq!(right[0].0, "robot");
    assert!(right[0].1 >= 10, "only {} of 12 assigned right", right[0].1);
    // The expert's own fit recovers a small ε; random has no parameters to report.
    let csv = recover::recovery_csv(&outcomes);
    let expert_row = csv
        .lines()
        .find(|l| l.starts_with("robot,expert,0,"))
        .unwrap();
    assert!(expert_row.contains(",,0.05,"), "{expert_row}");
    let random_row = csv
        .lines()
        .find(|l| l.starts_with("robot,random,0,"))
        .unwrap();
    assert!(random_row.ends_with(",,,,,"), "{random_row}");
}

#[test]
fn a_recovery_is_the_same_on_one_thread_and_on_two() {
    let study = tiny_recovery(3);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let outcomes = recover::run(&study, &|_, _| {}).unwrap();
            let cells = recover::confusion(&study, &outcomes);
            (
                recover::recovery_csv(&outcomes),
                recover::confusion_csv(&cells),
            )
        })
    };
    assert_eq!(on(1), on(2));
}

/// `candidate`'s strategy playing `layout` for `steps` actions from `seed`, each outcome the
/// truth's most likely one ([`crate::test_support::play`]), as a recorded trial, and the joints
/// it chose.
fn played(
    candidate: &Candidate,
    layout: &Layout,
    seed: u64,
    steps: usize,
) -> (RecordedTrial, Vec<usize>) {
    let description = layout.box_description();
    let truth = layout.truth();
    let mut prior = candidate.load_prior().unwrap();
    let belief = candidate::initial_belief(candidate, &description, prior.as_mut()).unwrap();
    let spec = match &candidate.script {
        Some(path) => path.display().to_string(),
        None => candidate.strategy.clone(),
    };
    let limits = ScriptLimits::default();
    let mut strategy =
        crate::resolve::policy_with(&spec, &candidate.params, None, &ScriptHost::new(limits))
            .unwrap()
            .strategy;
    let played =
        crate::test_support::play(strategy.as_mut(), &truth, &description, belief, seed, steps);
    let chosen: Vec<(usize, bool)> = played.iter().map(|p| (p.0, p.2)).collect();
    let trial = RecordedTrial::from_choices("s", "t", truth.initial().clone(), &chosen);
    (trial, chosen.iter().map(|c| c.0).collect())
}

#[test]
fn at_infinite_beta_the_fit_puts_its_mass_on_the_strategys_choice_at_every_step() {
    // Native and score-script policies under the presets and the decision rule's switches, one
    // and two lockers: the strategy's joint is in the fit's β → ∞ set at every step, and so its
    // likelihood at a large β and no lapse stays finite.
    let layout = robot_layout();
    let maxce = strategies_dir().join("maxce.rhai").display().to_string();
    let minent = strategies_dir().join("minent.rhai").display().to_string();
    let models: [(&str, &[&str]); 5] = [
        ("exact", &[]),
        ("study", &[]),
        ("exact", &["untried=infinite"]),
        ("exact", &["ties=exact"]),
        ("study", &["ties=exact"]),
    ];
    let mut steps_checked = 0;
    for (preset, set) in models {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let model = crate::belief::BeliefModel::parse(preset, &set).unwrap();
        let parents: &[usize] = if set.is_empty() && preset == "exact" {
            &[1, 2]
        } else {
            &[1]
        };
        for strategy in ["maxce", "minent", "maxce2_full", "expert", &maxce, &minent] {
            for &k in parents {
                let settings = candidate::Settings {
                    parents: k,
                    model: preset.into(),
                    ..candidate::Settings::default()
                };
                let mut c = Candidate::with_settings(strategy, "adversarial", &settings).unwrap();
                c.model = model;
                for seed in [1, 2] {
                    let (trial, chosen) = played(&c, &layout, seed, 20);
                    let mut prior = c.load_prior().unwrap();
                    let policies = candidate::choices(&c, &layout, prior.as_mut(), &trial).unwrap();
                    for (t, choice) in policies.iter().enumerate() {
                        let at = format!(
                            "{} {preset}+{set:?} parents {k} seed {seed} step {t}",
                            c.name
                        );
                        assert_eq!(choice.chosen, chosen[t]);
                        assert!(
                            choice.policy.limit_set().contains(&chosen[t]),
                            "{at}: chose {} outside {:?} ({:?})",
                            chosen[t],
                            choice.policy.limit_set(),
                            choice.policy
                        );
                        steps_checked += 1;
                    }
                    let flat = policies;
                    assert!(log_likelihood(&flat, 1e9, -40.0).is_finite(), "{}", c.name);
                }
            }
        }
    }
    assert_eq!(steps_checked, (6 * 2 + 4 * 6) * 2 * 20);
}

/// The candidates' scripts run within the fit's script limits: a score script of about 400
/// operations a call (a 100-pass loop, four operations a pass) fits under the default limits and
/// is stopped, with the setting named, under `max_operations = 100`.
#[test]
fn the_fit_runs_its_scripts_within_the_limits_it_is_given() {
    let layout = robot_layout();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("busy.rhai"),
        "fn score(ctx, j) { let s = 0.0; for i in 0..100 { s += 0.0; } \
         s + ctx.belief.expected_kl(j) }\n",
    )
    .unwrap();
    let text = "[[candidates]]\nstrategies = [\"busy.rhai\"]\n";
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&maxce, &layout, 4.0, 0.1, 2, 1, 10, 5).unwrap();
    let fit = |limits: ScriptLimits| {
        let cands =
            candidates_file::parse_in(text, "c.toml", Some(dir.path()), &ScriptHost::new(limits))
                .unwrap();
        assert_eq!(*cands[0].scripts.limits(), limits);
        fit_data(&cands, &layout, &data, false)
    };
    assert!(fit(ScriptLimits::default()).is_ok());
    let tight = ScriptLimits {
        max_operations: 100,
        ..ScriptLimits::default()
    };
    let err = fit(tight).unwrap_err().to_string();
    assert!(err.contains("max_operations"), "{err}");
}

mod verdicts;

#[test]
fn newtons_optimum_is_nelder_meads_on_the_shipped_recipe() {
    // The recipe of data/synthetic/robot-maxce-uniform.csv (10 maxce subjects, β = 4, ε = 0.1,
    // seed 1), pooled and per subject: Newton's maximum is never below Nelder–Mead's from the
    // round's six starts, and where the two reach the same maximum they agree on it.
    use super::optimize::maximise;
    let layout = robot_layout();
    let generator = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&generator, &layout, 4.0, 0.1, 10, 1, 30, 1).unwrap();
    let candidates = vec![
        generator.clone(),
        Candidate::new("minent", "adversarial", 1).unwrap(),
        Candidate::new("expert", "uniform", 1).unwrap(),
    ];
    let all = all_choices(&candidates, &layout, &data).unwrap();
    let mut scopes: Vec<Option<String>> = vec![None];
    scopes.extend(data.subjects().into_iter().map(Some));
    let mut same = 0;
    for (candidate, trials) in candidates.iter().zip(&all) {
        for scope in &scopes {
            let choices: Vec<Choice> = trials
                .iter()
                .zip(&data.trials)
                .filter(|(_, t)| scope.as_ref().is_none_or(|s| t.subject == *s))
                .flat_map(|(c, _)| c.iter().cloned())
                .collect();
            let fit = fit_choices(candidate.kind, &choices, false);
            let (nm_x, nm_value) = if matches!(candidate.kind, Kind::Expert) {
                let f = |x: &[f64]| log_likelihood(&choices, 1.0, x[0]);
                let o = maximise(&f, &[EPSILON], &[vec![-3.0], vec![0.0]]);
                (vec![o.x[0]], o.value)
            } else {
                let f = |x: &[f64]| log_likelihood(&choices, x[0].exp(), x[1]);
                let starts: Vec<Vec<f64>> = [-2.0, 0.0, 2.0]
                    .iter()
                    .flat_map(|&u| [vec![u, -3.0], vec![u, 0.0]])
                    .collect();
                let o = maximise(&f, &[BETA, EPSILON], &starts);
                (o.x.clone(), o.value)
            };
            let name = format!("{} on {scope:?}", candidate.name);
            assert!(
                fit.log_likelihood >= nm_value - 1e-9,
                "{name}: {} < {nm_value}",
                fit.log_likelihood
            );
            if (fit.log_likelihood - nm_value).abs() < 1e-6 {
                same += 1;
                let (beta, logit) = fitted_point(&fit);
                let x = if matches!(candidate.kind, Kind::Expert) {
                    vec![logit]
                } else {
                    vec![beta.ln(), logit]
                };
                for (a, b) in x.iter().zip(&nm_x) {
                    assert!((a - b).abs() < 1e-2, "{name}: {x:?} vs {nm_x:?}");
                }
            }
        }
    }
    assert!(
        same >= 25,
        "only {same} of 33 fits reach Nelder–Mead's maximum"
    );
}

#[test]
fn the_fits_own_choices_give_the_per_choice_bits() {
    // Every fittable native strategy (random, expert, minent, maxce, maxce2, maxce2_full), one
    // and two lockers, and the study's model (whose
    // maxce scores untried joints +∞), on synthetic maxce subjects of the robot box.
    use crate::fit::candidate::Settings;
    use crate::fit::likelihood::Policy;
    let layout = crate::test_support::robot_layout();
    let generator = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&generator, &layout, 4.0, 0.1, 3, 1, 30, 5).unwrap();
    let mut candidates = Vec::new();
    let fittable = crate::strategy::catalogue::NATIVE
        .iter()
        .filter(|s| Kind::named(s.name).is_some());
    for name in fittable.map(|s| s.name) {
        for parents in [1, 2] {
            candidates.push(Candidate::new(name, "adversarial", parents).unwrap());
        }
    }
    let study = Settings {
        model: "study".into(),
        ..Settings::default()
    };
    candidates.push(Candidate::with_settings("maxce", "uniform", &study).unwrap());
    let all = all_choices(&candidates, &layout, &data).unwrap();
    let mut infinite = 0;
    for (candidate, trials) in candidates.iter().zip(&all) {
        let choices: Vec<Choice> = trials.iter().flatten().cloned().collect();
        assert_eq!(choices.len(), 90);
        infinite += choices
            .iter()
            .filter(|c| matches!(&c.policy, Policy::Scores(s) if s.contains(&f64::INFINITY)))
            .count();
        for (beta, logit) in [
            (0.0, 0.0),
            (1.0, -3.0),
            (3.7, -2.2),
            (403.0, 12.0),
            (3e-4, -12.0),
        ] {
            let table = ChoiceTable::new(&choices).log_likelihood(beta, logit);
            let direct = log_likelihood(&choices, beta, logit);
            assert_eq!(
                table.to_bits(),
                direct.to_bits(),
                "{} at β = {beta}, logit ε = {logit}",
                candidate.name
            );
        }
    }
    assert!(infinite > 0, "no +∞ scores exercised");
}
