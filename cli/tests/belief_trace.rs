//! `--trace-belief`: `beliefs.csv` holds every joint's posterior at every step — each sums to
//! one, `t = 0` is the prior — and it survives sharding and `lockbox merge` byte for byte.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::sync::Arc;

use lockbox::belief::{Belief, BetaPrior, Hypothesis, HypothesisSpace, PriorContext};
use lockbox::experiment::merge::merge;
use lockbox::experiment::results::schema::BeliefRow;
use lockbox::experiment::{run_sweep, RunOptions, Shard, Sweep};
use lockbox::layout::Layout;
use lockbox::resolve;

mod common;
use common::repo;

fn sweep_file(dir: &Path) -> std::path::PathBuf {
    let layouts = ["serial-4.toml", "robot.toml"].map(|l| {
        format!(
            "{:?}",
            repo().join("lockboxes").join(l).display().to_string()
        )
    });
    let text = format!(
        "name = \"beliefs\"\ndescription = \"test\"\nlockboxes = [{}]\npriors = [\"uniform\", \"adversarial\"]\nparents = [1, 2]\nstrategies = [\"random\", \"maxce\", \"oracle\"]\ntrials = 2\nsteps = 8\nseed = 3\n",
        layouts.join(", ")
    );
    let path = dir.join("beliefs.toml");
    fs::write(&path, text).unwrap();
    path
}

fn run(sweep: &Sweep, out: &Path, shard: Option<Shard>) {
    let options = RunOptions {
        out_dir: out.to_path_buf(),
        threads: 2,
        shard,
        trace: false,
        trace_belief: true,
    };
    let summary = run_sweep(sweep, &options, &|_| {}).unwrap();
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
}

fn read_rows(dir: &Path) -> Vec<BeliefRow> {
    csv::Reader::from_path(dir.join("beliefs.csv"))
        .unwrap()
        .deserialize()
        .collect::<Result<_, _>>()
        .unwrap()
}

#[test]
fn beliefs_sum_to_one_and_start_at_the_prior() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = Sweep::load(&sweep_file(tmp.path())).unwrap();
    let out = tmp.path().join("out");
    run(&sweep, &out, None);
    let rows = read_rows(&out);

    // Each (trial, step, joint) sums to one.
    type Key = (String, String, String, usize, usize, usize);
    let mut sums: BTreeMap<Key, f64> = BTreeMap::new();
    for r in &rows {
        let key = (
            r.lockbox.clone(),
            r.prior.clone(),
            r.strategy.clone(),
            r.trial,
            r.step,
            r.joint,
        );
        *sums.entry(key).or_default() += r.probability;
        assert!((0.0..=1.0).contains(&r.probability), "{r:?}");
    }
    // 2 boxes (4 and 5 joints) × 4 priors × 3 strategies × 2 trials × 9 steps, per joint.
    assert_eq!(sums.len(), (4 + 5) * 4 * 3 * 2 * 9);
    for (key, sum) in &sums {
        assert!((sum - 1.0).abs() < 1e-9, "{key:?} sums to {sum}");
    }

    // t = 0 is the prior, computed here from the layout and the prior's definition.
    let layouts: BTreeMap<String, Layout> = ["serial-4.toml", "robot.toml"]
        .iter()
        .map(|f| {
            let l = common::load_layout(f);
            (l.name().to_string(), l)
        })
        .collect();
    let mut checked = 0;
    for (prior_name, parents) in [("uniform", 1), ("adversarial", 1), ("uniform", 2)] {
        let label = match parents {
            1 => prior_name.to_string(),
            k => format!("{prior_name} (parents={k})"),
        };
        for (name, layout) in &layouts {
            let n = layout.n_joints();
            let space = Arc::new(HypothesisSpace::with_parents(n, parents));
            let ctx = PriorContext::new(layout.box_description()).with_parents(parents);
            let mut prior = resolve::prior(prior_name).unwrap();
            let belief =
                Belief::new(space.clone(), BetaPrior::default(), prior.as_mut(), &ctx).unwrap();
            let labels: Vec<String> = space.hypotheses().iter().map(Hypothesis::label).collect();
            for r in rows
                .iter()
                .filter(|r| r.step == 0 && &r.lockbox == name && r.prior == label)
            {
                let h = labels.iter().position(|l| *l == r.hypothesis).unwrap();
                let expected = belief.posterior(r.joint)[h];
                assert!(
                    (r.probability - expected).abs() < 1e-12,
                    "{r:?}: prior {expected}"
                );
                checked += 1;
            }
        }
    }
    // Uniform, 1-to-1: N + 1 hypotheses per joint (4 + 5 joints), 3 strategies × 2 trials.
    assert!(checked > (4 * 5 + 5 * 6) * 6, "{checked}");
    // A uniform prior over the 1-to-1 hypotheses gives each 1/(N+1).
    let uniform: Vec<&BeliefRow> = rows
        .iter()
        .filter(|r| r.step == 0 && r.prior == "uniform" && r.lockbox == "serial-4")
        .collect();
    assert!(uniform.iter().all(|r| (r.probability - 0.2).abs() < 1e-15));
    // Labels: none, single joints j0…, and with parents = 2 pairs such as j1+j3.
    let hyps: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r.hypothesis.as_str()).collect();
    assert!(hyps.contains("none") && hyps.contains("j0") && hyps.contains("j1+j3"));
    // Belief moves: the posterior at the last step differs from the prior somewhere.
    assert!(rows.iter().any(|r| r.step == 8
        && r.prior == "uniform"
        && r.lockbox == "serial-4"
        && (r.probability - 0.2).abs() > 0.01));
}

#[test]
fn shards_merge_into_the_unsharded_beliefs() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = Sweep::load(&sweep_file(tmp.path())).unwrap();
    let whole = tmp.path().join("whole");
    run(&sweep, &whole, None);
    let mut shards = Vec::new();
    for index in 0..3 {
        let dir = tmp.path().join(format!("shard-{index}"));
        run(&sweep, &dir, Some(Shard { index, count: 3 }));
        shards.push(dir);
    }
    let merged = tmp.path().join("merged");
    merge(&shards, &merged).unwrap();
    for file in ["beliefs.csv", "steps.csv", "trials.csv"] {
        let a = fs::read(whole.join(file)).unwrap();
        let b = fs::read(merged.join(file)).unwrap();
        assert!(a == b, "{file} differs after merging shards");
    }
    // Resuming a finished folder changes nothing; a cut-off last line is dropped and redone.
    let before = fs::read(whole.join("beliefs.csv")).unwrap();
    let steps = fs::read_to_string(whole.join("steps.csv")).unwrap();
    let trials = fs::read_to_string(whole.join("trials.csv")).unwrap();
    // Forget the last trial (its trials.csv line) and cut its last belief line in half.
    let cut_trials = &trials[..trials.trim_end().rfind('\n').unwrap() + 1];
    fs::write(whole.join("trials.csv"), cut_trials).unwrap();
    let text = String::from_utf8(before.clone()).unwrap();
    fs::write(whole.join("beliefs.csv"), &text[..text.len() - 5]).unwrap();
    fs::write(whole.join("steps.csv"), steps).unwrap();
    run(&sweep, &whole, None);
    assert!(fs::read(whole.join("beliefs.csv")).unwrap() == before);
}
