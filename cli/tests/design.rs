//! `lockbox design` end to end on a tiny design file: the folder it writes, the same bytes on
//! one thread or two and from shards merged, and the mistakes it refuses.

mod common;

use std::path::Path;
use std::process::Command;

use common::repo;

fn lockbox(args: &[&str], threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lockbox"))
        .current_dir(repo())
        .env("RAYON_NUM_THREADS", threads)
        .args(args)
        .output()
        .unwrap()
}

/// A design file of serial-4 and three generated 4-joint trees, three generators.
fn design_file(dir: &Path) -> std::path::PathBuf {
    let file = dir.join("d.toml");
    let serial = repo().join("lockboxes/serial-4.toml");
    std::fs::write(
        &file,
        format!(
            "seed = 3\nbeta = 4.0\nepsilon = 0.1\nactions = 8\nsubjects = 2\n\
             search_subjects = 2\nvalidate_top = 2\ncurve = [4]\nlayouts = [{:?}]\n\
             [[generators]]\nstrategies = [\"random\", \"expert\", \"maxce\"]\n\
             [[boxes]]\nfamily = \"tree\"\njoints = 4\ntwo_to_one = 1\ncount = 3\nseed = 7\n",
            serial.to_str().unwrap()
        ),
    )
    .unwrap();
    file
}

/// Runs the search of the design file `f` as shards 0/2 and 1/2 into `out` on `threads`.
fn search_in_shards(f: &str, out: &Path, threads: &str) {
    for shard in ["0/2", "1/2"] {
        let out = out.to_str().unwrap();
        let ran = lockbox(&["design", f, "--out", out, "--shard", shard], threads);
        let stderr = String::from_utf8_lossy(&ran.stderr);
        assert!(ran.status.success(), "{stderr}");
    }
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn design_writes_its_folder_the_same_on_one_thread_or_two_and_from_shards() {
    let dir = tempfile::tempdir().unwrap();
    let file = design_file(dir.path());
    let f = file.to_str().unwrap();
    let one = dir.path().join("one");
    let ran = lockbox(&["design", f, "--out", one.to_str().unwrap()], "1");
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert!(ran.status.success(), "{stderr}");
    assert!(stderr.contains("held-out recovery"), "{stderr}");
    let designs = read(&one, "designs.csv");
    let lines: Vec<&str> = designs.lines().collect();
    assert!(lines[0].starts_with("rank,design,origin,source,layout,start,joints"));
    // serial-4 and the three trees, ranked 1…4.
    assert_eq!(lines.len(), 1 + 4);
    for (i, line) in lines[1..].iter().enumerate() {
        assert!(line.starts_with(&format!("{},", i + 1)), "{line}");
    }
    assert!(designs.contains(",file,") && designs.contains(",generated,"));
    // The confusion matrices: two top designs and serial-4 (if not among them), 3 × 3 cells
    // each; every generator's row holds its 2 subjects.
    let confusion = read(&one, "confusion.csv");
    let cells = confusion.lines().count() - 1;
    assert!(cells == 2 * 9 || cells == 3 * 9, "{confusion}");
    let curve = read(&one, "curve.csv");
    assert!(curve.starts_with("design,actions,subjects,correct,recovery"));
    assert!(
        curve.contains(",4,6,") && curve.contains(",8,6,"),
        "{curve}"
    );
    assert!(read(&one, "design.html").contains("Recovery against actions"));
    assert!(one.join("design-figures/recovery-curve.svg").is_file());
    assert!(read(&one, "manifest.json").contains("\"command\": \"lockbox design\""));
    // Each validated generated box is saved as a layout that validates.
    let boxes: Vec<_> = std::fs::read_dir(one.join("boxes")).unwrap().collect();
    assert!(!boxes.is_empty());
    for b in boxes {
        let path = b.unwrap().path();
        let ran = lockbox(&["validate", path.to_str().unwrap()], "1");
        assert!(
            ran.status.success(),
            "{}",
            String::from_utf8_lossy(&ran.stderr)
        );
    }

    let two = dir.path().join("two");
    let ran = lockbox(&["design", f, "--out", two.to_str().unwrap()], "2");
    assert!(ran.status.success());
    let sharded = dir.path().join("sharded");
    search_in_shards(f, &sharded, "2");
    assert!(sharded.join("shard-1-of-2/search.csv").is_file());
    let ran = lockbox(
        &["design", f, "--out", sharded.to_str().unwrap(), "--merge"],
        "2",
    );
    assert!(
        ran.status.success(),
        "{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    for name in ["designs.csv", "confusion.csv", "curve.csv"] {
        assert_eq!(read(&one, name), read(&two, name), "{name}: 1 vs 2 threads");
        assert_eq!(read(&one, name), read(&sharded, name), "{name}: sharded");
    }
}

#[test]
fn design_refuses_a_missing_shard_a_bad_file_and_another_commands_folder() {
    let dir = tempfile::tempdir().unwrap();
    let file = design_file(dir.path());
    let f = file.to_str().unwrap();
    let out = dir.path().join("d");
    let ran = lockbox(
        &[
            "design",
            f,
            "--out",
            out.to_str().unwrap(),
            "--shard",
            "1/2",
        ],
        "1",
    );
    assert!(ran.status.success());
    let ran = lockbox(
        &["design", f, "--out", out.to_str().unwrap(), "--merge"],
        "1",
    );
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert_eq!(ran.status.code(), Some(2));
    assert!(stderr.contains("shards 0/2 are missing"), "{stderr}");
    assert!(!out.join("designs.csv").exists());

    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        read(dir.path(), "d.toml").replace("joints = 4", "joints = 40"),
    )
    .unwrap();
    let ran = lockbox(
        &[
            "design",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "1",
    );
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert_eq!(ran.status.code(), Some(2));
    assert!(
        stderr.contains("bad.toml: boxes[0]: joints = 40"),
        "{stderr}"
    );

    // A sweep's folder is not a design folder.
    let sweep = dir.path().join("sweep");
    std::fs::create_dir_all(&sweep).unwrap();
    std::fs::write(sweep.join("trials.csv"), "x\n").unwrap();
    let ran = lockbox(&["design", f, "--out", sweep.to_str().unwrap()], "1");
    let stderr = String::from_utf8_lossy(&ran.stderr);
    assert_eq!(ran.status.code(), Some(2));
    assert!(stderr.contains("holds a sweep's results"), "{stderr}");
}

/// Runs `lockbox design` with `args`, expecting it to refuse: exit status 2, no panic, within
/// two seconds (an absurd study is refused before any work); returns stderr.
fn refused(args: &[&str]) -> String {
    let started = std::time::Instant::now();
    let ran = lockbox(args, "1");
    let stderr = String::from_utf8_lossy(&ran.stderr).into_owned();
    assert_eq!(ran.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        started.elapsed() < std::time::Duration::from_secs(2),
        "{args:?} took {:?}",
        started.elapsed()
    );
    stderr
}

#[test]
fn absurd_sizes_are_refused_with_their_limit_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let text = read(
        dir.path(),
        design_file(dir.path())
            .file_name()
            .unwrap()
            .to_str()
            .unwrap(),
    );
    let out = dir.path().join("out");
    let cases = [
        (
            "actions = 8",
            "actions = 100000000",
            "100000000 actions per subject (actions or curve) is more than the 10000",
        ),
        (
            "curve = [4]",
            "curve = [4, 20000]",
            "20000 actions per subject",
        ),
        (
            "count = 3",
            "count = 100000000",
            "100000001 designs (100000001 boxes × 1 starts) are more than the 10000",
        ),
        (
            "search_subjects = 2",
            "search_subjects = 100000000",
            "the search would simulate 1200000000 subjects",
        ),
        (
            "subjects = 2\n",
            "subjects = 100000000\n",
            "the validation would fit up to",
        ),
        (
            "beta = 4.0",
            "beta = [1.0, 2.0]\nepsilon = [0.1]",
            "duplicate key",
        ),
    ];
    for (from, to, expected) in cases {
        let file = dir.path().join("big.toml");
        assert!(text.contains(from), "{from}");
        std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
        let stderr = refused(&[
            "design",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(stderr.contains("big.toml"), "{stderr}");
        assert!(stderr.contains(expected), "{expected:?} not in {stderr}");
        assert!(!out.exists(), "{to}: wrote {}", out.display());
    }
    // A grid of true parameters: every likelihood is averaged over all its points.
    let betas: Vec<String> = (0..1001).map(|i| format!("{}.0", i + 1)).collect();
    let file = dir.path().join("grid.toml");
    std::fs::write(
        &file,
        text.replacen("beta = 4.0", &format!("beta = [{}]", betas.join(", ")), 1),
    )
    .unwrap();
    let stderr = refused(&[
        "design",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        stderr.contains("beta × epsilon = 1001 × 1 true parameter points are more than the 1000"),
        "{stderr}"
    );
    // A shard count above the designs' (4) would search nothing, and a merge would look for
    // that many folders.
    let f = dir.path().join("d.toml");
    let stderr = refused(&[
        "design",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--shard",
        "0/99999999999999",
    ]);
    assert!(
        stderr.contains("shard 0/99999999999999 of 4 designs"),
        "{stderr}"
    );
    for shard in ["0/0", "3/2", "a/b"] {
        let stderr = refused(&["design", f.to_str().unwrap(), "--shard", shard]);
        assert!(stderr.contains(&format!("shard \"{shard}\"")), "{stderr}");
    }
    assert!(!out.exists());
}

#[test]
fn merge_refuses_damaged_edited_and_foreign_shards_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = design_file(dir.path());
    let f = file.to_str().unwrap();
    let shards = dir.path().join("shards");
    search_in_shards(f, &shards, "1");
    let search0 = read(&shards, "shard-0-of-2/search.csv");
    let manifest1 = read(&shards, "shard-1-of-2/manifest.json");
    // serial-4 is design 0, in shard 0: its row is search.csv's line 2.
    let row: Vec<&str> = search0.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[0], "serial-4");
    let edit_field = |k: usize, to: &str| {
        let mut fields = row.clone();
        fields[k] = to;
        search0.replacen(search0.lines().nth(1).unwrap(), &fields.join(","), 1)
    };
    type Damage = Box<dyn Fn(&Path)>;
    let write = |name: &'static str, text: String| -> Damage {
        Box::new(move |out: &Path| std::fs::write(out.join(name), &text).unwrap())
    };
    let cases: Vec<(Damage, &str)> = vec![
        (
            write("shard-0-of-2/search.csv", edit_field(5, "NaN")),
            "search.csv:2: posterior_true = \"NaN\" is not a finite number",
        ),
        (
            write("shard-0-of-2/search.csv", edit_field(5, "7.5")),
            "search.csv:2: posterior_true = 7.5 is not within its interval",
        ),
        (
            write("shard-0-of-2/search.csv", edit_field(1, "999")),
            "design serial-4 was searched on 999 subjects, not the 3 generators × 2 search_subjects = 6",
        ),
        (
            write("shard-0-of-2/search.csv", search0.lines().take(2).collect::<Vec<_>>().join("\n") + "\n"),
            "no shard holds design tree4-k1-s7-001",
        ),
        (
            write("shard-0-of-2/search.csv", search0[..search0.len() / 3].to_string()),
            "search.csv",
        ),
        (
            write("shard-1-of-2/search.csv", search0.clone()),
            "holds design serial-4, which shard 1/2 does not search",
        ),
        (
            write(
                "shard-1-of-2/manifest.json",
                manifest1.replace("\"count\": 2", "\"count\": 99999999999999"),
            ),
            "holds shard 1/99999999999999 by its manifest, not the 1/2 of its name",
        ),
        (
            Box::new(|out: &Path| {
                std::fs::rename(out.join("shard-1-of-2"), out.join("shard-1-of-3")).unwrap()
            }),
            "not the 1/3 of its name",
        ),
        (
            Box::new(|out: &Path| std::fs::remove_file(out.join("shard-1-of-2/manifest.json")).unwrap()),
            "a shard that did not finish has none",
        ),
    ];
    for (k, (damage, expected)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("merge-{k}"));
        copy_folder(&shards, &out);
        damage(&out);
        let stderr = refused(&["design", f, "--out", out.to_str().unwrap(), "--merge"]);
        assert!(
            stderr.contains(expected),
            "case {k}: {expected:?} not in {stderr}"
        );
        assert!(!out.join("designs.csv").exists() && !out.join("manifest.json").exists());
    }
    // A search of another file (another seed) is not merged into this one's.
    let other = dir.path().join("other.toml");
    std::fs::write(
        &other,
        read(dir.path(), "d.toml").replace("seed = 3", "seed = 4"),
    )
    .unwrap();
    let out = dir.path().join("merge-other");
    copy_folder(&shards, &out);
    let stderr = refused(&[
        "design",
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--merge",
    ]);
    assert!(
        stderr.contains("holds a search of another design file"),
        "{stderr}"
    );
    // Nor one whose generator script was edited after the shards ran.
    let script = dir.path().join("mine.rhai");
    std::fs::copy(repo().join("strategies/maxce.rhai"), &script).unwrap();
    let scripted = dir.path().join("scripted.toml");
    std::fs::write(
        &scripted,
        read(dir.path(), "d.toml").replace(
            "\"maxce\"]",
            &format!("\"maxce\", {:?}]", script.to_str().unwrap()),
        ),
    )
    .unwrap();
    let s = scripted.to_str().unwrap();
    let out = dir.path().join("merge-script");
    search_in_shards(s, &out, "1");
    let mut text = std::fs::read_to_string(&script).unwrap();
    text.push_str("\n// edited\n");
    std::fs::write(&script, text).unwrap();
    let stderr = refused(&["design", s, "--out", out.to_str().unwrap(), "--merge"]);
    assert!(
        stderr.contains("holds a search of another design file"),
        "{stderr}"
    );
    // A whole run is never written into a shard's folder, beside its search.
    let stderr = refused(&[
        "design",
        f,
        "--out",
        shards.join("shard-0-of-2").to_str().unwrap(),
    ]);
    assert!(
        stderr.contains("holds one shard's search (search.csv)"),
        "{stderr}"
    );
    assert!(!shards.join("shard-0-of-2/designs.csv").exists());
}

#[test]
fn the_saved_boxes_never_replace_a_layout_the_file_reads() {
    let dir = tempfile::tempdir().unwrap();
    let file = design_file(dir.path());
    // The first generated box, saved by an earlier run as boxes/tree4-k1-s7-000.toml, renamed
    // and read back as one of the file's layouts: a run into the same folder would replace it.
    let first = dir.path().join("first");
    let ran = lockbox(
        &[
            "design",
            file.to_str().unwrap(),
            "--out",
            first.to_str().unwrap(),
        ],
        "1",
    );
    assert!(ran.status.success());
    let saved = first.join("boxes/tree4-k1-s7-000.toml");
    let box_text = std::fs::read_to_string(&saved).unwrap();
    let layout = box_text.replacen("name = \"tree4-k1-s7-000\"", "name = \"mine\"", 1);
    assert_ne!(layout, box_text);
    std::fs::write(&saved, &layout).unwrap();
    let text = read(dir.path(), "d.toml");
    let layouts_line = text.lines().find(|l| l.starts_with("layouts")).unwrap();
    let mine = dir.path().join("mine.toml");
    std::fs::write(
        &mine,
        text.replace(
            layouts_line,
            &format!("layouts = [{:?}]", saved.to_str().unwrap()),
        ),
    )
    .unwrap();
    let stderr = refused(&[
        "design",
        mine.to_str().unwrap(),
        "--out",
        first.to_str().unwrap(),
    ]);
    assert!(stderr.contains("names the input"), "{stderr}");
    assert_eq!(std::fs::read_to_string(&saved).unwrap(), layout);
}

/// Copies the folder `from` (two levels: the shard folders and their files) to `to`.
fn copy_folder(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_folder(&path, &target);
        } else {
            std::fs::create_dir_all(to).unwrap();
            std::fs::copy(&path, &target).unwrap();
        }
    }
}
