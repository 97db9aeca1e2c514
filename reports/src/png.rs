//! PNG copies of the SVG figures, rendered with resvg and a sans-serif font found on the system.
//!
//! No font is shipped: the figures name `sans-serif`, and resvg maps it to the first of
//! DejaVu Sans, Liberation Sans, Noto Sans, Arial or Helvetica that the system has (Debian's
//! `fonts-dejavu-core` gives the first; [`PngRenderer::font`] says which was used). Without any
//! of them the export is refused with what to install, rather than writing PNGs without text.
//! A figure sized in inches (a paper figure) is rendered at 300 dpi; a screen figure at twice
//! its pixel size.

use std::sync::Arc;

use resvg::tiny_skia;
use resvg::usvg;
use usvg::fontdb;

use crate::error::ReportError;

/// The sans-serif families tried, in order.
const SANS: [&str; 5] = [
    "DejaVu Sans",
    "Liberation Sans",
    "Noto Sans",
    "Arial",
    "Helvetica",
];

/// Dots per inch of a figure sized in inches.
pub const PRINT_DPI: f32 = 300.0;

/// Scale of a figure sized in pixels.
const SCREEN_SCALE: f32 = 2.0;

/// Renders SVG documents to PNG with one font database, loaded once.
pub struct PngRenderer {
    resolver: usvg::FontdbResolver,
    font: String,
}

impl PngRenderer {
    /// Loads the system's fonts and picks the sans-serif one; an error says what to install.
    pub fn new() -> Result<PngRenderer, ReportError> {
        let mut db = fontdb::Database::new();
        db.load_system_fonts();
        let has = |family: &str| {
            db.faces()
                .any(|f| f.families.iter().any(|(name, _)| name == family))
        };
        let font = SANS
            .iter()
            .find(|f| has(f))
            .ok_or_else(|| ReportError::Png {
                figure: "(all)".into(),
                problem: format!(
                    "no sans-serif font found on this system (looked for {}); install one, e.g. \
                     `apt-get install fonts-dejavu-core`, or leave out --png",
                    SANS.join(", ")
                ),
            })?
            .to_string();
        db.set_sans_serif_family(font.clone());
        let db = Arc::new(db);
        Ok(PngRenderer {
            resolver: usvg::FontdbResolver::new(move || db),
            font,
        })
    }

    /// The font family that stands for `sans-serif`.
    pub fn font(&self) -> &str {
        &self.font
    }

    /// The PNG of one SVG document; `figure` names it in an error.
    pub fn render(&self, svg: &str, figure: &str) -> Result<Vec<u8>, ReportError> {
        let fail = |problem: String| ReportError::Png {
            figure: figure.to_owned(),
            problem,
        };
        let in_inches = svg
            .find("<svg ")
            .and_then(|i| svg[i..].split('>').next())
            .is_some_and(|tag| tag.contains("in\""));
        let options = usvg::Options {
            dpi: if in_inches { PRINT_DPI } else { 96.0 },
            font_family: self.font.clone(),
            ..usvg::Options::default()
        };
        let resolvers = usvg::Resolvers {
            font: &self.resolver,
            ..usvg::Resolvers::default()
        };
        let tree = usvg::Tree::from_str(svg, &options, &resolvers)
            .map_err(|e| fail(format!("not a readable SVG: {e}")))?;
        let scale = if in_inches { 1.0 } else { SCREEN_SCALE };
        let size = tree.size();
        let (w, h) = (
            (size.width() * scale).ceil() as u32,
            (size.height() * scale).ceil() as u32,
        );
        let mut pixmap = tiny_skia::Pixmap::new(w, h)
            .ok_or_else(|| fail(format!("cannot make a {w} × {h} image")))?;
        pixmap.fill(tiny_skia::Color::WHITE);
        resvg::render(
            &tree,
            tiny_skia::Transform::from_scale(scale, scale),
            &mut pixmap.as_mut(),
        );
        pixmap
            .encode_png()
            .map_err(|e| fail(format!("cannot encode the PNG: {e}")))
    }
}
