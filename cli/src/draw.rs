//! `lockbox draw LAYOUT…`: each layout as a graph of who locks whom (SVG, optionally PNG), and
//! all of them on one page; also the layouts a results folder's report draws.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use lockbox::layout::{JointKind, Layout};
use lockbox_reports::structure::{self, BoxGraph, GraphJoint, GraphRule};

use crate::guard::{self, Kind};

/// Draw lockbox layouts as graphs: joints at their locations, an arrow from each locker to its
/// target labelled with the locker's interval, AND-groups, latches and noise marked.
///
/// Writes DIR/<name>.svg for each layout and DIR/index.html with all of them; 3-D locations
/// are drawn in cabinet projection (reports/README.md, "The box as a graph").
#[derive(clap::Args)]
pub struct Args {
    /// Layout files (`*.toml`), e.g. lockboxes/*.toml.
    #[arg(required = true)]
    layouts: Vec<PathBuf>,
    /// Where to write the drawings; an earlier drawing there is replaced.
    #[arg(long, value_name = "DIR", default_value = "out/draw")]
    out: PathBuf,
    /// Also save each drawing as PNG (resvg; needs a sans-serif font, as `report --png`).
    #[arg(long)]
    png: bool,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    guard::check_folder("--out", &args.out, Kind::Report)?;
    let inputs: Vec<&Path> = args.layouts.iter().map(PathBuf::as_path).collect();
    for input in &inputs {
        guard::check_not_input("--out", &args.out, &[input])?;
    }
    let graphs = args
        .layouts
        .iter()
        .map(|path| Ok(box_graph(&Layout::load(path)?)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let drawn = structure::write_drawings(&graphs, &args.out, &inputs, args.png)?;
    for (graph, figure) in graphs.iter().zip(&drawn.figures) {
        outln!(
            "{}: {} joints, {} rules → {}",
            graph.name,
            graph.joints.len(),
            graph.rules.len(),
            figure.display()
        );
    }
    if let Some(font) = &drawn.png_font {
        errln!("png: every drawing also as PNG, text in {font} (found on this system)");
    }
    outln!("draw: {}", drawn.index_html.display());
    Ok(ExitCode::SUCCESS)
}

/// A layout as the drawing needs it: joints, rules, the noise that is not zero.
pub fn box_graph(layout: &Layout) -> BoxGraph {
    let goals = layout.goals();
    let start = layout.initial_config();
    let joints = layout
        .joints()
        .iter()
        .enumerate()
        .map(|(j, joint)| GraphJoint {
            name: joint.info.name.clone(),
            kind: match joint.info.kind {
                JointKind::Revolute => structure::JointKind::Revolute,
                JointKind::Prismatic => structure::JointKind::Prismatic,
            },
            location: joint.info.location.coordinates().to_vec(),
            goal: goals.contains(&j),
            starts_open: start.is_open(j),
        })
        .collect();
    let rules = layout
        .rules()
        .iter()
        .map(|rule| GraphRule {
            locker: rule.locker,
            target: rule.target,
            interval: rule.interval,
            probability: rule.probability,
            block_at: rule.block_at,
            group: rule.group,
        })
        .collect();
    let noise = layout.noise();
    let f = &noise.failure;
    let noise = [
        ("false_locked", noise.false_locked),
        ("false_free", noise.false_free),
        ("approach failure", f.approach),
        ("grasp failure", f.grasp),
        ("actuate failure", f.actuate),
        ("release failure", f.release),
        ("retract failure", f.retract),
    ]
    .into_iter()
    .filter(|(_, p)| *p > 0.0)
    .map(|(name, p)| (name.to_owned(), p))
    .collect();
    BoxGraph {
        name: layout.name().to_owned(),
        description: layout.description().to_owned(),
        joints,
        rules,
        noise,
    }
}

/// The layouts of the lockboxes a results folder ran, found through its manifest's `path`s
/// (as written, relative to where the sweep ran, else to the folder's parent's parent, the
/// repository of `out/<sweep>/`); a lockbox whose layout cannot be found or read is left out,
/// with why in the returned notes.
pub fn results_layouts(dirs: &[&Path]) -> (Vec<BoxGraph>, Vec<String>) {
    let mut graphs: Vec<BoxGraph> = Vec::new();
    let mut notes = Vec::new();
    for dir in dirs {
        let manifest = dir.join("manifest.json");
        let Ok(text) = std::fs::read_to_string(&manifest) else {
            continue;
        };
        let Ok(value) = serde_json::from_str::<serde_json::Value>(&text) else {
            continue;
        };
        for lockbox in value["lockboxes"].as_array().into_iter().flatten() {
            let name = lockbox["name"].as_str().unwrap_or("?");
            if graphs.iter().any(|g| g.name == name) {
                continue;
            }
            let Some(path) = lockbox["path"].as_str() else {
                notes.push(format!(
                    "lockbox {name}: {} gives no layout path, so it is not drawn",
                    manifest.display()
                ));
                continue;
            };
            let candidates = [PathBuf::from(path), dir.join("..").join("..").join(path)];
            let Some(found) = candidates.iter().find(|p| p.is_file()) else {
                notes.push(format!(
                    "lockbox {name}: its layout {path} (from {}) is not found from here; run the \
                     report where the sweep ran to draw it",
                    manifest.display()
                ));
                continue;
            };
            match Layout::load(found).with_context(|| format!("lockbox {name}")) {
                Ok(layout) if layout.name() == name => graphs.push(box_graph(&layout)),
                Ok(layout) => notes.push(format!(
                    "lockbox {name}: {} is now the layout {:?}, so it is not drawn",
                    found.display(),
                    layout.name()
                )),
                Err(err) => notes.push(format!("{err:#}; it is not drawn")),
            }
        }
    }
    (graphs, notes)
}
