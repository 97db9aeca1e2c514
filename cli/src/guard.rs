//! What a command may write: never over one of its inputs (however the path is spelled), never
//! into a folder of another command's results, never over a recording.
//!
//! Every output flag (`--out`, `--csv`, `--record`, `--trace`, `--trace-belief`) is checked here
//! before the command does any work, so a mistyped path costs nothing and destroys nothing.

use std::fmt;
use std::path::{Component, Path, PathBuf};

use anyhow::bail;
use lockbox_results::manifest::{Kind as ResultsKind, Manifest};
use lockbox_results::MANIFEST_FILE;

/// The kinds of results folders, each written by one command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `lockbox sweep` (and `merge`, `reference`): steps.csv, trials.csv, manifest.json.
    Sweep,
    /// `lockbox replay --out`: a sweep's files, from recorded behaviour.
    Replay,
    /// `lockbox fit --out`: fits.csv, choices.csv, subjects.csv, manifest.json.
    Fit,
    /// `lockbox fit --recover --out`: recovery.csv, confusion.csv, manifest.json.
    Recovery,
    /// `lockbox design --out`: designs.csv, confusion.csv, curve.csv, manifest.json (a
    /// shard's folder: search.csv, manifest.json).
    Design,
    /// `lockbox report --out`: index.html and its figures.
    Report,
}

impl Kind {
    /// The kind of results folder as `lockbox-results` names it; `None` for a report.
    fn results_kind(self) -> Option<ResultsKind> {
        match self {
            Kind::Sweep => Some(ResultsKind::Sweep),
            Kind::Replay => Some(ResultsKind::Replay),
            Kind::Fit => Some(ResultsKind::Fit),
            Kind::Recovery => Some(ResultsKind::Recovery),
            Kind::Design => Some(ResultsKind::Design),
            Kind::Report => None,
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.results_kind() {
            Some(kind) => kind.fmt(f),
            None => f.write_str("a report"),
        }
    }
}

/// What kind of results `dir` holds, from the files only that kind writes; `None` for a
/// folder that is missing, empty or holds none of them.
pub fn folder_kind(dir: &Path) -> Option<Kind> {
    let has = |name: &str| dir.join(name).is_file();
    // Before the recovery's files: a design folder has a confusion.csv too.
    if has("designs.csv") || has("search.csv") || has("curve.csv") {
        return Some(Kind::Design);
    }
    if has("recovery.csv") || has("confusion.csv") {
        return Some(Kind::Recovery);
    }
    if has("fits.csv") {
        return Some(Kind::Fit);
    }
    if has("trials.csv") || has("steps.csv") || has("manifest.json") {
        let manifest = std::fs::read_to_string(dir.join(MANIFEST_FILE)).unwrap_or_default();
        let replayed =
            Manifest::from_json(&manifest).is_ok_and(|m| m.kind() == ResultsKind::Replay);
        return Some(if replayed { Kind::Replay } else { Kind::Sweep });
    }
    if has("index.html") {
        return Some(Kind::Report);
    }
    None
}

/// Refuses `dir` (given with `flag`) as the folder for results of kind `wanted` when it holds
/// results of another kind: writing there would replace them.
///
/// Also refuses, before any work is done, a `dir` that could not be made: it, or the nearest
/// part of its path that exists, is a file (a sweep or a fit would otherwise run to its end and
/// fail only when it writes).
pub fn check_folder(flag: &str, dir: &Path, wanted: Kind) -> anyhow::Result<()> {
    if let Some(existing) = dir
        .ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists())
    {
        if !existing.is_dir() {
            let what = if existing == dir {
                "is a file, not a folder".to_string()
            } else {
                format!("cannot be made: {} is a file", existing.display())
            };
            bail!("{flag} {} {what}; give a folder's path", dir.display());
        }
    }
    match folder_kind(dir) {
        Some(found) if found != wanted => bail!(
            "{flag} {}: the folder holds {found}, not {wanted}, and this command would \
             replace them: give another {flag}",
            dir.display()
        ),
        _ => Ok(()),
    }
}

/// Refuses `output` (given with `flag`) when it names the same file or folder as one of
/// `inputs`, however either is spelled (`./`, `..`, symbolic links). A command that writes a
/// folder passes each file it writes there.
pub fn check_not_input(flag: &str, output: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    let written = resolved(output);
    for input in inputs {
        let read = resolved(input);
        if read == written {
            bail!(
                "{flag} {} names the input {}: a command never writes over what it reads; \
                 give another {flag}",
                output.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// The words that name existing files (script paths among strategy or prior names).
pub fn existing_files<'a>(words: impl IntoIterator<Item = Option<&'a str>>) -> Vec<PathBuf> {
    words
        .into_iter()
        .flatten()
        .map(PathBuf::from)
        .filter(|p| p.is_file())
        .collect()
}

/// Refuses a command's outputs (flag, path) when one is an input or two are the same file.
pub fn check_outputs(outputs: &[(&str, &Path)], inputs: &[&Path]) -> anyhow::Result<()> {
    for (k, (flag, path)) in outputs.iter().enumerate() {
        check_not_input(flag, path, inputs)?;
        for (other, earlier) in &outputs[..k] {
            if resolved(path) == resolved(earlier) {
                bail!(
                    "{flag} {} and {other} {} name the same file: give each output its own path",
                    path.display(),
                    earlier.display()
                );
            }
        }
    }
    Ok(())
}

/// Refuses to write a recording over an existing file: a recording is irreplaceable.
pub fn check_new_recording(flag: &str, path: &Path) -> anyhow::Result<()> {
    if path.exists() {
        bail!(
            "{flag} {}: the file exists, and a recording is never written over; give a new \
             path, or leave out {flag} for a fresh default name",
            path.display()
        );
    }
    Ok(())
}

/// `path` if no file is there, else the first free `STEM-2.EXT`, `STEM-3.EXT`, …: how the
/// default recordings of repeated runs are named, so that none replaces another.
pub fn first_free(path: &Path) -> PathBuf {
    if !path.exists() {
        return path.to_path_buf();
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    (2..)
        .map(|k| path.with_file_name(format!("{stem}-{k}{ext}")))
        .find(|p| !p.exists())
        .expect("some name is free")
}

/// The path as the file system resolves it: the longest existing ancestor canonicalised
/// (symbolic links followed), the rest appended with `.` and `..` folded.
fn resolved(path: &Path) -> PathBuf {
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| PathBuf::from("."))
            .join(path)
    };
    let parts: Vec<Component> = absolute.components().collect();
    for split in (0..=parts.len()).rev() {
        let head: PathBuf = parts[..split].iter().collect();
        let Ok(mut out) = head.canonicalize() else {
            continue;
        };
        for part in &parts[split..] {
            match part {
                Component::ParentDir => {
                    out.pop();
                }
                Component::CurDir => {}
                other => out.push(other.as_os_str()),
            }
        }
        return out;
    }
    absolute
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_file_however_it_is_spelled() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data.csv");
        std::fs::write(&data, "x\n").unwrap();
        let spelled = dir.path().join("sub/../data.csv");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let err = check_not_input("--out", &spelled, &[&data]).unwrap_err();
        assert!(err.to_string().contains("names the input"), "{err}");
        #[cfg(unix)]
        {
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&data, &link).unwrap();
            assert!(check_not_input("--csv", &link, &[&data]).is_err());
        }
        assert!(check_not_input("--out", &dir.path().join("new.csv"), &[&data]).is_ok());
    }

    #[test]
    fn folders_of_another_kind_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let sweep = dir.path().join("sweep");
        std::fs::create_dir(&sweep).unwrap();
        std::fs::write(sweep.join("trials.csv"), "x\n").unwrap();
        std::fs::write(
            sweep.join("manifest.json"),
            "{\"seed_derivation\": \"sha256\"}",
        )
        .unwrap();
        assert_eq!(folder_kind(&sweep), Some(Kind::Sweep));
        let err = check_folder("--out", &sweep, Kind::Fit).unwrap_err();
        assert!(err.to_string().contains("holds a sweep's results"), "{err}");
        assert!(check_folder("--out", &sweep, Kind::Sweep).is_ok());
        assert!(check_folder("--out", &dir.path().join("new"), Kind::Fit).is_ok());
    }

    #[test]
    fn repeated_default_recordings_get_new_names() {
        let dir = tempfile::tempdir().unwrap();
        let first = dir.path().join("robot-maxce-seed3.jsonl");
        assert_eq!(first_free(&first), first);
        std::fs::write(&first, "").unwrap();
        let second = first_free(&first);
        assert_eq!(second, dir.path().join("robot-maxce-seed3-2.jsonl"));
        std::fs::write(&second, "").unwrap();
        assert_eq!(
            first_free(&first),
            dir.path().join("robot-maxce-seed3-3.jsonl")
        );
        assert!(check_new_recording("--record", &first).is_err());
    }
}
