//! `lockbox draw`'s folder: each box as `<name>.svg` (and `.png`), all of them on one page,
//! `index.html`, written all at once like a report.

use std::path::{Path, PathBuf};

use super::svg::{draw_box, draw_sheet, BoxState};
use super::BoxGraph;
use crate::assemble::Slugs;
use crate::error::ReportError;
use crate::output::Staging;
use crate::png::PngRenderer;

/// What [`write_drawings`] wrote.
#[derive(Clone, Debug)]
pub struct Drawings {
    /// The page with every box.
    pub index_html: PathBuf,
    /// Each box's SVG, in the order given.
    pub figures: Vec<PathBuf>,
    /// With PNG copies, the font that stood for `sans-serif`.
    pub png_font: Option<String>,
}

/// Draws `graphs` into `out_dir` (replacing an earlier drawing or report there, refusing any
/// other folder and one that holds an input in `inputs`); nothing is left half-written.
pub fn write_drawings(
    graphs: &[BoxGraph],
    out_dir: &Path,
    inputs: &[&Path],
    png: bool,
) -> Result<Drawings, ReportError> {
    let staging = Staging::new(out_dir, inputs)?;
    let renderer = if png { Some(PngRenderer::new()?) } else { None };
    let mut figures = Vec::new();
    let mut slugs = Slugs::default();
    for (i, graph) in graphs.iter().enumerate() {
        // Two layouts of one name (copies in two folders) get a file each (`robot_1.svg`).
        let name = match graphs[..i].iter().any(|g| g.name == graph.name) {
            false => slugs.slug(&graph.name),
            true => slugs.slug(&format!("{}\u{0}{i}", graph.name)),
        };
        let svg = draw_box(graph, &BoxState::default());
        let file = format!("{name}.svg");
        if let Some(renderer) = &renderer {
            staging.write(&format!("{name}.png"), renderer.render(&svg, &file)?)?;
        }
        staging.write(&file, &svg)?;
        figures.push(out_dir.join(file));
    }
    staging.write("index.html", draw_sheet(graphs))?;
    let out_dir = staging.commit()?;
    Ok(Drawings {
        index_html: out_dir.join("index.html"),
        figures,
        png_font: renderer.map(|r| r.font().to_owned()),
    })
}
