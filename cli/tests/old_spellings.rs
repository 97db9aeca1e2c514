//! Folders written before the current spellings of docs/results-format.md (`0100` for a
//! configuration, `1`/`0` for `observed`, `moved`, `truly_locked`, `inf` for an infinity,
//! `-;0;1+2` for the `map` structure) still
//! read: the report draws them as it draws a new folder, `lockbox merge` and a resumed sweep
//! rewrite them in the current spelling (never a file mixing both), and `lockbox configs` reads
//! their configurations as the new ones. The old folder is made from a new one by writing its
//! values the old way, column by column.

use std::path::Path;

mod common;
use common::bridge::{run as lockbox, succeeded, text};
use common::scratch_folder;

/// Runs the quick sweep into `out`.
fn quick_sweep(out: &Path) {
    let out = out.display().to_string();
    succeeded(&lockbox(&["sweep", "scripts/quick.toml", "--out", &out]));
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `steps.csv` text in the spelling of earlier versions: the configuration's `c` dropped, the
/// booleans of `observed`, `moved` and `truly_locked` as `1`/`0`, an infinite `kl_truth` `inf`,
/// the `map` hypotheses as `-`, `2`, `1+3` instead of `none`, `j2`, `j1+j3`.
fn old_spelling(steps: &str) -> String {
    let mut reader = csv::Reader::from_reader(steps.as_bytes());
    let header = reader.headers().unwrap().clone();
    let at = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (config, kl, map) = (at("config_before"), at("kl_truth"), at("map"));
    let flags = [at("observed"), at("moved"), at("truly_locked")];
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(&header).unwrap();
    for record in reader.records() {
        let record = record.unwrap();
        let fields: Vec<String> = record
            .iter()
            .enumerate()
            .map(|(i, field)| match field {
                "true" if flags.contains(&i) => "1".into(),
                "false" if flags.contains(&i) => "0".into(),
                "Inf" if i == kl => "inf".into(),
                _ if i == config => field.trim_start_matches('c').into(),
                _ if i == map => field.replace("none", "-").replace('j', ""),
                _ => field.into(),
            })
            .collect();
        out.write_record(&fields).unwrap();
    }
    String::from_utf8(out.into_inner().unwrap()).unwrap()
}

#[test]
fn an_old_folder_reports_merges_and_resumes_in_the_current_spelling() {
    let dir = scratch_folder("old_spellings", "folders");
    let new = dir.join("new");
    let old = dir.join("old");
    let path = |p: &Path| p.display().to_string();
    quick_sweep(&new);
    std::fs::create_dir_all(&old).unwrap();
    for file in ["trials.csv", "manifest.json"] {
        std::fs::copy(new.join(file), old.join(file)).unwrap();
    }
    let steps = read(&new.join("steps.csv"));
    let old_steps = old_spelling(&steps);
    assert_ne!(old_steps, steps);
    // The rewrite is the old format: bare bits and digits where the new file has words.
    let first_action = old_steps.lines().nth(2).unwrap();
    assert!(
        first_action.contains(",0000,")
            && !first_action.contains("true")
            && first_action.ends_with(",-;-;-;-"),
        "{first_action}"
    );
    std::fs::write(old.join("steps.csv"), &old_steps).unwrap();

    // The report reads the old folder as the new one: the same table, the same figures.
    for folder in [&new, &old] {
        succeeded(&lockbox(&["report", &path(folder)]));
    }
    for file in ["summary.csv", "all/grid.svg", "all/steps-to-open.svg"] {
        assert_eq!(
            read(&old.join("report").join(file)),
            read(&new.join("report").join(file)),
            "{file}"
        );
    }

    // The engine reads the old configurations as the new ones, spelled the new way.
    let configs = |folder: &Path| {
        let output = lockbox(&["configs", &path(&folder.join("steps.csv"))]);
        succeeded(&output);
        text(&output.stdout)
    };
    let engine_read = configs(&new);
    assert_eq!(configs(&old), engine_read);
    // Hand-checked: the quick sweep's first trial (serial-4, uniform, random) starts closed.
    assert!(
        engine_read.starts_with("line,config_before,open\n2,,\n3,c0000,none\n"),
        "{engine_read}"
    );

    // Merging the old folder writes the current spelling, byte for byte a fresh run's files.
    let merged = dir.join("merged");
    succeeded(&lockbox(&["merge", &path(&old), "--out", &path(&merged)]));
    for file in ["steps.csv", "trials.csv"] {
        assert_eq!(read(&merged.join(file)), read(&new.join(file)), "{file}");
    }

    // Resuming into the old folder after losing its last trial: every line comes out in the
    // current spelling, the whole file a fresh run's.
    let trials = read(&old.join("trials.csv"));
    let kept: Vec<&str> = trials.lines().collect();
    let last = kept.last().unwrap();
    let key: Vec<&str> = last.split(',').take(6).collect();
    let prefix = format!("{},{},{},{},", key[0], key[1], key[2], key[3]);
    let trial_prefix = format!("{prefix}{},", key[5]);
    std::fs::write(
        old.join("trials.csv"),
        format!("{}\n", kept[..kept.len() - 1].join("\n")),
    )
    .unwrap();
    let steps_left: String = old_steps
        .lines()
        .filter(|l| !l.starts_with(&trial_prefix))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(steps_left.len() < old_steps.len());
    std::fs::write(old.join("steps.csv"), steps_left).unwrap();
    let resumed = lockbox(&["sweep", "scripts/quick.toml", "--out", &path(&old)]);
    succeeded(&resumed);
    let said = text(&resumed.stderr);
    assert!(said.contains("125 already done"), "{said}");
    for file in ["steps.csv", "trials.csv"] {
        assert_eq!(read(&old.join(file)), read(&new.join(file)), "{file}");
    }
}

#[test]
fn configs_names_the_file_and_line_of_a_configuration_it_cannot_read() {
    let dir = scratch_folder("old_spellings", "bad_config");
    let out = dir.join("quick");
    quick_sweep(&out);
    let steps = read(&out.join("steps.csv"));
    let bad = steps.replacen(",c0000,", ",c00x0,", 1);
    assert_ne!(bad, steps);
    let file = dir.join("steps.csv");
    std::fs::write(&file, bad).unwrap();
    let output = lockbox(&["configs", &file.display().to_string()]);
    assert!(!output.status.success());
    let err = text(&output.stderr);
    assert!(
        err.contains(&format!("{}:3:", file.display())) && err.contains("one 0/1 per joint"),
        "{err}"
    );
}
