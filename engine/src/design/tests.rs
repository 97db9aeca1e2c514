//! Design studies end to end on small files: reproducible whatever the threads and shards,
//! generators that cannot be told apart carry no information, and mistakes in a file are named.

use std::path::Path;

use super::*;
use crate::config::Config;
use crate::script::ScriptHost;
use lockbox_results::manifest::Shard;

/// A small study on serial-4 and two generated chains (3 joints, one 2-to-1 joint each).
fn study(generators: &str, extra: &str) -> Result<Study, DesignError> {
    let text = format!(
        r#"
seed = 5
beta = 4.0
epsilon = 0.1
actions = 8
subjects = 2
search_subjects = 3
validate_top = 1
curve = [4]
layouts = ["lockboxes/serial-4.toml"]
{extra}

[[generators]]
{generators}

[[boxes]]
family = "chain"
joints = 3
two_to_one = 1
count = 2
seed = 9
"#
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    Study::parse(&text, "test.toml", Some(&root), &ScriptHost::default())
}

fn quiet() -> impl Fn(&str, usize, usize) + Sync {
    |_: &str, _: usize, _: usize| {}
}

#[test]
fn the_search_is_the_same_on_one_thread_or_two_and_in_shards() {
    let s = study(r#"strategies = ["random", "expert", "maxce"]"#, "").unwrap();
    assert_eq!(s.designs.len(), 3);
    assert_eq!(s.curve, vec![4, 8]);
    let progress = quiet();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| search(&s, None, &progress)).unwrap();
    let two = pool(2).install(|| search(&s, None, &progress)).unwrap();
    assert_eq!(one, two);
    // Shards 0/2 and 1/2 hold designs 0, 2 and 1: together, the whole search.
    let a = search(&s, Some(Shard { index: 0, count: 2 }), &progress).unwrap();
    let b = search(&s, Some(Shard { index: 1, count: 2 }), &progress).unwrap();
    assert_eq!(vec![a[0].clone(), b[0].clone(), a[1].clone()], one);
    // The search's rows read back exactly from search.csv.
    let text = output::search_csv(&one);
    assert_eq!(output::read_search(&text, "search.csv").unwrap(), one);
    // Every estimate lies in its interval, and the information within [0, log₂ 3].
    for r in &one {
        let d = &r.score;
        assert_eq!(d.subjects, 9);
        for e in [d.map_recovery, d.posterior, d.information] {
            assert!(e.lo <= e.value && e.value <= e.hi, "{r:?}");
        }
        assert!(d.posterior.value > 0.0 && d.posterior.value <= 1.0);
        assert!(d.information.value <= 3f64.log2() + 1e-12);
    }
}

#[test]
fn identical_generators_carry_no_information_and_random_against_expert_a_lot() {
    // maxce and the script maxce.rhai give the same likelihood (to 1e-12, fit's tests): the
    // posterior of the truth is ½ on every subject, the information 0.
    let s = study(
        r#"strategies = ["maxce", "strategies/maxce.rhai"]"#,
        "validate_top = 0",
    );
    // validate_top given twice is a TOML error naming the key.
    let err = s.err().expect("a key given twice").0;
    assert!(err.contains("validate_top"), "{err}");
    let s = study(r#"strategies = ["maxce", "strategies/maxce.rhai"]"#, "").unwrap();
    let rows = search(&s, None, &quiet()).unwrap();
    for r in &rows {
        assert!(r.score.information.value.abs() < 1e-9, "{r:?}");
        assert!((r.score.posterior.value - 0.5).abs() < 1e-9, "{r:?}");
    }
    // Random and expert: expert's choice sets are a fraction of the joints, so 8 actions name
    // the generator nearly always.
    let s = study(r#"strategies = ["random", "expert"]"#, "").unwrap();
    let rows = search(&s, None, &quiet()).unwrap();
    for r in &rows {
        assert!(r.score.information.value > 0.5, "{r:?}");
    }
}

#[test]
fn the_validation_fits_fresh_subjects_and_counts_every_one() {
    let s = study(r#"strategies = ["random", "expert"]"#, "").unwrap();
    let rows = search(&s, None, &quiet()).unwrap();
    let order = ranking(&rows);
    let v = validate(&s, &order, &quiet()).unwrap();
    // The best design and the layout file's (serial-4), each at 4 and 8 actions.
    let best = order[0];
    let file = 0;
    assert_eq!(v.curves[0], best);
    assert!(v.designs.contains(&file) && v.curves.contains(&file));
    for p in &v.points {
        let total: usize = p.counts.iter().flatten().sum();
        assert_eq!((total, p.subjects), (4, 4));
        assert_eq!(p.correct, p.counts[0][0] + p.counts[1][1]);
        assert!(p.recovery.lo <= p.recovery.value && p.recovery.value <= p.recovery.hi);
    }
    // Ranked by information, best first.
    for w in order.windows(2) {
        assert!(rows[w[0]].score.information.value >= rows[w[1]].score.information.value);
    }
}

#[test]
fn starts_give_designs_of_their_own_and_mistakes_are_named() {
    let s = study(
        r#"strategies = ["random", "expert"]"#,
        r#"starts = ["initial", "c1000"]"#,
    );
    // c1000 fits serial-4 but not the 3-joint boxes.
    let err = s.err().expect("a start of the wrong size").0;
    assert!(err.contains("starts: c1000 gives 4 joints"), "{err}");
    let text = r#"
seed = 1
beta = 4.0
epsilon = 0.1
actions = 5
subjects = 1
search_subjects = 1
layouts = ["lockboxes/serial-4.toml"]
starts = ["initial", "c1000"]
[[generators]]
strategies = ["random", "expert"]
"#;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let s = Study::parse(text, "t.toml", Some(&root), &ScriptHost::default()).unwrap();
    let names: Vec<&str> = s.designs.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["serial-4", "serial-4@c1000"]);
    assert_eq!(s.designs[0].layout.initial_config(), Config::CLOSED);
    assert_eq!(
        s.designs[1].layout.initial_config(),
        Config::from_open([true, false, false, false])
    );
    let bad = |from: &str, to: &str| {
        let t = text.replace(from, to);
        Study::parse(&t, "t.toml", Some(&root), &ScriptHost::default())
            .err()
            .expect("an error")
            .0
    };
    let e = bad("search_subjects = 1", "search_subjects = 0");
    assert!(
        e.starts_with("t.toml: ") && e.contains("search_subjects"),
        "{e}"
    );
    let e = bad(
        "[[generators]]",
        "[[boxes]]\nfamily = \"ring\"\njoints = 4\ncount = 1\nseed = 1\n[[generators]]",
    );
    assert!(e.contains("boxes[0]: family = \"ring\""), "{e}");
    let e = bad("[[generators]]", "[[boxes]]\nfamily = \"tree\"\njoints = 4\ntwo_to_one = 4\ncount = 1\nseed = 1\n[[generators]]");
    assert!(e.contains("two_to_one = 4"), "{e}");
    let e = bad(
        "strategies = [\"random\", \"expert\"]",
        "strategies = [\"random\"]",
    );
    assert!(e.contains("at least two"), "{e}");
    let e = bad("actions = 5", "actions = 5\nactoins = 3");
    assert!(e.contains("actoins"), "{e}");
}
