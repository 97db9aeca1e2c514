//! Where a box's joints land on a drawing: the projection of the module doc, fitted to a
//! panel with room around it for names and labels.

/// `cos 30° / 2` and `sin 30° / 2`: how far one unit of depth moves a point right and up.
const DEPTH_X: f64 = 0.433_012_701_892_219_3;
const DEPTH_Y: f64 = 0.25;

/// A location's point on paper, `y` up: a 3-D point in the cabinet projection, a 2-D one as
/// it is. Fewer than two coordinates count as zeros.
pub(crate) fn project(location: &[f64]) -> (f64, f64) {
    let at = |i: usize| location.get(i).copied().unwrap_or(0.0);
    let z = at(2);
    (at(0) + DEPTH_X * z, at(1) + DEPTH_Y * z)
}

/// A panel of `width` × `height` pixels with the joints' points fitted inside a margin.
#[derive(Clone, Debug)]
pub(crate) struct Panel {
    /// The joints' centres in pixels, `y` down.
    pub(crate) points: Vec<(f64, f64)>,
    /// The panel's height in pixels (its width is the one asked for).
    pub(crate) height: f64,
}

impl Panel {
    /// Fits `locations` into a `width`-pixel-wide panel, keeping the aspect ratio; the height
    /// follows the box's shape, between `width / 3` (a row of joints) and `width`.
    pub(crate) fn fit(locations: &[Vec<f64>], width: f64, margin: f64) -> Panel {
        let paper: Vec<(f64, f64)> = locations.iter().map(|l| project(l)).collect();
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in &paper {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if paper.is_empty() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let inner = width - 2.0 * margin;
        let span_x = (x1 - x0).max(1e-9);
        let span_y = y1 - y0;
        // One scale for both axes, so distances on the drawing are the box's.
        let scale = if span_y > span_x {
            inner / span_y
        } else {
            inner / span_x
        };
        let drawn_h = span_y * scale;
        let height = (drawn_h + 2.0 * margin).clamp(width / 3.0, width);
        let left = margin + (inner - (x1 - x0) * scale) / 2.0;
        let top = (height - drawn_h) / 2.0;
        let points = paper
            .iter()
            .map(|&(x, y)| (left + (x - x0) * scale, top + (y1 - y) * scale))
            .collect();
        Panel { points, height }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_recedes_up_and_right_at_half_scale() {
        assert_eq!(project(&[1.0, 2.0]), (1.0, 2.0));
        let (x, y) = project(&[0.0, 0.0, 2.0]);
        // Two units deep: one unit along 30°, (cos 30°, sin 30°) = (0.866…, 0.5).
        assert!((x - 0.866_025_403_784_438_6).abs() < 1e-12 && (y - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_row_of_joints_is_centred_with_y_down() {
        let row: Vec<Vec<f64>> = (0..3).map(|i| vec![i as f64, 0.0]).collect();
        let panel = Panel::fit(&row, 300.0, 50.0);
        assert_eq!(panel.height, 100.0);
        assert_eq!(panel.points, [(50.0, 50.0), (150.0, 50.0), (250.0, 50.0)]);
        // A column: y up on the box is up on the page (smaller pixel y).
        let column = vec![vec![0.0, 0.0], vec![0.0, 1.0]];
        let panel = Panel::fit(&column, 300.0, 50.0);
        assert_eq!(panel.height, 300.0);
        assert_eq!(panel.points, [(150.0, 250.0), (150.0, 50.0)]);
    }
}
