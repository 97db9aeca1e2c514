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
    for shard in ["0/2", "1/2"] {
        let ran = lockbox(
            &[
                "design",
                f,
                "--out",
                sharded.to_str().unwrap(),
                "--shard",
                shard,
            ],
            "2",
        );
        assert!(
            ran.status.success(),
            "{}",
            String::from_utf8_lossy(&ran.stderr)
        );
    }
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
