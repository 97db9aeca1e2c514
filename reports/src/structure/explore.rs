//! One trial to step through: a self-contained HTML page (`lockbox explore`) with the box at
//! step `t` (open joints, the action and what was perceived), the belief at `t` as an edge
//! graph and as a joint × hypothesis heat map, the candidates' scores of the decision at `t`
//! (from `decisions.csv`, with a score's named components), and the metric curves with a
//! cursor at `t`. Keys ← → Home End and buttons step; the URL fragment `#t=5` names the step.
//!
//! The page carries its data inline as JSON and one small script: no network, no external
//! file. The box and edge drawings are drawn once by [`draw_box`] and restyled per step, so the
//! page grows with the steps only by their numbers: a belief of N joints × H hypotheses costs
//! about 6 · N · H bytes a step. Beliefs beyond [`MAX_INLINE_NUMBERS`] numbers are left out
//! (the page says so) rather than make a page too large to mail.

use std::fmt::Write as _;
use std::path::Path;

use lockbox_results::{codec, BeliefRow, DecisionRow, StepRow};
use serde_json::{json, Value};

use super::learned::EdgeWeights;
use super::svg::{draw_box, BoxState};
use super::BoxGraph;
use crate::error::ReportError;
use crate::html::escape;
use crate::load::fields::Table;

/// The most belief probabilities a page inlines (about 2.5 MB of JSON).
pub const MAX_INLINE_NUMBERS: usize = 400_000;

/// Which trial of a results folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TrialId {
    /// The `lockbox` column.
    pub lockbox: String,
    /// The `prior` column.
    pub prior: String,
    /// The `strategy` column.
    pub strategy: String,
    /// The `trial` index.
    pub trial: usize,
}

impl TrialId {
    fn matches(&self, lockbox: &str, prior: &str, strategy: &str, trial: usize) -> bool {
        self.lockbox == lockbox
            && self.prior == prior
            && self.strategy == strategy
            && self.trial == trial
    }

    fn describe(&self) -> String {
        format!(
            "lockbox {}, prior {}, strategy {}, trial {}",
            self.lockbox, self.prior, self.strategy, self.trial
        )
    }
}

/// One trial's rows from a results folder.
#[derive(Clone, Debug, Default)]
pub struct TrialTrace {
    /// `steps.csv`, `t = 0 … T`.
    pub steps: Vec<StepRow>,
    /// `beliefs.csv`, empty when the folder has none (or the trial was not traced).
    pub beliefs: Vec<BeliefRow>,
    /// `decisions.csv`, empty likewise.
    pub decisions: Vec<DecisionRow>,
    /// A fit's `choices.csv` rows of this subject's trial ([`read_choices`]): per action
    /// `(step, candidate, probability of the recorded choice)`; empty without a fit.
    pub choices: Vec<(usize, String, f64)>,
}

/// The rows of a fit's `choices.csv` (`lockbox fit --out DIR`, docs/fitting.md) for `subject`'s
/// trial `trial`: the probability each fitted candidate gave the subject's choice at each
/// recorded action. An error names the file and line of a row that does not read.
pub fn read_choices(
    path: &Path,
    subject: &str,
    trial: usize,
) -> Result<Vec<(usize, String, f64)>, ReportError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| ReportError::Read {
        path: path.to_owned(),
        cause: std::io::Error::other(e.to_string()),
    })?;
    let header = reader
        .headers()
        .map_err(|e| ReportError::Row {
            path: path.to_owned(),
            line: 1,
            problem: e.to_string(),
        })?
        .clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| ReportError::MissingColumn {
                path: path.to_owned(),
                column: name.to_owned(),
                found: header.iter().collect::<Vec<_>>().join(", "),
            })
    };
    let [s, t, st, c, p] = [
        column("subject")?,
        column("trial")?,
        column("step")?,
        column("candidate")?,
        column("probability")?,
    ];
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| ReportError::Row {
            path: path.to_owned(),
            line: e.position().map_or(0, |p| p.line()),
            problem: e.to_string(),
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let bad = |column: &str, problem: &str| ReportError::Field {
            path: path.to_owned(),
            line,
            column: column.to_owned(),
            problem: problem.to_owned(),
        };
        if &record[s] != subject || record[t].parse::<usize>().ok() != Some(trial) {
            continue;
        }
        let step = record[st]
            .parse()
            .map_err(|_| bad("step", "not a non-negative integer"))?;
        let probability =
            codec::float_from_text(&record[p]).ok_or_else(|| bad("probability", "not a number"))?;
        rows.push((step, record[c].to_owned(), probability));
    }
    Ok(rows)
}

/// Reads trial `id` of the results folder `dir`; an error names what is missing and what
/// the folder has instead.
pub fn read_trial(dir: &Path, id: &TrialId) -> Result<TrialTrace, ReportError> {
    let mut traces = read_trials(dir, std::slice::from_ref(id))?;
    Ok(traces.remove(0))
}

/// Reads the trials `ids` of the results folder `dir` in one pass over each file; an error
/// names a trial that has no rows and what the folder has instead.
pub fn read_trials(dir: &Path, ids: &[TrialId]) -> Result<Vec<TrialTrace>, ReportError> {
    let mut traces = vec![TrialTrace::default(); ids.len()];
    let find = |lockbox: &str, prior: &str, strategy: &str, trial: usize| {
        ids.iter()
            .position(|id| id.matches(lockbox, prior, strategy, trial))
    };
    let steps_path = dir.join(lockbox_results::STEPS_FILE);
    // The names the folder has, to say what it holds when a trial is not there.
    let mut seen: [Vec<String>; 3] = Default::default();
    let mut most_trials = 0;
    Table::<StepRow>::open(&steps_path)?.for_each_row(|place, row| {
        for (names, name) in seen
            .iter_mut()
            .zip([&row.lockbox, &row.prior, &row.strategy])
        {
            if names.len() < 30 && !names.contains(name) {
                names.push(name.clone());
            }
        }
        most_trials = most_trials.max(row.trial + 1);
        if let Some(i) = find(&row.lockbox, &row.prior, &row.strategy, row.trial) {
            let trace = &mut traces[i];
            if row.model.is_some() && trace.steps.iter().any(|s| s.step == row.step) {
                return Err(place.error(
                    "the sweep has a model axis: this trial exists once per model, and the \
                     explorer draws one",
                ));
            }
            trace.steps.push(row);
        }
        Ok(())
    })?;
    if let Some(i) = traces.iter().position(|t| t.steps.is_empty()) {
        let [lockboxes, priors, strategies] = &seen;
        return Err(ReportError::NoData {
            path: steps_path,
            problem: format!(
                "no rows of {}; the folder has lockboxes {}; priors {}; strategies {}; trials \
                 0 … {}",
                ids[i].describe(),
                lockboxes.join(", "),
                priors.join(", "),
                strategies.join(", "),
                most_trials.saturating_sub(1)
            ),
        });
    }
    let beliefs = dir.join(lockbox_results::BELIEFS_FILE);
    if beliefs.is_file() {
        Table::<BeliefRow>::open(&beliefs)?.for_each_row(|_, row| {
            if let Some(i) = find(&row.lockbox, &row.prior, &row.strategy, row.trial) {
                traces[i].beliefs.push(row);
            }
            Ok(())
        })?;
    }
    let decisions = dir.join(lockbox_results::DECISIONS_FILE);
    if decisions.is_file() {
        Table::<DecisionRow>::open(&decisions)?.for_each_row(|_, row| {
            if let Some(i) = find(&row.lockbox, &row.prior, &row.strategy, row.trial) {
                traces[i].decisions.push(row);
            }
            Ok(())
        })?;
    }
    Ok(traces)
}

/// Four significant decimals: what a heat map and an edge width can show.
fn rounded(p: f64) -> Value {
    if p.is_finite() {
        json!((p * 10_000.0).round() / 10_000.0)
    } else {
        Value::Null
    }
}

/// The page's data: per step the configuration, the action, the metrics, the belief and the
/// decision's candidates; `None`-valued parts are `null`.
fn page_data(graph: &BoxGraph, id: &TrialId, trace: &TrialTrace, notes: &mut Vec<String>) -> Value {
    let n = graph.joints.len();
    let last = trace.steps.iter().map(|s| s.step).max().unwrap_or(0);
    // Hypotheses in the order beliefs.csv lists them for one joint (the space's order).
    let mut hypotheses: Vec<String> = Vec::new();
    if let Some(first) = trace.beliefs.first() {
        for row in trace
            .beliefs
            .iter()
            .take_while(|r| r.step == first.step && r.joint == first.joint)
        {
            hypotheses.push(row.hypothesis.clone());
        }
    }
    let h = hypotheses.len();
    let inline_beliefs = h > 0 && (last + 1) * n * h <= MAX_INLINE_NUMBERS;
    if h > 0 && !inline_beliefs {
        notes.push(format!(
            "the belief ({} steps × {n} joints × {h} hypotheses = {} numbers) is more than the \
             {MAX_INLINE_NUMBERS} a page inlines: its graph and heat map are left out",
            last + 1,
            (last + 1) * n * h
        ));
    }
    if h == 0 {
        notes.push(
            "no beliefs.csv rows for this trial: run the sweep (or `lockbox run`) with \
             --trace-belief to see the belief step by step (a replay writes none)"
                .into(),
        );
    }
    if trace.decisions.is_empty() {
        notes.push(
            "no decisions.csv rows for this trial: run with --trace to see each candidate's \
             score (strategies that score joints record them after the untried-first phase)"
                .into(),
        );
    }
    let mut belief: Vec<Vec<Vec<Value>>> = vec![vec![vec![Value::Null; h]; n]; last + 1];
    if inline_beliefs {
        for row in &trace.beliefs {
            if row.step <= last && row.joint < n {
                if let Some(k) = hypotheses.iter().position(|x| *x == row.hypothesis) {
                    belief[row.step][row.joint][k] = rounded(row.probability);
                }
            }
        }
    }
    let mut decisions: Vec<Vec<Value>> = vec![Vec::new(); last + 1];
    for row in &trace.decisions {
        if row.step <= last {
            decisions[row.step].push(json!({
                "joint": row.joint,
                "score": if row.score.is_finite() { json!(row.score) } else { json!(codec::float_text(row.score)) },
                "chosen": row.chosen,
                "components": row.components.clone().unwrap_or_default(),
            }));
        }
    }
    let mut choices: Vec<Vec<Value>> = vec![Vec::new(); last + 1];
    for (step, candidate, probability) in &trace.choices {
        if *step <= last {
            choices[*step]
                .push(json!({ "candidate": candidate, "probability": rounded(*probability) }));
        }
    }
    let steps: Vec<Value> = (0..=last)
        .map(|t| {
            let row = trace.steps.iter().find(|s| s.step == t);
            let open: Vec<bool> = match row.and_then(|r| r.config_before.as_deref()) {
                Some(bits) => bits.chars().map(|c| c == '1').collect(),
                None => Vec::new(),
            };
            json!({
                "joint": row.and_then(|r| r.joint),
                "observed": row.and_then(|r| r.observed),
                "moved": row.and_then(|r| r.moved),
                "position": row.and_then(|r| r.position),
                "config_before": open,
                "map": row.and_then(|r| r.map.clone()),
                "metrics": row.map(|r| vec![
                    r.kl_truth.map(rounded), r.correct.map(rounded),
                    Some(json!(r.not_opened)), Some(rounded(r.entropy)), r.classified.map(rounded),
                ]),
                "belief": if inline_beliefs { json!(belief[t]) } else { Value::Null },
                "decisions": decisions[t],
                "choices": choices[t],
            })
        })
        .collect();
    let parents: Vec<Vec<usize>> = hypotheses
        .iter()
        .map(|x| codec::hypothesis_parents(x).unwrap_or_default())
        .collect();
    json!({
        "id": { "lockbox": id.lockbox, "prior": id.prior, "strategy": id.strategy, "trial": id.trial },
        "joints": graph.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>(),
        "start_open": graph.joints.iter().map(|j| j.starts_open).collect::<Vec<_>>(),
        "hypotheses": hypotheses,
        "parents": parents,
        "last": last,
        "steps": steps,
    })
}

/// The metric curves, one small panel each, with a cursor line per panel that the script
/// moves; x runs over `0 … last`.
fn curves_svg(trace: &TrialTrace, last: usize) -> String {
    let names = ["kl_truth", "correct", "not_opened", "entropy", "classified"];
    let (w, h, pad) = (190.0, 110.0, 26.0);
    let mut svg = String::new();
    let _ = write!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"curves\" width=\"{:.0}\" height=\"{h:.0}\" \
         font-family=\"sans-serif\" font-size=\"10\" role=\"img\" aria-label=\"metric curves\">",
        w * names.len() as f64
    );
    for (m, name) in names.iter().enumerate() {
        let values: Vec<(usize, f64)> = trace
            .steps
            .iter()
            .filter_map(|r| {
                let v = match m {
                    0 => r.kl_truth,
                    1 => r.correct,
                    2 => Some(r.not_opened as f64),
                    3 => Some(r.entropy),
                    _ => r.classified,
                };
                v.filter(|v| v.is_finite()).map(|v| (r.step, v))
            })
            .collect();
        let x0 = m as f64 * w;
        let lo = values.iter().map(|v| v.1).fold(f64::INFINITY, f64::min);
        let hi = values.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 1.0, lo + 1.0)
        } else {
            (0.0, 1.0)
        };
        let x = |t: usize| x0 + pad + (w - 2.0 * pad) * t as f64 / last.max(1) as f64;
        let y = |v: f64| h - pad + (2.0 * pad - h) * (v - lo) / (hi - lo) + 4.0;
        let _ = write!(
            svg,
            "<text x=\"{:.1}\" y=\"12\" font-weight=\"bold\">{name}</text>\
             <text x=\"{:.1}\" y=\"{:.1}\" fill=\"#666\">{}</text>\
             <text x=\"{:.1}\" y=\"{:.1}\" fill=\"#666\">{}</text>\
             <line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#999\"/>",
            x0 + pad,
            x0 + 2.0,
            y(hi) + 3.0,
            short(hi),
            x0 + 2.0,
            y(lo) + 3.0,
            short(lo),
            x(0),
            h - pad + 4.0,
            x(last),
            h - pad + 4.0
        );
        if values.is_empty() {
            let _ = write!(
                svg,
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#666\">no values (no truth?)</text>",
                x0 + pad,
                h / 2.0
            );
        } else {
            let points: Vec<String> = values
                .iter()
                .map(|&(t, v)| format!("{:.1},{:.1}", x(t), y(v)))
                .collect();
            let _ = write!(
                svg,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"#0072B2\" stroke-width=\"1.5\"/>",
                points.join(" ")
            );
        }
        let _ = write!(
            svg,
            "<line class=\"cursor\" data-x0=\"{:.2}\" data-dx=\"{:.4}\" x1=\"{:.1}\" y1=\"16\" \
             x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#c00\" stroke-width=\"1.5\"/>",
            x(0),
            (x(last) - x(0)) / last.max(1) as f64,
            x(0),
            x(0),
            h - pad + 4.0
        );
    }
    svg.push_str("</svg>");
    svg
}

fn short(v: f64) -> String {
    let r = (v * 100.0).round() / 100.0;
    format!("{r}")
}

/// The page's script: reads the inline data, restyles the drawings for step `t`, and
/// exposes `window.lockboxExplorer` (`show(t)`, `state()`) for tests. With `data-selftest` on
/// `<html>` it steps itself by key and button at load and reports through `console.error`
/// what did not change.
const SCRIPT: &str = r##"
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("trial-data").textContent);
  var n = data.joints.length, last = data.last, t = 0;
  var $ = function (id) { return document.getElementById(id); };
  var index = {};
  data.joints.forEach(function (name, i) { index[name] = i; });
  function edgeWeight(belief, locker, target) {
    if (!belief) return 0;
    var w = 0;
    data.parents.forEach(function (ps, h) {
      if (ps.indexOf(locker) >= 0) w += belief[target][h] || 0;
    });
    return w;
  }
  function fmt(x) { return x === null || x === undefined ? "–" : (typeof x === "number" ? (Math.round(x * 1000) / 1000).toString() : String(x)); }
  function show(step) {
    t = Math.max(0, Math.min(last, step | 0));
    var s = data.steps[t], next = data.steps[t + 1];
    $("step").textContent = "t = " + t + " / " + last;
    $("slider").value = t;
    // The configuration at t is the one before action t (row t + 1), or after the last action.
    var open = next && next.config_before.length ? next.config_before : null;
    if (!open) {
      open = s.config_before.length ? s.config_before.slice() : data.start_open.slice();
      if (s.joint !== null && s.moved && s.config_before.length) open[s.joint] = !open[s.joint];
    }
    var action = s.joint === null ? "t = 0: the prior, before any action" :
      "action " + t + ": " + data.joints[s.joint] + " — perceived " +
      (s.observed === null ? "nothing (a phase failed)" : (s.observed ? "locked" : "free")) +
      (s.moved === null ? "" : (s.moved ? ", moved to " : ", did not move from ")) +
      (s.position === null ? "" : fmt(s.position));
    $("action").textContent = action;
    document.querySelectorAll("#box .joint").forEach(function (g) {
      var j = +g.getAttribute("data-index");
      g.querySelectorAll("circle, rect").forEach(function (e) {
        if (e.getAttribute("fill") !== "none") e.setAttribute("fill", open[j] ? "#ffe49a" : "#ffffff");
      });
      var ring = g.querySelector(".acted");
      if (ring) ring.setAttribute("visibility", s.joint === j ? "visible" : "hidden");
      g.setAttribute("data-open", open[j] ? "true" : "false");
    });
    var belief = s.belief;
    document.querySelectorAll("#edges .edge").forEach(function (g) {
      var k = index[g.getAttribute("data-locker")], j = index[g.getAttribute("data-target")];
      var w = edgeWeight(belief, k, j), truth = g.getAttribute("data-true") === "true";
      var paths = g.querySelectorAll("path[fill=none]");
      var width = 0.6 + 6 * w;
      g.setAttribute("visibility", belief && (w >= 0.2 || truth) ? "visible" : "hidden");
      g.setAttribute("data-weight", w.toFixed(4));
      var top = paths[paths.length - 1];
      top.setAttribute("stroke-width", width.toFixed(2));
      top.setAttribute("stroke-opacity", (0.35 + 0.65 * Math.min(1, w)).toFixed(2));
      if (truth && paths.length === 3) {
        paths[0].setAttribute("stroke-width", (width + 3).toFixed(2));
        paths[0].setAttribute("stroke-dasharray", w < 0.5 ? "4 3" : "none");
        paths[1].setAttribute("stroke-width", (width + 1).toFixed(2));
      }
    });
    var heat = $("heat");
    if (heat && belief) {
      for (var j = 0; j < n; j++) {
        for (var h = 0; h < data.hypotheses.length; h++) {
          var cell = heat.rows[j + 1].cells[h + 1], p = belief[j][h] || 0;
          cell.textContent = p >= 0.005 ? p.toFixed(2) : "";
          cell.style.background = "rgba(0,114,178," + p.toFixed(3) + ")";
          cell.style.color = p > 0.55 ? "#fff" : "#000";
        }
      }
    }
    $("map").textContent = s.map ? "MAP structure: " + s.map : "";
    var fitted = (s.choices || []).slice().sort(function (a, b) { return b.probability - a.probability; });
    $("choices").textContent = fitted.length ? "the fitted models' probability of this choice: " +
      fitted.map(function (c) { return c.candidate + " " + fmt(c.probability); }).join(" · ") : "";
    var rows = (s.decisions || []).map(function (d) {
      return "<tr" + (d.chosen ? " class=\"chosen\"" : "") + "><td>" + data.joints[d.joint] +
        "</td><td>" + fmt(d.score) + "</td><td>" + (d.chosen ? "chosen" : "") + "</td><td>" +
        d.components.replace(/&/g, "&amp;").replace(/</g, "&lt;") + "</td></tr>";
    });
    $("scores").innerHTML = rows.length ? "<tr><th>candidate</th><th>score</th><th></th><th>components</th></tr>" + rows.join("") :
      "<tr><td>" + (t === last ? "the trial ended" : "no scores recorded for the decision at t = " + t) + "</td></tr>";
    var ms = s.metrics || [];
    $("metrics").textContent = ["kl_truth", "correct", "not_opened", "entropy", "classified"].map(function (m, i) { return m + " " + fmt(ms[i]); }).join(" · ");
    document.querySelectorAll("#curves .cursor").forEach(function (c) {
      var x = +c.getAttribute("data-x0") + t * +c.getAttribute("data-dx");
      c.setAttribute("x1", x.toFixed(1)); c.setAttribute("x2", x.toFixed(1));
    });
    if (location.hash !== "#t=" + t) history.replaceState(null, "", "#t=" + t);
  }
  function fromHash(hash) {
    var m = /^#t=(\d+)$/.exec(hash || "");
    if (m) show(+m[1]);
  }
  function key(e) {
    var moves = { ArrowRight: t + 1, ArrowLeft: t - 1, Home: 0, End: last };
    if (e.key in moves) { show(moves[e.key]); e.preventDefault(); }
  }
  document.addEventListener("keydown", key);
  window.addEventListener("hashchange", function () { fromHash(location.hash); });
  $("first").onclick = function () { show(0); };
  $("prev").onclick = function () { show(t - 1); };
  $("next").onclick = function () { show(t + 1); };
  $("lastbtn").onclick = function () { show(last); };
  $("slider").oninput = function () { show(+this.value); };
  function state() {
    var edges = Array.prototype.map.call(document.querySelectorAll("#edges .edge"), function (g) { return g.getAttribute("data-weight"); }).join(",");
    return { step: $("step").textContent, action: $("action").textContent, belief: edges, t: t };
  }
  window.lockboxExplorer = { show: show, state: state, fromHash: fromHash };
  // The step the address names, read before the first show() rewrites the address.
  var asked = location.hash;
  show(0);
  fromHash(asked);
  if (document.documentElement.hasAttribute("data-selftest")) {
    // Step by the keyboard and back by the button; each must change what is shown.
    show(0);
    var a = state();
    document.dispatchEvent(new KeyboardEvent("keydown", { key: "ArrowRight" }));
    var b = state();
    if (b.t !== 1 || b.step === a.step) console.error("explorer self-test: ArrowRight did not step: " + a.step + " → " + b.step);
    if (b.action === a.action) console.error("explorer self-test: the action did not change at t = 1");
    // One observation cannot move a belief whose hypotheses all predict it alike (the first
    // action of a trial often): the belief is compared at the end.
    document.dispatchEvent(new KeyboardEvent("keydown", { key: "End" }));
    var e = state();
    if (e.t !== last) console.error("explorer self-test: End showed " + e.step);
    if (data.hypotheses.length && e.belief === a.belief) console.error("explorer self-test: the belief at t = " + last + " is the prior's");
    fromHash("#t=" + Math.min(last, 3));
    var c = state();
    if (c.t !== Math.min(last, 3)) console.error("explorer self-test: the fragment #t=3 showed " + c.step);
    $("prev").click();
    if (state().t !== c.t - 1) console.error("explorer self-test: the back button did not step back");
    document.documentElement.setAttribute("data-selftest", "passed");
  }
})();
"##;

/// The explorer page of one trial; `notes` (e.g. the layout's provenance) go on the page.
pub fn explore_page(
    graph: &BoxGraph,
    id: &TrialId,
    trace: &TrialTrace,
    notes: &[String],
) -> String {
    let mut notes = notes.to_vec();
    let data = page_data(graph, id, trace, &mut notes);
    let last = data["last"].as_u64().unwrap_or(0) as usize;
    let hypotheses: Vec<String> = data["hypotheses"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|h| h.as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default();
    let n = graph.joints.len();
    let box_svg = draw_box(
        graph,
        &BoxState {
            title: Some("the box at step t (yellow: open; red ring: the joint acted on)".into()),
            rings: true,
            width: 440.0,
            ..BoxState::default()
        },
    );
    let everything = EdgeWeights::all(n);
    let edges_svg = draw_box(
        graph,
        &BoxState {
            edges: Some(&everything),
            title: Some("the belief at step t: P(locker locks target)".into()),
            width: 440.0,
            ..BoxState::default()
        },
    );
    let mut heat = String::new();
    if !hypotheses.is_empty() && !data["steps"][0]["belief"].is_null() {
        heat.push_str("<table id=\"heat\" class=\"heat\"><tr><th>joint \\ hypothesis</th>");
        for h in &hypotheses {
            let _ = write!(heat, "<th>{}</th>", escape(h));
        }
        heat.push_str("</tr>");
        for joint in &graph.joints {
            let _ = write!(heat, "<tr><th>{}</th>", escape(&joint.name));
            for _ in &hypotheses {
                heat.push_str("<td></td>");
            }
            heat.push_str("</tr>");
        }
        heat.push_str("</table>");
    }
    let json = data.to_string().replace("</", "<\\/");
    // Without beliefs (a replay writes none) the edge graph would stay empty: left out.
    let edges_svg = if data["steps"][0]["belief"].is_null() {
        String::new()
    } else {
        super::inline(&edges_svg)
    };
    let box_svg = super::inline(&box_svg);
    let title = format!(
        "{} · {} · {} · trial {}",
        id.lockbox, id.prior, id.strategy, id.trial
    );
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>explore: {}</title>\n<style>{CSS}</style>\n</head>\n<body>\n\
         <h1>{}</h1>\n<p class=\"controls\"><button id=\"first\" title=\"Home\">«</button>\
         <button id=\"prev\" title=\"←\">◀</button><b id=\"step\">t = 0</b>\
         <button id=\"next\" title=\"→\">▶</button><button id=\"lastbtn\" title=\"End\">»</button>\
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"{last}\" value=\"0\" \
         aria-label=\"step\"> keys ← → Home End; the address names the step (#t=5)</p>\n\
         <p id=\"action\" class=\"action\"></p>\n<p id=\"choices\"></p>\n\
         <p id=\"metrics\" class=\"metrics\"></p>\n",
        escape(&title),
        escape(&title)
    );
    for note in &notes {
        let _ = writeln!(html, "<p class=\"note\">{}</p>", escape(note));
    }
    let _ = write!(
        html,
        "<div class=\"row\"><div id=\"box\">{box_svg}</div><div id=\"edges\">{edges_svg}</div></div>\n\
         <p id=\"map\"></p>\n{heat}\n<h2>The next decision, from the belief at step t</h2>\n<table id=\"scores\" \
         class=\"scores\"></table>\n<h2>Metrics, cursor at t</h2>\n{}\n\
         <script type=\"application/json\" id=\"trial-data\">{json}</script>\n<script>{SCRIPT}</script>\n\
         </body>\n</html>\n",
        super::inline(&curves_svg(trace, last))
    );
    html
}

const CSS: &str = "body{font-family:sans-serif;margin:1em;color:#111}h1{font-size:1.2em}\
h2{font-size:1em;margin-top:1.2em}.row{display:flex;flex-wrap:wrap;gap:1em}\
.controls button{font-size:1em;margin:0 .2em}.controls b{display:inline-block;min-width:7em;\
text-align:center}.action{font-weight:bold}.note{color:#8a5a00}table{border-collapse:collapse;\
font-size:12px}td,th{border:1px solid #ddd;padding:2px 6px;text-align:right}\
.heat td{min-width:2.6em}tr.chosen td{font-weight:bold;background:#fff3c4}";
