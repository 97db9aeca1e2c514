//! Fit benchmarks: `fit_all` of 5 synthetic `maxce/uniform` subjects × 30 actions on the robot
//! lockbox, against the 18 candidates of `benches/fit-candidates.toml` (pooled and per
//! subject: the replay of every candidate's belief, then two Nelder–Mead fits per candidate
//! and subject), and against `maxce/uniform` alone, where the optimiser is nearly all of it.
//!
//! Run with `cargo bench -p lockbox-benches --bench fit`. The speed of the whole command, before
//! and after the fit's likelihood table, is measured with the CLI (docs/fitting.md, "Fitting").

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{criterion_group, criterion_main, Criterion};
use lockbox::fit::simulate::simulate;
use lockbox::fit::{candidates_file, fit_all, Candidate};
use lockbox::layout::Layout;
use lockbox::script::ScriptHost;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn fits(c: &mut Criterion) {
    let layout = Layout::load(&repo().join("lockboxes/robot.toml")).unwrap();
    let maxce = Candidate::new("maxce", "uniform", 1).unwrap();
    let data = simulate(&maxce, &layout, 4.0, 0.1, 5, 1, 30, 1).unwrap();
    let file = repo().join("benches/fit-candidates.toml");
    let candidates = candidates_file::load(&file, &ScriptHost::default()).unwrap();
    assert_eq!(candidates.len(), 18);
    let mut group = c.benchmark_group("fit");
    group.sample_size(20);
    group.bench_function(
        "5 subjects × 30 actions, 18 candidates, per subject",
        |b| b.iter(|| black_box(fit_all(&candidates, &layout, &data, true).unwrap())),
    );
    let alone = std::slice::from_ref(&maxce);
    group.bench_function(
        "5 subjects × 30 actions, maxce/uniform, per subject",
        |b| b.iter(|| black_box(fit_all(alone, &layout, &data, true).unwrap())),
    );
    group.finish();
}

criterion_group!(benches, fits);
criterion_main!(benches);
