//! What a belief learned of a box: the mean posterior probability of every locker → target
//! edge over a strategy's trials, from `beliefs.csv`, and the figure of it.
//!
//! An edge `k → j` has, in one trial at step `t`, the posterior probability that joint `k` is
//! among the joints that decide `j`: the sum of the probabilities of `j`'s hypotheses that
//! contain `k` (`jk` alone, and every parent set `jk+…` with `parents = 2`). A parent set's
//! probability is so counted in full towards each of its edges, not split between them: `j1+j3`
//! at 0.8 makes both `j1 → j` and `j3 → j` at least 0.8, which is what "j1 locks j" means when
//! j is locked only while both are closed. The edges into one joint then sum to more than 1
//! when sets are believed; each edge stays within 0 … 1. The figure's weight is the mean of
//! that probability over the trials, each trial counted once.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

use lockbox_results::{codec, BeliefRow};

use super::svg::{draw_box, BoxState};
use super::BoxGraph;
use crate::error::ReportError;
use crate::load::fields::Table;

/// Mean edge probabilities over trials, `weight(locker, target)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EdgeWeights {
    n: usize,
    /// `target · n + locker`.
    weights: Vec<f64>,
    /// How many trials the means are over.
    pub trials: usize,
}

impl EdgeWeights {
    /// An `n`-joint box's weights from sums over `trials` trials.
    fn from_sums(n: usize, sums: &HashMap<(usize, usize), f64>, trials: usize) -> EdgeWeights {
        let mut weights = vec![0.0; n * n];
        for (&(target, locker), &sum) in sums {
            if target < n && locker < n {
                weights[target * n + locker] = sum / trials as f64;
            }
        }
        EdgeWeights { n, weights, trials }
    }

    /// Every edge of an `n`-joint box at weight 1: a drawing with all `n²` edges, for a page
    /// that restyles them step by step.
    pub fn all(n: usize) -> EdgeWeights {
        EdgeWeights {
            n,
            weights: vec![1.0; n * n],
            trials: 0,
        }
    }

    /// The mean probability that `locker` locks `target` (0 for joints past the box's).
    pub fn weight(&self, locker: usize, target: usize) -> f64 {
        if locker < self.n && target < self.n {
            self.weights[target * self.n + locker]
        } else {
            0.0
        }
    }

    /// The number of joints.
    pub fn n_joints(&self) -> usize {
        self.n
    }
}

/// A (lockbox, prior, strategy) as `beliefs.csv` names it.
pub type CellKey = (String, String, String);

/// The edge weights of every (lockbox, prior, strategy) of a `beliefs.csv` at chosen steps.
#[derive(Clone, Debug, Default)]
pub struct LearnedStructure {
    /// The steps, ascending.
    pub steps: Vec<usize>,
    /// Per cell, one [`EdgeWeights`] per step of [`LearnedStructure::steps`] (empty weights
    /// where no trial reached that step).
    pub cells: BTreeMap<CellKey, Vec<EdgeWeights>>,
}

/// One step's sums while reading: per (target, locker) the summed probability, and the trials
/// seen.
type StepSums = (HashMap<(usize, usize), f64>, HashSet<usize>);

/// What is summed while reading a cell: the joints seen, and each chosen step's sums.
#[derive(Default)]
struct Sums {
    n: usize,
    per_step: Vec<StepSums>,
}

/// The steps a learned-structure figure shows for trials of `t` actions: 5, 10, 30, 100, 300
/// (the first three below `t`), then `t`, the final belief.
pub fn chosen_steps(t: usize) -> Vec<usize> {
    let mut steps: Vec<usize> = [5, 10, 30, 100, 300]
        .into_iter()
        .filter(|&s| s < t)
        .take(3)
        .collect();
    steps.push(t);
    steps
}

impl LearnedStructure {
    /// Reads `path` (a `beliefs.csv`), keeping the rows of `steps`; prior and strategy names
    /// pass through `rename` (a report's `--label`s).
    pub fn read(
        path: &Path,
        steps: &[usize],
        rename: &dyn Fn(&str) -> String,
    ) -> Result<LearnedStructure, ReportError> {
        let mut sums: HashMap<CellKey, Sums> = HashMap::new();
        Table::<BeliefRow>::open(path)?.for_each_row(|place, row| {
            let Some(at) = steps.iter().position(|&s| s == row.step) else {
                return Ok(());
            };
            let parents = codec::hypothesis_parents(&row.hypothesis)
                .map_err(|problem| place.field_error("hypothesis", problem))?;
            let key = (row.lockbox, rename(&row.prior), rename(&row.strategy));
            let cell = sums.entry(key).or_default();
            if cell.per_step.is_empty() {
                cell.per_step = vec![Default::default(); steps.len()];
            }
            cell.n = cell.n.max(row.joint + 1);
            let (step_sums, trials) = &mut cell.per_step[at];
            trials.insert(row.trial);
            for k in parents {
                cell.n = cell.n.max(k + 1);
                *step_sums.entry((row.joint, k)).or_insert(0.0) += row.probability;
            }
            Ok(())
        })?;
        let cells = sums
            .into_iter()
            .map(|(key, cell)| {
                let weights = cell
                    .per_step
                    .iter()
                    .map(|(s, trials)| match trials.len() {
                        0 => EdgeWeights::default(),
                        k => EdgeWeights::from_sums(cell.n, s, k),
                    })
                    .collect();
                (key, weights)
            })
            .collect();
        Ok(LearnedStructure {
            steps: steps.to_vec(),
            cells,
        })
    }
}

/// One figure per (lockbox, prior): a row of panels per strategy, a column per step, each the
/// box with the learned edges; `strategies` in the report's order.
pub fn learned_figure(
    graph: &BoxGraph,
    prior: &str,
    strategies: &[String],
    learned: &LearnedStructure,
) -> Option<String> {
    let panel_w = 250.0;
    let rows: Vec<(&String, &Vec<EdgeWeights>)> = strategies
        .iter()
        .filter_map(|s| {
            learned
                .cells
                .get(&(graph.name.clone(), prior.to_owned(), s.clone()))
                .map(|w| (s, w))
        })
        .collect();
    if rows.is_empty() {
        return None;
    }
    let mut panels = Vec::new();
    let mut panel_h: f64 = 0.0;
    for (strategy, weights) in &rows {
        for (i, w) in weights.iter().enumerate() {
            let state = BoxState {
                edges: Some(w),
                title: Some(format!(
                    "{strategy}, t = {} ({} trials)",
                    learned.steps[i], w.trials
                )),
                width: panel_w,
                legend: false,
                ..BoxState::default()
            };
            let svg = draw_box(graph, &state);
            let h = svg_height(&svg);
            panel_h = panel_h.max(h);
            panels.push((strategy.as_str(), learned.steps[i], svg));
        }
    }
    let cols = learned.steps.len();
    let key_h = 78.0;
    let width = panel_w * cols as f64;
    let height = 24.0 + panel_h * rows.len() as f64 + key_h;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"learned\" data-lockbox=\"{}\" \
         data-prior=\"{}\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} \
         {height:.0}\" font-family=\"sans-serif\" role=\"img\" aria-label=\"learned structure of {}\">\
         <rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\
         <text x=\"8\" y=\"17\" font-size=\"14\" font-weight=\"bold\">{} under {}: the \
         mean posterior of each locker → target edge</text>",
        crate::html::escape(&graph.name),
        crate::html::escape(prior),
        crate::html::escape(&graph.name),
        crate::html::escape(&graph.name),
        crate::html::escape(&crate::plot::prior_phrase(prior)),
    );
    for (i, (strategy, step, panel)) in panels.iter().enumerate() {
        let (row, col) = (i / cols, i % cols);
        let _ = writeln!(
            svg,
            "<g class=\"panel\" data-strategy=\"{}\" data-step=\"{step}\" \
             transform=\"translate({:.0},{:.0})\">{}</g>",
            crate::html::escape(strategy),
            col as f64 * panel_w,
            24.0 + row as f64 * panel_h,
            super::inline(panel)
        );
    }
    let y = 24.0 + panel_h * rows.len() as f64;
    for (i, line) in [
        "width and opacity: mean posterior probability that the locker locks the target",
        "(a parent set counts in full towards each of its edges)",
        "blue, outlined: a true edge · dashed outline: a true edge under ½ (missed)",
        "vermillion: a false edge (drawn from 0.2) · loop: a joint locking itself",
    ]
    .iter()
    .enumerate()
    {
        let _ = writeln!(
            svg,
            "<text x=\"8\" y=\"{:.0}\" font-size=\"11\" fill=\"#333\">{line}</text>",
            y + 16.0 + 16.0 * i as f64
        );
    }
    svg.push_str("</svg>\n");
    Some(svg)
}

/// The `height` attribute of a drawn box.
fn svg_height(svg: &str) -> f64 {
    svg.split("height=\"")
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .and_then(|h| h.parse().ok())
        .unwrap_or(200.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_a_few_early_ones_and_the_last() {
        assert_eq!(chosen_steps(30), [5, 10, 30]);
        assert_eq!(chosen_steps(300), [5, 10, 30, 300]);
        assert_eq!(chosen_steps(8), [5, 8]);
        assert_eq!(chosen_steps(3), [3]);
    }

    #[test]
    fn a_parent_set_counts_towards_each_of_its_edges_and_trials_are_averaged() {
        let dir = std::env::temp_dir().join(format!("lockbox-learned-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("beliefs.csv");
        // Joint 2 of a 3-joint box, step 4, two trials. Trial 0: none 0.1, j0 0.2, j0+j1 0.7;
        // trial 1: j1 0.5, j0+j1 0.5. Edge j0 → j2: (0.2 + 0.7 + 0 + 0.5) / 2 = 0.7;
        // j1 → j2: (0.7 + 0.5 + 0.5) / 2 = 0.85. Step 3 is not asked for.
        std::fs::write(
            &path,
            "lockbox,prior,strategy,trial,step,joint,hypothesis,probability\n\
             b,u,s,0,3,2,j0,1\n\
             b,u,s,0,4,2,none,0.1\nb,u,s,0,4,2,j0,0.2\nb,u,s,0,4,2,j0+j1,0.7\n\
             b,u,s,1,4,2,j1,0.5\nb,u,s,1,4,2,j0+j1,0.5\n",
        )
        .unwrap();
        let learned = LearnedStructure::read(&path, &[4], &|s| s.to_owned()).unwrap();
        let w = &learned.cells[&("b".into(), "u".into(), "s".into())][0];
        assert_eq!(w.trials, 2);
        assert!((w.weight(0, 2) - 0.7).abs() < 1e-12);
        assert!((w.weight(1, 2) - 0.85).abs() < 1e-12);
        assert_eq!(w.weight(2, 2), 0.0);
        assert_eq!(w.weight(0, 1), 0.0);
        // A hypothesis in no known spelling is refused with its line.
        std::fs::write(
            &path,
            "lockbox,prior,strategy,trial,step,joint,hypothesis,probability\nb,u,s,0,4,2,x1,1\n",
        )
        .unwrap();
        let err = LearnedStructure::read(&path, &[4], &|s| s.to_owned()).unwrap_err();
        assert!(err.to_string().contains("beliefs.csv:2"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
