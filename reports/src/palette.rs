//! One colour per strategy, the same in every figure and table of a report.
//!
//! A bound (a policy given the ground truth, like the oracle: `role` `bound` in trials.csv) is
//! drawn grey and dashed, whatever its name.

use plotters::style::RGBColor;

/// Okabe–Ito colours (distinguishable with the common colour-vision deficiencies; its yellow
/// is left out, unreadable on white), then darker extras. Past the end colours repeat dashed.
const COLOURS: [RGBColor; 10] = [
    RGBColor(0x00, 0x72, 0xB2), // blue
    RGBColor(0xD5, 0x5E, 0x00), // vermillion
    RGBColor(0x00, 0x9E, 0x73), // bluish green
    RGBColor(0xCC, 0x79, 0xA7), // reddish purple
    RGBColor(0xE6, 0x9F, 0x00), // orange
    RGBColor(0x56, 0xB4, 0xE9), // sky blue
    RGBColor(0x8C, 0x56, 0x4B), // brown
    RGBColor(0x6A, 0x3D, 0x9A), // dark purple
    RGBColor(0x9A, 0x8C, 0x00), // olive
    RGBColor(0x00, 0x00, 0x00), // black
];

const BOUND_COLOUR: RGBColor = RGBColor(0x70, 0x70, 0x70);

/// The other strategies behind a small multiple's panel.
const REFERENCE_COLOUR: RGBColor = RGBColor(0xc4, 0xc4, 0xc4);

/// How one strategy is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrategyStyle {
    /// Line, band and point colour.
    pub colour: RGBColor,
    /// Whether its line is dashed (a bound, and colours reused past the palette's end).
    pub dashed: bool,
    /// Whether it is a bound: a reference line for steps to open, not ranked there.
    pub bound: bool,
}

impl StrategyStyle {
    /// The colour as CSS hex, for the HTML table.
    pub fn css(&self) -> String {
        let RGBColor(r, g, b) = self.colour;
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}

/// The styles of all strategies of a report, fixed by their order in the sweep.
#[derive(Clone, Debug)]
pub struct Palette {
    styles: Vec<(String, StrategyStyle)>,
}

impl Palette {
    /// Assigns colours in the given order (the manifest's), the `bounds` aside.
    pub fn new(strategies: &[String], bounds: &[String]) -> Palette {
        let mut next = 0;
        let styles = strategies
            .iter()
            .map(|name| {
                let style = if bounds.contains(name) {
                    StrategyStyle {
                        colour: BOUND_COLOUR,
                        dashed: true,
                        bound: true,
                    }
                } else {
                    let style = StrategyStyle {
                        colour: COLOURS[next % COLOURS.len()],
                        dashed: next >= COLOURS.len(),
                        bound: false,
                    };
                    next += 1;
                    style
                };
                (name.clone(), style)
            })
            .collect();
        Palette { styles }
    }

    /// This palette with every strategy but `strategy` drawn as a plain light-grey reference:
    /// the palette of one panel of a small multiple.
    pub fn highlight(&self, strategy: &str) -> Palette {
        let styles = self
            .styles
            .iter()
            .map(|(name, style)| {
                let style = if name == strategy {
                    *style
                } else {
                    StrategyStyle {
                        colour: REFERENCE_COLOUR,
                        dashed: false,
                        bound: style.bound,
                    }
                };
                (name.clone(), style)
            })
            .collect();
        Palette { styles }
    }

    /// The style of a strategy; one the palette never saw gets black (it cannot happen in a
    /// report, whose palette is built from every strategy in the files).
    pub fn style(&self, strategy: &str) -> StrategyStyle {
        self.styles
            .iter()
            .find(|(name, _)| name == strategy)
            .map_or(
                StrategyStyle {
                    colour: RGBColor(0, 0, 0),
                    dashed: false,
                    bound: false,
                },
                |(_, s)| *s,
            )
    }
}
