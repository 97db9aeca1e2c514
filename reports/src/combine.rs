//! Several results folders as one: strategies of different sweeps side by side.
//!
//! Trials of different sweeps can only be compared when they ran on the same problem: the same
//! lockboxes (name, family, joints), the same priors, the same number of steps `T` and the same
//! observation noise `alpha` (and `beta`, when the manifests give it). Folders that differ in
//! any of these are refused with an error that names both folders and the key, so that a figure
//! never silently puts different problems on one axis. What may differ is the strategies: that
//! is the point (adding one strategy must not mean rerunning the others).
//!
//! A strategy name found in more than one folder (the oracle in every sweep, say) is kept once
//! per folder and labelled with its sweep, `oracle [sweep-b]`, rather than pooled: two runs of a
//! name need not be the same policy (parameters, script edits).

use std::collections::BTreeSet;

use lockbox_results::manifest::SweepManifest;
use serde_json::{Map, Value};

use crate::error::ReportError;
use crate::load::{Manifest, Results};

/// The manifest keys that must agree for trials of two folders to share an axis.
const MUST_AGREE: [&str; 3] = ["steps", "alpha", "beta"];

/// One folder's results, combined from `parts` (at least one; one is returned as it is).
pub fn combine(parts: Vec<Results>) -> Result<Results, ReportError> {
    let mut parts = parts;
    if parts.len() <= 1 {
        return parts.pop().ok_or_else(|| ReportError::Combine {
            problem: "no results folder given".into(),
        });
    }
    let first = &parts[0];
    for other in &parts[1..] {
        check_agree(first, other)?;
    }
    let labels = sweep_labels(&parts);
    // Strategy names found in more than one folder get their sweep's label.
    let shared: BTreeSet<String> = {
        let mut seen = BTreeSet::new();
        let mut shared = BTreeSet::new();
        for part in &parts {
            for s in &part.strategies {
                if !seen.insert(s.clone()) {
                    shared.insert(s.clone());
                }
            }
        }
        shared
    };
    let rename = |s: &str, label: &str| {
        if shared.contains(s) {
            format!("{s} [{label}]")
        } else {
            s.to_owned()
        }
    };

    let mut combined = parts[0].clone();
    combined.trials.clear();
    combined.strategies.clear();
    combined.bounds.clear();
    combined.warnings.clear();
    combined.models.clear();
    let mut sweeps = Vec::new();
    let mut manifests = Map::new();
    for (part, label) in parts.iter().zip(&labels) {
        for t in &part.trials {
            let mut t = t.clone();
            t.strategy = rename(&t.strategy, label);
            combined.trials.push(t);
        }
        for s in &part.strategies {
            combined.strategies.push(rename(s, label));
        }
        for s in &part.bounds {
            combined.bounds.push(rename(s, label));
        }
        for m in &part.models {
            if !combined.models.contains(m) {
                combined.models.push(m.clone());
            }
        }
        for w in &part.warnings {
            combined
                .warnings
                .push(format!("{}: {w}", part.dir.display()));
        }
        sweeps.push(Value::String(format!(
            "{} ({}): {}",
            part.manifest.sweep.name,
            part.dir.display(),
            part.strategies
                .iter()
                .map(|s| rename(s, label))
                .collect::<Vec<_>>()
                .join(", ")
        )));
        manifests.insert(label.clone(), Value::Object(part.manifest.all.clone()));
    }
    if !shared.is_empty() {
        combined.warnings.push(format!(
            "strategies in more than one folder are shown once per folder, labelled with their sweep: {}",
            shared.iter().cloned().collect::<Vec<_>>().join(", ")
        ));
    }

    let mut all = Map::new();
    all.insert("name".into(), Value::String(labels.join(" + ")));
    all.insert("sweeps".into(), Value::Array(sweeps));
    for key in MUST_AGREE {
        if let Some(v) = first.manifest.all.get(key) {
            all.insert(key.into(), v.clone());
        }
    }
    all.insert("manifests".into(), Value::Object(manifests));
    let description = parts
        .iter()
        .zip(&labels)
        .map(|(p, l)| format!("{l}: {}", p.manifest.sweep.description))
        .collect::<Vec<_>>()
        .join(" · ");
    // The other keys are the first folder's (the ones that must agree are equal).
    combined.manifest = Manifest {
        sweep: SweepManifest {
            name: labels.join(" + "),
            description: format!("{} folders combined. {description}", parts.len()),
            strategies: combined.strategies.clone(),
            ..first.manifest.sweep.clone()
        },
        all,
    };
    Ok(combined)
}

/// A short, distinct label per folder: the sweep's name, or the folder's path when two sweeps
/// share a name.
fn sweep_labels(parts: &[Results]) -> Vec<String> {
    let names: Vec<&str> = parts
        .iter()
        .map(|p| p.manifest.sweep.name.as_str())
        .collect();
    parts
        .iter()
        .map(|p| {
            let name = p.manifest.sweep.name.as_str();
            if names.iter().filter(|n| **n == name).count() > 1 {
                p.dir.display().to_string()
            } else {
                name.to_owned()
            }
        })
        .collect()
}

/// Refuses two folders whose trials ran on different problems.
fn check_agree(a: &Results, b: &Results) -> Result<(), ReportError> {
    let refuse = |what: &str, left: String, right: String| {
        ReportError::Combine {
        problem: format!(
            "{} and {} cannot share one report: their {what} differ ({} has {left}; {} has {right}). \
             Report them separately, or rerun one sweep with the other's {what}.",
            a.dir.display(),
            b.dir.display(),
            a.dir.display(),
            b.dir.display()
        ),
    }
    };
    let boxes = |r: &Results| -> Vec<String> {
        let mut v: Vec<String> = r
            .lockboxes
            .iter()
            .map(|l| match l.joints {
                Some(n) => format!("{} ({}, {n} joints)", l.name, l.family),
                None => format!("{} ({})", l.name, l.family),
            })
            .collect();
        v.sort();
        v
    };
    let (ba, bb) = (boxes(a), boxes(b));
    if ba != bb {
        return Err(refuse("lockboxes", ba.join(", "), bb.join(", ")));
    }
    let priors = |r: &Results| -> Vec<String> {
        let mut v = r.priors.clone();
        v.sort();
        v
    };
    let (pa, pb) = (priors(a), priors(b));
    if pa != pb {
        return Err(refuse("priors", pa.join(", "), pb.join(", ")));
    }
    for key in MUST_AGREE {
        let (va, vb) = (a.manifest.all.get(key), b.manifest.all.get(key));
        let shown = |v: Option<&Value>| v.map_or("none".to_owned(), Value::to_string);
        if va != vb {
            return Err(refuse(
                &format!("manifest key `{key}`"),
                shown(va),
                shown(vb),
            ));
        }
    }
    if a.models.is_empty() != b.models.is_empty() {
        let shown = |r: &Results| {
            if r.models.is_empty() {
                "no model axis".to_owned()
            } else {
                format!("models {}", r.models.join(", "))
            }
        };
        return Err(refuse("belief model axes", shown(a), shown(b)));
    }
    Ok(())
}
