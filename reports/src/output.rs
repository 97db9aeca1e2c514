//! Writing the report folder all at once: into a temporary folder beside the target, renamed
//! into place at the end, so that a failure never leaves a half-written report.

use std::path::{Path, PathBuf};

use crate::error::ReportError;

/// The file that marks a folder as a report this crate wrote (and may therefore replace).
pub const MARKER: &str = ".lockbox-report";

/// A report being written; dropped without [`Staging::commit`], it removes itself.
pub(crate) struct Staging {
    tmp: PathBuf,
    target: PathBuf,
    committed: bool,
}

fn write_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |cause| ReportError::Write {
        path: path.to_owned(),
        cause,
    }
}

impl Staging {
    /// Checks that `target` may be (re)placed and creates the temporary folder beside it.
    ///
    /// Refused: a target that holds the results themselves, and an existing non-empty folder
    /// that is not a previous report (replacing it would delete someone's files).
    pub(crate) fn new(target: &Path, results_dirs: &[&Path]) -> Result<Staging, ReportError> {
        let refuse = |problem: String| ReportError::Output {
            path: target.to_owned(),
            problem,
        };
        let name = target
            .file_name()
            .ok_or_else(|| refuse("the output folder needs a name (not `/`, `.` or `..`)".into()))?
            .to_string_lossy()
            .into_owned();
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(write_err(&parent))?;
        for results_dir in results_dirs {
            if let (Ok(t), Ok(r)) = (target.canonicalize(), results_dir.canonicalize()) {
                if r.starts_with(&t) {
                    return Err(refuse(format!(
                        "it contains the results folder {}; choose another --out",
                        results_dir.display()
                    )));
                }
            }
        }
        if target.exists() {
            if !target.is_dir() {
                return Err(refuse(
                    "exists and is not a folder; choose another --out".into(),
                ));
            }
            let empty = std::fs::read_dir(target)
                .map_err(write_err(target))?
                .next()
                .is_none();
            if !empty && !target.join(MARKER).is_file() {
                return Err(refuse(format!(
                    "exists and is not a lockbox report (no {MARKER} in it); \
                     remove it or choose another --out"
                )));
            }
        }
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(write_err(&tmp))?;
        }
        std::fs::create_dir(&tmp).map_err(write_err(&tmp))?;
        Ok(Staging {
            tmp,
            target: target.to_owned(),
            committed: false,
        })
    }

    /// Writes one file at `relative` inside the report, creating its folders.
    pub(crate) fn write(
        &self,
        relative: &str,
        contents: impl AsRef<[u8]>,
    ) -> Result<(), ReportError> {
        let path = self.tmp.join(relative);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(write_err(dir))?;
        }
        std::fs::write(&path, contents).map_err(write_err(&self.target.join(relative)))
    }

    /// Moves the finished report into place, replacing a previous one.
    pub(crate) fn commit(mut self) -> Result<PathBuf, ReportError> {
        self.write(
            MARKER,
            concat!("lockbox-reports ", env!("CARGO_PKG_VERSION"), "\n"),
        )?;
        let old = self.tmp.with_file_name(format!(
            ".{}.old-{}",
            self.target
                .file_name()
                .unwrap_or_default()
                .to_string_lossy(),
            std::process::id()
        ));
        let replacing = self.target.exists();
        if replacing {
            std::fs::rename(&self.target, &old).map_err(write_err(&self.target))?;
        }
        if let Err(cause) = std::fs::rename(&self.tmp, &self.target) {
            if replacing {
                // Put the previous report back rather than leave nothing.
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(ReportError::Write {
                path: self.target.clone(),
                cause,
            });
        }
        self.committed = true;
        if replacing {
            std::fs::remove_dir_all(&old).map_err(write_err(&old))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: an error here must not hide the error that got us here.
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "lockbox-reports-output-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn dropped_staging_leaves_nothing_and_commit_replaces_a_report() {
        let dir = scratch("commit");
        let results = dir.join("results");
        std::fs::create_dir(&results).unwrap();
        let target = dir.join("report");
        {
            let s = Staging::new(&target, &[results.as_path()]).unwrap();
            s.write("a/b.txt", "x").unwrap();
        }
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "only results/ remains"
        );
        let s = Staging::new(&target, &[results.as_path()]).unwrap();
        s.write("one.txt", "1").unwrap();
        s.commit().unwrap();
        let s = Staging::new(&target, &[results.as_path()]).unwrap();
        s.write("two.txt", "2").unwrap();
        s.commit().unwrap();
        assert!(!target.join("one.txt").exists() && target.join("two.txt").exists());
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            2,
            "results/ and report/"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn refuses_a_foreign_folder_and_the_results_themselves() {
        let dir = scratch("refuse");
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        let err = Staging::new(&dir, &[dir.join("sub").as_path()])
            .err()
            .unwrap();
        assert!(err.to_string().contains("is not a lockbox report"), "{err}");
        let results = dir.join("results");
        std::fs::create_dir(&results).unwrap();
        let err = Staging::new(&dir, &[results.as_path()]).err().unwrap();
        assert!(
            err.to_string().contains("contains the results folder"),
            "{err}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
