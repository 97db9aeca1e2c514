//! The box as an SVG graph: joints at their locations, an arrow from each locker to its target
//! labelled with the locker's interval, AND-groups meeting in one junction, latches, partial
//! blocks and noise marked; or, given learned edge weights, what a belief holds instead of the
//! rules.
//!
//! Drawn by hand rather than with plotters: a graph has no axes, and every element carries
//! `data-` attributes naming its joints (and an edge its weight), which tests and the
//! explorer's script read back.

use std::fmt::Write as _;

use super::canvas::Panel;
use super::learned::EdgeWeights;
use super::{BoxGraph, GraphRule, JointKind};
use crate::html::escape;

/// Radius of a joint's mark, in pixels.
const R: f64 = 14.0;
/// How far an arrow bows out of the straight line, as a fraction of its length: arrows both
/// ways between two joints bow to opposite sides, and an arrow along a row of joints clears
/// the joints between.
const BEND: f64 = 0.22;
const TRUE_EDGE: &str = "#0072B2";
const FALSE_EDGE: &str = "#D55E00";
const OPEN_FILL: &str = "#ffe49a";
const RULE_STROKE: &str = "#333333";
/// False edges lighter than this are not drawn: under a uniform prior every edge of a 5-joint
/// box starts at 1/6, and drawing them all hides what was learned. A true edge is always drawn
/// (dashed when missed).
pub(crate) const MIN_WEIGHT: f64 = 0.2;

/// What to draw on top of the box: its state at one step, or learned edges instead of rules.
#[derive(Clone, Debug)]
pub struct BoxState<'a> {
    /// Which joints are open; `None`: as the box starts.
    pub open: Option<&'a [bool]>,
    /// The joint acted on, ringed, with what came of it (e.g. "locked").
    pub acted: Option<(usize, String)>,
    /// Draw these edges (a belief's) instead of the lock rules, true edges outlined.
    pub edges: Option<&'a EdgeWeights>,
    /// A line above the graph (default: the box's name).
    pub title: Option<String>,
    /// The drawing's width in pixels.
    pub width: f64,
    /// Whether to add the key to the marks under the graph.
    pub legend: bool,
    /// Whether to give every joint a hidden red ring (class `acted`), for a page's script to
    /// show on the joint acted on.
    pub rings: bool,
}

impl Default for BoxState<'_> {
    fn default() -> Self {
        BoxState {
            open: None,
            acted: None,
            edges: None,
            title: None,
            width: 460.0,
            legend: true,
            rings: false,
        }
    }
}

type Point = (f64, f64);

fn lerp(a: Point, b: Point, t: f64) -> Point {
    (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t)
}

fn towards(from: Point, to: Point, distance: f64) -> Point {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = (dx * dx + dy * dy).sqrt().max(1e-9);
    (from.0 + dx / len * distance, from.1 + dy / len * distance)
}

/// The control point of a curve from `a` to `b` bowed to its left by `bend` of its length.
fn control(a: Point, b: Point, bend: f64) -> Point {
    let mid = lerp(a, b, 0.5);
    (mid.0 + bend * (b.1 - a.1), mid.1 - bend * (b.0 - a.0))
}

/// A curve from the edge of the mark at `a` to the edge of the mark at `b` (short by `gap_b`
/// there), as an SVG path, with its midpoint and the direction it arrives in.
fn curve(a: Point, b: Point, bend: f64, gap_a: f64, gap_b: f64) -> (String, Point, Point, Point) {
    let c = control(a, b, bend);
    let start = towards(a, c, gap_a);
    let end = towards(b, c, gap_b);
    let mid = lerp(lerp(start, c, 0.5), lerp(c, end, 0.5), 0.5);
    (
        format!(
            "M{:.1},{:.1} Q{:.1},{:.1} {:.1},{:.1}",
            start.0, start.1, c.0, c.1, end.0, end.1
        ),
        mid,
        c,
        end,
    )
}

/// An arrowhead with its tip at `tip`, pointing away from `from`.
fn arrowhead(from: Point, tip: Point, size: f64, colour: &str) -> String {
    let (dx, dy) = (tip.0 - from.0, tip.1 - from.1);
    let len = (dx * dx + dy * dy).sqrt().max(1e-9);
    let (ux, uy) = (dx / len, dy / len);
    let base = (tip.0 - ux * size, tip.1 - uy * size);
    let (px, py) = (-uy * size * 0.45, ux * size * 0.45);
    format!(
        "<path d=\"M{:.1},{:.1} L{:.1},{:.1} L{:.1},{:.1} Z\" fill=\"{colour}\"/>",
        tip.0,
        tip.1,
        base.0 + px,
        base.1 + py,
        base.0 - px,
        base.1 - py
    )
}

fn number(x: f64) -> String {
    // Layout intervals are short decimals: 45, 20, 0.5.
    let rounded = (x * 1000.0).round() / 1000.0;
    format!("{rounded}")
}

/// A rule's label: the locker's interval in its units, then a latch's probability and a
/// partial block's stop.
fn rule_label(graph: &BoxGraph, rule: &GraphRule) -> String {
    let unit = graph.unit(rule.locker);
    let mut label = format!(
        "{}–{}{unit}",
        number(rule.interval.0),
        number(rule.interval.1)
    );
    if rule.probability < 1.0 {
        let _ = write!(label, " · latch p {}", number(rule.probability));
    }
    if let Some(at) = rule.block_at {
        let _ = write!(
            label,
            " · stops at {}{}",
            number(at),
            graph.unit(rule.target)
        );
    }
    label
}

fn label_text(svg: &mut String, at: Point, text: &str, class: &str) {
    placed_text(svg, at, "middle", text, class);
}

fn placed_text(svg: &mut String, at: Point, anchor: &str, text: &str, class: &str) {
    let _ = writeln!(
        svg,
        "<text class=\"{class}\" x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"{anchor}\" \
         dominant-baseline=\"middle\" font-size=\"10\" fill=\"#222\" stroke=\"#fff\" \
         stroke-width=\"3\" paint-order=\"stroke\">{}</text>",
        at.0,
        at.1,
        escape(text)
    );
}

/// A curve's label beside it, on the outside of its bow, so that the curve does not run
/// through the text and the two arrows of a pair put their labels on either side.
fn curve_label(svg: &mut String, a: Point, b: Point, mid: Point, text: &str) {
    let c = control(a, b, 1.0);
    let chord_mid = lerp(a, b, 0.5);
    let (nx, ny) = (c.0 - chord_mid.0, c.1 - chord_mid.1);
    let len = (nx * nx + ny * ny).sqrt().max(1e-9);
    let (nx, ny) = (nx / len, ny / len);
    let at = (mid.0 + nx * 5.0, mid.1 + ny * 9.0);
    let anchor = if nx > 0.35 {
        "start"
    } else if nx < -0.35 {
        "end"
    } else {
        "middle"
    };
    placed_text(svg, at, anchor, text, "interval");
}

/// The lock rules as arrows; an AND-group's rules meet in one junction with one arrow on.
fn rules_svg(svg: &mut String, graph: &BoxGraph, points: &[Point]) {
    let name = |j: usize| escape(&graph.joints[j].name);
    for (i, rule) in graph.rules.iter().enumerate() {
        if rule.group.is_some() {
            continue;
        }
        let dashed = if rule.probability < 1.0 {
            " stroke-dasharray=\"5 3\""
        } else {
            ""
        };
        let (path, mid, c, end) = curve(
            points[rule.locker],
            points[rule.target],
            BEND,
            R + 2.0,
            R + 3.0,
        );
        let _ = writeln!(
            svg,
            "<g class=\"rule\" data-rule=\"{i}\" data-locker=\"{}\" data-target=\"{}\">\
             <path d=\"{path}\" fill=\"none\" stroke=\"{RULE_STROKE}\" stroke-width=\"1.6\"{dashed}/>{}",
            name(rule.locker),
            name(rule.target),
            arrowhead(c, end, 8.0, RULE_STROKE)
        );
        curve_label(
            svg,
            points[rule.locker],
            points[rule.target],
            mid,
            &rule_label(graph, rule),
        );
        svg.push_str("</g>\n");
    }
    let mut groups: Vec<usize> = graph.rules.iter().filter_map(|r| r.group).collect();
    groups.sort_unstable();
    groups.dedup();
    for g in groups {
        let members: Vec<(usize, &GraphRule)> = graph
            .rules
            .iter()
            .enumerate()
            .filter(|(_, r)| r.group == Some(g))
            .collect();
        let target = members[0].1.target;
        let t = points[target];
        let n = members.len() as f64;
        let m = members.iter().fold((0.0, 0.0), |acc, (_, r)| {
            let p = points[r.locker];
            (acc.0 + p.0 / n, acc.1 + p.1 / n)
        });
        // The junction sits part way from the target towards its lockers, bowed to the side
        // so that lockers in a row with the target do not hide behind each other.
        let j = control(t, lerp(t, m, 0.9), -0.45);
        let lockers: Vec<String> = members.iter().map(|(_, r)| name(r.locker)).collect();
        let _ = writeln!(
            svg,
            "<g class=\"group\" data-target=\"{}\" data-lockers=\"{}\">",
            name(target),
            lockers.join(" ")
        );
        for (i, rule) in &members {
            let (path, mid, _, _) = curve(points[rule.locker], j, BEND * 0.5, R + 2.0, 9.0);
            let _ = writeln!(
                svg,
                "<g class=\"rule\" data-rule=\"{i}\" data-locker=\"{}\" data-target=\"{}\">\
                 <path d=\"{path}\" fill=\"none\" stroke=\"{RULE_STROKE}\" stroke-width=\"1.6\"/>",
                name(rule.locker),
                name(rule.target)
            );
            curve_label(svg, points[rule.locker], j, mid, &rule_label(graph, rule));
            svg.push_str("</g>\n");
        }
        let (path, _, c, end) = curve(j, t, 0.0, 9.0, R + 3.0);
        let _ = writeln!(
            svg,
            "<path d=\"{path}\" fill=\"none\" stroke=\"{RULE_STROKE}\" stroke-width=\"2.2\"/>{}\
             <rect x=\"{:.1}\" y=\"{:.1}\" width=\"30\" height=\"16\" rx=\"4\" fill=\"#fff\" \
             stroke=\"{RULE_STROKE}\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" \
             dominant-baseline=\"middle\" font-size=\"9\" font-weight=\"bold\">AND</text></g>",
            arrowhead(c, end, 8.0, RULE_STROKE),
            j.0 - 15.0,
            j.1 - 8.0,
            j.0,
            j.1 + 0.5
        );
    }
}

/// Learned edges: every locker → target weight above [`MIN_WEIGHT`], width by weight; true
/// edges blue and outlined (dashed outline when the weight is under ½: missed), others
/// vermillion (false). A joint locking itself is a loop above it.
fn edges_svg(svg: &mut String, graph: &BoxGraph, points: &[Point], edges: &EdgeWeights) {
    let n = graph.joints.len();
    let name = |j: usize| escape(&graph.joints[j].name);
    for target in 0..n {
        let truth = graph.lockers(target);
        for locker in 0..n {
            let w = edges.weight(locker, target);
            let is_true = truth.contains(&locker);
            if w < MIN_WEIGHT && !is_true {
                continue;
            }
            let width = 0.6 + 6.0 * w;
            let colour = if is_true { TRUE_EDGE } else { FALSE_EDGE };
            let (path, c, end) = if locker == target {
                let p = points[target];
                let d = format!(
                    "M{:.1},{:.1} C{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}",
                    p.0 - 6.0,
                    p.1 - R,
                    p.0 - 22.0,
                    p.1 - R - 30.0,
                    p.0 + 22.0,
                    p.1 - R - 30.0,
                    p.0 + 6.0,
                    p.1 - R - 2.0
                );
                (d, (p.0 + 20.0, p.1 - R - 26.0), (p.0 + 6.0, p.1 - R - 2.0))
            } else {
                let (d, _, c, end) = curve(points[locker], points[target], BEND, R + 2.0, R + 3.0);
                (d, c, end)
            };
            let kind = match (is_true, w >= 0.5) {
                (true, true) => "learned",
                (true, false) => "missed",
                (false, _) => "false",
            };
            let _ = write!(
                svg,
                "<g class=\"edge {kind}\" data-locker=\"{}\" data-target=\"{}\" data-weight=\"{w}\" \
                 data-true=\"{is_true}\">",
                name(locker),
                name(target)
            );
            if is_true {
                let dash = if kind == "missed" {
                    " stroke-dasharray=\"4 3\""
                } else {
                    ""
                };
                let _ = write!(
                    svg,
                    "<path d=\"{path}\" fill=\"none\" stroke=\"#111\" stroke-width=\"{:.2}\"{dash}/>",
                    width + 3.0
                );
                let _ = write!(
                    svg,
                    "<path d=\"{path}\" fill=\"none\" stroke=\"#fff\" stroke-width=\"{:.2}\"/>",
                    width + 1.0
                );
            }
            let opacity = 0.35 + 0.65 * w.min(1.0);
            let _ = writeln!(
                svg,
                "<path d=\"{path}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{width:.2}\" \
                 stroke-opacity=\"{opacity:.2}\"/>{}<title>{} → {}: {:.3}</title></g>",
                arrowhead(c, end, 5.0 + 2.0 * w, colour),
                name(locker),
                name(target),
                w
            );
        }
    }
}

/// The joints: a circle (revolute) or rounded square (prismatic), filled when open, ringed
/// twice when a goal, and ringed in red when just acted on.
fn joints_svg(svg: &mut String, graph: &BoxGraph, points: &[Point], state: &BoxState) {
    for (j, joint) in graph.joints.iter().enumerate() {
        let (x, y) = points[j];
        let open = state.open.map_or(joint.starts_open, |o| o[j]);
        let fill = if open { OPEN_FILL } else { "#ffffff" };
        let _ = write!(
            svg,
            "<g class=\"joint\" data-joint=\"{}\" data-index=\"{j}\" data-open=\"{open}\" \
             data-goal=\"{}\" data-kind=\"{}\">",
            escape(&joint.name),
            joint.goal,
            match joint.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            }
        );
        let shape = |r: f64, extra: &str| match joint.kind {
            JointKind::Revolute => {
                format!("<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"{r:.1}\" {extra}/>")
            }
            JointKind::Prismatic => format!(
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" rx=\"4\" {extra}/>",
                x - r,
                y - r,
                2.0 * r,
                2.0 * r
            ),
        };
        let acted = state.acted.as_ref().is_some_and(|(a, _)| *a == j);
        if acted || state.rings {
            let hidden = if acted { "" } else { "visibility=\"hidden\" " };
            svg.push_str(&shape(
                R + 8.0,
                &format!(
                    "class=\"acted\" {hidden}fill=\"none\" stroke=\"#c00\" stroke-width=\"3\""
                ),
            ));
        }
        if joint.goal {
            svg.push_str(&shape(
                R + 4.0,
                "fill=\"none\" stroke=\"#111\" stroke-width=\"1.5\"",
            ));
        }
        svg.push_str(&shape(
            R,
            &format!("fill=\"{fill}\" stroke=\"#111\" stroke-width=\"1.8\""),
        ));
        let _ = write!(
            svg,
            "<text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\" dominant-baseline=\"middle\" \
             font-size=\"10\">{j}</text>",
            y + 0.5
        );
        let mut below = joint.name.clone();
        if joint.goal {
            below.push_str(" (goal)");
        }
        let _ = writeln!(
            svg,
            "<text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"11\" \
             font-weight=\"bold\" fill=\"#111\" stroke=\"#fff\" stroke-width=\"3\" \
             paint-order=\"stroke\">{}</text></g>",
            y + R + 16.0,
            escape(&below)
        );
        if let Some((acted, what)) = &state.acted {
            if *acted == j {
                label_text(svg, (x, y - R - 16.0), what, "outcome");
            }
        }
    }
}

/// The notes under a graph: noise, and the key to the marks.
fn notes(graph: &BoxGraph, state: &BoxState) -> Vec<String> {
    let mut lines = Vec::new();
    if !graph.noise.is_empty() {
        let parts: Vec<String> = graph
            .noise
            .iter()
            .map(|(name, p)| format!("{name} {}", number(*p)))
            .collect();
        lines.push(format!("⚠ noisy robot: {}", parts.join(", ")));
    }
    if state.legend {
        lines.push("○ revolute  ▢ prismatic  ◎ goal  yellow: open  joint number inside".to_owned());
        if state.edges.is_some() {
            lines.push(
                "width: mean posterior that the locker locks the target · blue outlined: true \
                 edge · dashed outline: true edge under ½ (missed) · vermillion: false edge \
                 (drawn from 0.2)"
                    .to_owned(),
            );
        } else {
            lines.push(
                "arrow locker → target: locked while the locker is in the interval · AND: all \
                 of the group must hold · dashed: latch"
                    .to_owned(),
            );
        }
    }
    lines
}

/// One box drawn as a standalone SVG document (inline-able in HTML: it defines no ids).
pub fn draw_box(graph: &BoxGraph, state: &BoxState) -> String {
    let locations: Vec<Vec<f64>> = graph.joints.iter().map(|j| j.location.clone()).collect();
    let margin = 48.0;
    let panel = Panel::fit(&locations, state.width, margin);
    let title_h = 22.0;
    let lines = notes(graph, state);
    // Roughly 6 px per character at 10 px: long notes wrap onto more lines.
    let per_line = ((state.width - 16.0) / 5.6).max(20.0) as usize;
    let wrapped: Vec<String> = lines.iter().flat_map(|l| wrap(l, per_line)).collect();
    let height = title_h + panel.height + 14.0 * wrapped.len() as f64 + 6.0;
    let points: Vec<Point> = panel
        .points
        .iter()
        .map(|&(x, y)| (x, y + title_h))
        .collect();
    let title = state.title.clone().unwrap_or_else(|| graph.name.clone());
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"box-graph\" data-lockbox=\"{}\" \
         width=\"{w:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {w:.0} {height:.0}\" \
         font-family=\"sans-serif\" role=\"img\" aria-label=\"{}\">\
         <rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>",
        escape(&graph.name),
        escape(&title),
        w = state.width
    );
    let _ = writeln!(
        svg,
        "<text x=\"8\" y=\"15\" font-size=\"13\" font-weight=\"bold\">{}</text>",
        escape(&title)
    );
    match state.edges {
        Some(edges) => edges_svg(&mut svg, graph, &points, edges),
        None => rules_svg(&mut svg, graph, &points),
    }
    joints_svg(&mut svg, graph, &points, state);
    for (i, line) in wrapped.iter().enumerate() {
        let _ = writeln!(
            svg,
            "<text class=\"note\" x=\"8\" y=\"{:.1}\" font-size=\"10\" fill=\"#444\">{}</text>",
            title_h + panel.height + 12.0 + 14.0 * i as f64,
            escape(line)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

/// Splits `line` at spaces into pieces of at most about `width` characters.
fn wrap(line: &str, width: usize) -> Vec<String> {
    let mut out = vec![String::new()];
    for word in line.split(' ') {
        let last = out.last_mut().expect("one line at least");
        if !last.is_empty() && last.chars().count() + word.chars().count() + 1 > width {
            out.push(word.to_owned());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    out
}

/// Several boxes on one HTML page, each drawn as [`draw_box`] does, with its description.
pub fn draw_sheet(graphs: &[BoxGraph]) -> String {
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>lockboxes</title>\n<style>body{font-family:sans-serif;margin:1em}\
         figure{display:inline-block;vertical-align:top;margin:0 1em 1em 0;max-width:470px}\
         figcaption{font-size:12px;color:#444}</style>\n</head>\n<body>\n<h1>lockboxes</h1>\n",
    );
    for graph in graphs {
        let state = BoxState::default();
        let _ = writeln!(
            html,
            "<figure>{}<figcaption>{}</figcaption></figure>",
            super::inline(&draw_box(graph, &state)),
            escape(&graph.description)
        );
    }
    html.push_str("</body>\n</html>\n");
    html
}

#[cfg(test)]
mod tests {
    use super::super::test_boxes::either_5;
    use super::*;

    #[test]
    fn every_joint_and_rule_is_drawn_once_and_the_group_as_one_condition() {
        let graph = either_5();
        let svg = draw_box(&graph, &BoxState::default());
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let class = |n: &roxmltree::Node, c: &str| {
            n.attribute("class")
                .is_some_and(|k| k.split(' ').any(|x| x == c))
        };
        let joints: Vec<&str> = doc
            .descendants()
            .filter(|n| class(n, "joint"))
            .map(|n| n.attribute("data-joint").unwrap())
            .collect();
        assert_eq!(joints, ["j0", "j1", "j2", "j3", "j4"]);
        let rules: Vec<(&str, &str)> = doc
            .descendants()
            .filter(|n| class(n, "rule"))
            .map(|n| {
                (
                    n.attribute("data-locker").unwrap(),
                    n.attribute("data-target").unwrap(),
                )
            })
            .collect();
        // Ungrouped first in file order, then the group's.
        assert_eq!(
            rules,
            [
                ("j0", "j1"),
                ("j0", "j2"),
                ("j3", "j4"),
                ("j1", "j3"),
                ("j2", "j3")
            ]
        );
        let groups: Vec<_> = doc.descendants().filter(|n| class(n, "group")).collect();
        assert_eq!(groups.len(), 1);
        assert_eq!(groups[0].attribute("data-lockers"), Some("j1 j2"));
        assert!(svg.contains(">AND</text>"));
        // Intervals in the locker's unit; the goal marked.
        assert!(svg.contains(">0–45°</text>") && svg.contains(">45–90°</text>"));
        assert!(svg.contains(">j4 (goal)</text>"));
    }

    #[test]
    fn latches_blocks_and_noise_are_marked() {
        let mut graph = either_5();
        graph.rules[0].probability = 0.7;
        graph.rules[4].block_at = Some(30.0);
        graph.joints[3].kind = JointKind::Prismatic;
        graph.noise = vec![("false_locked".into(), 0.05)];
        let svg = draw_box(&graph, &BoxState::default());
        assert!(svg.contains("0–45° · latch p 0.7"), "{svg}");
        assert!(svg.contains("stops at 30°"));
        assert!(svg.contains("stroke-dasharray=\"5 3\""));
        assert!(svg.contains("noisy robot: false_locked 0.05"));
        assert!(svg.contains("data-kind=\"prismatic\""));
    }

    #[test]
    fn a_step_shows_open_joints_and_the_action() {
        let graph = either_5();
        let open = [true, false, true, false, false];
        let state = BoxState {
            open: Some(&open),
            acted: Some((2, "moved".into())),
            ..BoxState::default()
        };
        let svg = draw_box(&graph, &state);
        assert_eq!(svg.matches("data-open=\"true\"").count(), 2);
        assert!(svg.contains(">moved</text>"));
        assert!(svg.contains("stroke=\"#c00\""));
    }
}
