//! The folder `lockbox design FILE --out DIR` writes (docs/fitting.md, "Planning an
//! experiment"): `designs.csv` (the ranking), `confusion.csv` (of every validated design),
//! `curve.csv` (recovery against actions per subject), `boxes/` (the validated generated boxes
//! as layout files) and `manifest.json`; a shard writes `search.csv` and its manifest. Every
//! file is written whole (a temporary renamed over it), the manifest last.

use std::path::Path;

use lockbox_results::manifest::{DesignManifest, Shard, DESIGN_COMMAND};

use super::file::Study;
use super::run::{SearchRow, Validation};
use super::score::{Discrimination, Estimate};
use super::{DesignError, SEED_DERIVATION};

/// The columns of `search.csv`: one design's search (every column but `design` is a number).
pub const SEARCH_COLUMNS: &[&str] = &[
    "design",
    "subjects",
    "map_recovery",
    "map_recovery_lo",
    "map_recovery_hi",
    "posterior_true",
    "posterior_true_lo",
    "posterior_true_hi",
    "information_bits",
    "information_bits_lo",
    "information_bits_hi",
];

/// What `designs.csv` has before the search's numbers: the design and its box.
const DESIGN_COLUMNS: &[&str] = &[
    "rank",
    "design",
    "origin",
    "source",
    "layout",
    "start",
    "joints",
    "rules",
    "two_to_one",
    "search_subjects",
];

/// What `designs.csv` has after the search's numbers: the validation at `actions`.
const VALIDATED_COLUMNS: &[&str] = &[
    "validated_subjects",
    "validated_correct",
    "recovery",
    "recovery_lo",
    "recovery_hi",
    "validated_posterior_true",
    "validated_information_bits",
];

/// The columns of `designs.csv`: the design, the search's numbers (`search.csv`'s after its
/// `subjects`), the validation.
pub fn designs_columns() -> Vec<&'static str> {
    let mut out = DESIGN_COLUMNS.to_vec();
    out.extend(&SEARCH_COLUMNS[2..]);
    out.extend(VALIDATED_COLUMNS);
    out
}

/// The columns of `confusion.csv`.
pub const CONFUSION_COLUMNS: &[&str] = &[
    "design",
    "actions",
    "generator",
    "assigned",
    "count",
    "fraction",
];

/// The columns of `curve.csv`.
pub const CURVE_COLUMNS: &[&str] = &[
    "design",
    "actions",
    "subjects",
    "correct",
    "recovery",
    "recovery_lo",
    "recovery_hi",
    "posterior_true",
    "information_bits",
];

fn estimate(e: &Estimate) -> [String; 3] {
    [num(e.value), num(e.lo), num(e.hi)]
}

fn score_fields(s: &Discrimination) -> Vec<String> {
    let mut out = vec![s.subjects.to_string()];
    out.extend(estimate(&s.map_recovery));
    out.extend(estimate(&s.posterior));
    out.extend(estimate(&s.information));
    out
}

/// `search.csv`: the search's rows.
pub fn search_csv(rows: &[SearchRow]) -> String {
    let mut out = csv_with(SEARCH_COLUMNS);
    for r in rows {
        let mut fields = vec![r.design.clone()];
        fields.extend(score_fields(&r.score));
        out.write_record(&fields).expect("writing to memory");
    }
    csv_text(out)
}

/// Reads a `search.csv` back (what [`search_csv`] wrote; `source` names it in errors).
pub fn read_search(text: &str, source: &str) -> Result<Vec<SearchRow>, DesignError> {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| DesignError::new(format!("{source}: {e}")))?
        .iter()
        .map(str::to_owned)
        .collect();
    if header != SEARCH_COLUMNS {
        return Err(DesignError::new(format!(
            "{source}: the header is not that of a design search's search.csv ({})",
            SEARCH_COLUMNS.join(",")
        )));
    }
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| DesignError::new(format!("{source}:{line}: {e}")))?;
        let number = |k: usize| -> Result<f64, DesignError> {
            record[k]
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    DesignError::new(format!(
                        "{source}:{line}: {} = {:?} is not a finite number; the shard's file \
                         was edited or damaged: rerun its shard",
                        SEARCH_COLUMNS[k], &record[k]
                    ))
                })
        };
        // An estimate lies in its interval, and a fraction or probability in [0, 1].
        let est = |k: usize, fraction: bool| -> Result<Estimate, DesignError> {
            let e = Estimate {
                value: number(k)?,
                lo: number(k + 1)?,
                hi: number(k + 2)?,
            };
            let outside = |what: &str| {
                DesignError::new(format!(
                    "{source}:{line}: {} = {} {what}; the shard's file was edited or damaged: \
                     rerun its shard",
                    SEARCH_COLUMNS[k], e.value
                ))
            };
            if !(e.lo <= e.value && e.value <= e.hi) {
                return Err(outside(&format!(
                    "is not within its interval [{}, {}]",
                    e.lo, e.hi
                )));
            }
            if fraction && !(0.0..=1.0).contains(&e.value) {
                return Err(outside("is not between 0 and 1"));
            }
            Ok(e)
        };
        let subjects = record[1].parse::<usize>().map_err(|_| {
            DesignError::new(format!(
                "{source}:{line}: subjects = {:?} is not a count",
                &record[1]
            ))
        })?;
        rows.push(SearchRow {
            design: record[0].to_string(),
            score: Discrimination {
                subjects,
                map_recovery: est(2, true)?,
                posterior: est(5, true)?,
                information: est(8, false)?,
            },
        });
    }
    Ok(rows)
}

/// `designs.csv`: every design in ranking order, its search and (when validated) its held-out
/// recovery at the file's actions per subject.
pub fn designs_csv(
    study: &Study,
    rows: &[SearchRow],
    order: &[usize],
    validation: &Validation,
) -> String {
    let mut out = csv_with(&designs_columns());
    for (rank, &d) in order.iter().enumerate() {
        let design = &study.designs[d];
        let truth = design.layout.truth();
        let n = design.layout.n_joints();
        let two = (0..n).filter(|&j| truth.lockers(j).len() >= 2).count();
        let mut fields = vec![
            (rank + 1).to_string(),
            design.name.clone(),
            design.origin.kind().to_string(),
            design.origin.text().to_string(),
            design.layout.name().to_string(),
            design.start.clone(),
            n.to_string(),
            design.layout.rules().len().to_string(),
            two.to_string(),
        ];
        fields.extend(score_fields(&rows[d].score));
        match validation.at(d, study.actions) {
            Some(v) => {
                fields.push(v.subjects.to_string());
                fields.push(v.correct.to_string());
                fields.extend(estimate(&v.recovery));
                fields.push(num(v.score.posterior.value));
                fields.push(num(v.score.information.value));
            }
            None => fields.extend(VALIDATED_COLUMNS.iter().map(|_| String::new())),
        }
        out.write_record(&fields).expect("writing to memory");
    }
    csv_text(out)
}

/// `confusion.csv`: every validated design at the file's actions, generator × candidate,
/// zeros included.
pub fn confusion_csv(study: &Study, validation: &Validation) -> String {
    let mut out = csv_with(CONFUSION_COLUMNS);
    for &d in &validation.designs {
        let Some(v) = validation.at(d, study.actions) else {
            continue;
        };
        for (g, generator) in study.generators.iter().enumerate() {
            let all: usize = v.counts[g].iter().sum();
            for (c, candidate) in study.candidates.iter().enumerate() {
                let count = v.counts[g][c];
                out.write_record([
                    study.designs[d].name.clone(),
                    v.actions.to_string(),
                    generator.name.clone(),
                    candidate.name.clone(),
                    count.to_string(),
                    num(if all == 0 {
                        0.0
                    } else {
                        count as f64 / all as f64
                    }),
                ])
                .expect("writing to memory");
            }
        }
    }
    csv_text(out)
}

/// `curve.csv`: recovery against actions per subject of the search's best design and of the
/// layout files' designs.
pub fn curve_csv(study: &Study, validation: &Validation) -> String {
    let mut out = csv_with(CURVE_COLUMNS);
    for &d in &validation.curves {
        for &a in &study.curve {
            let Some(v) = validation.at(d, a) else {
                continue;
            };
            let mut fields = vec![
                study.designs[d].name.clone(),
                a.to_string(),
                v.subjects.to_string(),
                v.correct.to_string(),
            ];
            fields.extend(estimate(&v.recovery));
            fields.push(num(v.score.posterior.value));
            fields.push(num(v.score.information.value));
            out.write_record(&fields).expect("writing to memory");
        }
    }
    csv_text(out)
}

/// The manifest of a design folder (or of a shard's, with `shard` and no validation).
pub fn manifest(
    study: &Study,
    order: &[usize],
    validation: Option<&Validation>,
    shard: Option<Shard>,
    seconds: f64,
) -> DesignManifest {
    let from_files = study
        .designs
        .iter()
        .filter(|d| d.origin.kind() == "file")
        .count();
    let best = validation
        .and_then(|_| order.first())
        .map(|&d| study.designs[d].name.clone());
    let best_recovery = validation.and_then(|v| {
        order
            .first()
            .and_then(|&d| v.at(d, study.actions))
            .map(|p| p.recovery.value)
    });
    DesignManifest {
        command: DESIGN_COMMAND.into(),
        design_file: study.source.clone(),
        design_hash: study.hash.clone(),
        engine_version: env!("CARGO_PKG_VERSION").into(),
        seed: study.seed,
        seed_derivation: SEED_DERIVATION.into(),
        generators: study.generators.iter().map(|c| c.name.clone()).collect(),
        candidates: study.candidates.iter().map(|c| c.name.clone()).collect(),
        beta: study.betas.clone(),
        epsilon: study.epsilons.clone(),
        actions: study.actions,
        subjects: study.subjects,
        search_subjects: study.search_subjects,
        validate_top: study.validate_top,
        curve: study.curve.clone(),
        designs: study.designs.len(),
        designs_from_files: from_files,
        designs_generated: study.designs.len() - from_files,
        shard,
        best,
        best_recovery,
        threads: crate::fit::threads(),
        wall_time_seconds: seconds,
    }
}

/// Writes `text` to `dir/name` atomically; the error names the file.
pub fn write(dir: &Path, name: &str, text: &str) -> Result<(), DesignError> {
    crate::fit::output::write_file(dir, name, text).map_err(DesignError::from)
}

/// Writes the validated generated boxes' layout files into `dir/boxes/`.
pub fn write_boxes(dir: &Path, study: &Study, validation: &Validation) -> Result<(), DesignError> {
    let boxes = dir.join("boxes");
    for &d in &validation.designs {
        let design = &study.designs[d];
        if let Some(toml) = &design.toml {
            std::fs::create_dir_all(&boxes).map_err(|e| {
                DesignError::new(format!("cannot create the folder {}: {e}", boxes.display()))
            })?;
            write(&boxes, &format!("{}.toml", design.layout.name()), toml)?;
        }
    }
    Ok(())
}

/// A writer of CSV text in memory with `header` as its first record.
fn csv_with(header: &[&str]) -> csv::Writer<Vec<u8>> {
    let mut out = csv::Writer::from_writer(Vec::new());
    out.write_record(header).expect("writing to memory");
    out
}

/// The text a [`csv_with`] writer holds.
fn csv_text(out: csv::Writer<Vec<u8>>) -> String {
    let bytes = out.into_inner().expect("writing to memory");
    String::from_utf8(bytes).expect("every field is text")
}

/// A number as a CSV field, in the fit's spelling (shortest round-trip digits, an exponent for
/// very small values, `Inf`).
fn num(x: f64) -> String {
    lockbox_results::codec::float_text_compact(x)
}
