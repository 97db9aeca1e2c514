//! Recorded data given on the command line (`lockbox fit`, `lockbox replay`): CSV files in the
//! format of docs/recorded-format.md and robot recordings, read into one data set.

use std::collections::HashMap;
use std::path::PathBuf;

use anyhow::bail;
use lockbox::bridge::client::description_mismatch;
use lockbox::layout::Layout;
use lockbox::recorded::{RecordedData, RecordedTrial};
use lockbox::recording::Recording;

/// Every data file read and checked against `layout`, their trials in order: CSV in the format
/// of docs/recorded-format.md, or a robot recording (`.jsonl`), its stem the subject. A trial
/// of one subject in two files (the same file given twice, say) is an error: counted twice, its
/// choices would weigh double in every fit.
pub fn load(paths: &[PathBuf], layout: &Layout) -> anyhow::Result<RecordedData> {
    let mut trials: Vec<RecordedTrial> = Vec::new();
    // Each trial's (subject, trial) and the file it came from.
    let mut seen: HashMap<(String, String), usize> = HashMap::new();
    for (f, path) in paths.iter().enumerate() {
        let before = trials.len();
        if path.extension().is_some_and(|e| e == "jsonl") {
            let recording = Recording::load(path)?;
            if let Some(note) = &recording.cut_off {
                errln!("warning: {}: {note}", path.display());
            }
            if let Some(why) = description_mismatch(&recording.header.joints, &layout.joint_infos())
            {
                bail!("{} does not match the layout: {why}", path.display());
            }
            let subject = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "recording".into());
            trials.push(RecordedTrial::from_recording(&recording, &subject, "1"));
        } else {
            trials.extend(RecordedData::load(path, layout)?.trials);
        }
        for t in &trials[before..] {
            if let Some(&earlier) = seen.get(&(t.subject.clone(), t.trial.clone())) {
                bail!(
                    "{}: subject {:?}'s trial {:?} is also in {}: give each trial once (the \
                     same file twice? rename the subject or the trial of one of them)",
                    path.display(),
                    t.subject,
                    t.trial,
                    paths[earlier].display()
                );
            }
        }
        for t in &trials[before..] {
            seen.insert((t.subject.clone(), t.trial.clone()), f);
        }
    }
    Ok(RecordedData {
        source: paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        trials,
    })
}
