//! Replaying a recording: the recorded trial run again, its robot a [`ReplayRobot`] and its
//! strategy the recorded choices, so that the belief and every metric are recomputed by the
//! same code as the live run — and come out identical to it.
//!
//! A recording cut short (a fault, a crash, a Ctrl-C) replays up to its last recorded action.
//!
//! Recorded behaviour (docs/recorded-format.md) replays the same way, its robot a
//! [`RecordedRobot`]: [`replay_recorded`].

use crate::config::Config;
use crate::experiment::manifest::{manifest_params, ManifestLockbox, SweepManifest};
use crate::experiment::results::{write_steps, write_trial, TrialKey};
use crate::experiment::spec::run_with;
use crate::experiment::Manifest;
use crate::experiment::{TrialError, TrialRecord, TrialSeeds, TrialSpec, Watch};
use crate::layout::Layout;
use crate::recorded::{RecordedData, RecordedStep, RecordedTrial};
use crate::recording::{Recording, ReplayRobot, TrialInfo};
use crate::resolve;
use crate::rng::TrialRng;
use crate::robot::{JointInfo, Perception, Robot, RobotError, TrialRobot};
use crate::script::ScriptHost;
use crate::strategy::{DecisionContext, Strategy, StrategyError};
use crate::truth::Truth;

/// A strategy that chooses what a recording chose, in order.
pub(crate) struct Replayed {
    name: String,
    joints: Vec<usize>,
}

impl Replayed {
    /// The choices of `recording`.
    pub(crate) fn new(recording: &Recording) -> Replayed {
        Replayed::choices(
            recording.header.trial.strategy.clone(),
            recording.actions.iter().map(|o| o.joint).collect(),
        )
    }

    /// The strategy `name` that chooses `joints`, in order.
    pub(crate) fn choices(name: String, joints: Vec<usize>) -> Replayed {
        Replayed { name, joints }
    }
}

impl Strategy for Replayed {
    fn name(&self) -> &str {
        &self.name
    }

    fn select(
        &mut self,
        ctx: &DecisionContext,
        _rng: &mut TrialRng,
        _scores: &mut Vec<f64>,
    ) -> Result<usize, StrategyError> {
        self.joints.get(ctx.step).copied().ok_or_else(|| {
            StrategyError::Script(format!(
                "the recorded trial has {} actions, none for step {}",
                self.joints.len(),
                ctx.step
            ))
        })
    }
}

/// The trial of `recording` recomputed: its recorded actions through the trial `spec` (the
/// one the recording stores, [`TrialSpec::of_recording`], unless the caller changes it) —
/// its belief model, Beta prior, parents and prior — measured against `truth` when one is
/// given. A recording cut short replays the actions it holds.
pub fn replay(
    recording: &Recording,
    spec: &TrialSpec,
    truth: Option<&Truth>,
) -> Result<TrialRecord, TrialError> {
    let spec = TrialSpec {
        steps: recording.actions.len().min(spec.steps),
        ..spec.clone()
    };
    let mut robot = ReplayRobot::new(recording);
    let mut strategy = Replayed::new(recording);
    // The recorded truth of each lock, when there is one; after a resume, the next action
    // started where the robot then said its joints were, as it did live.
    let robot = TrialRobot::knowing(&mut robot);
    run_recorded_choices(&spec, robot, truth, &mut strategy, &recording.resumes)
}

/// The trial `spec` with its prior resolved and `strategy` the recorded choices, its robot's
/// joints `placed` where a resumed trial found them.
fn run_recorded_choices(
    spec: &TrialSpec,
    robot: TrialRobot,
    truth: Option<&Truth>,
    strategy: &mut Replayed,
    placed: &[(usize, Vec<f64>)],
) -> Result<TrialRecord, TrialError> {
    // A prior script runs on a host of the replay's own: its messages are discarded.
    let host = ScriptHost::new(spec.limits.limits());
    let prior = &spec.belief.prior;
    let mut prior = resolve::prior_with(&prior.spec, &prior.params, &host)?;
    let watch = Watch::default();
    run_with(spec, robot, truth, prior.as_mut(), strategy, watch, placed)
}

/// A robot that plays back a recorded trial (docs/recorded-format.md): each action's outcome
/// is the recorded one, and the positions it perceives show the configurations the reader
/// derived. It lets a recorded trial run through the trial loop of every live and simulated
/// trial, so that its belief and metrics are computed as a sweep's are, not by a copy of it.
pub(crate) struct RecordedRobot {
    joints: Vec<JointInfo>,
    start: Config,
    steps: Vec<RecordedStep>,
    done: usize,
    /// Where the joints are: each at a limit, a moved joint at its recorded position if any.
    positions: Vec<f64>,
}

impl RecordedRobot {
    /// The robot of `trial`, recorded on a box whose joints are `joints` (layout order).
    pub(crate) fn new(trial: &RecordedTrial, joints: Vec<JointInfo>) -> RecordedRobot {
        RecordedRobot {
            joints,
            start: trial.start.clone(),
            steps: trial.steps.clone(),
            done: 0,
            positions: Vec::new(),
        }
    }

    /// Every joint at the limit `config` puts it at: recorded data keep only the moved joint's
    /// position, and no metric or belief reads positions.
    fn at_limits(&self, config: &Config) -> Vec<f64> {
        self.joints
            .iter()
            .enumerate()
            .map(|(j, info)| {
                if config.is_open(j) {
                    info.open_limit()
                } else {
                    info.closed_limit()
                }
            })
            .collect()
    }
}

impl Robot for RecordedRobot {
    fn describe(&self) -> Vec<JointInfo> {
        self.joints.clone()
    }

    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.done = 0;
        self.positions = self.at_limits(&self.start);
        Ok(self.positions.clone())
    }

    /// The recorded outcome; a joint that moved goes to its recorded position (or its other
    /// limit), one that did not stays where it was, so that the engine derives the recorded
    /// movement. (A position recorded for a joint that did not move is not perceived: the
    /// replay writes it into the row's `position` afterwards, [`replay_recorded`].)
    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        let step = self.steps.get(self.done).ok_or_else(|| {
            RobotError::Fault(format!(
                "the recorded trial ends after {} actions",
                self.done
            ))
        })?;
        if step.joint != joint {
            return Err(RobotError::Fault(format!(
                "action {}: the replay asked for joint {joint}, the recorded trial has joint {}",
                self.done, step.joint
            )));
        }
        if step.moved {
            let info = &self.joints[joint];
            let limit = if step.config_before.is_open(joint) {
                info.closed_limit()
            } else {
                info.open_limit()
            };
            self.positions[joint] = step.position.unwrap_or(limit);
        }
        self.done += 1;
        Ok(Perception::completed(self.positions.clone(), !step.moved))
    }
}

/// A recorded trial recomputed: its actions on a box whose joints are `joints` (layout order)
/// through the belief of `spec` (its goals, belief model, Beta prior, parents and prior; its
/// steps are the recorded trial's), every outcome observed as `Belief::observe(j,
/// config_before, locked = !moved)`, as the fit's candidates observe it
/// (`fit::candidate::choices`), and measured against `truth`.
pub fn replay_recorded(
    trial: &RecordedTrial,
    joints: &[JointInfo],
    spec: &TrialSpec,
    truth: Option<&Truth>,
) -> Result<TrialRecord, TrialError> {
    let spec = TrialSpec {
        steps: trial.steps.len(),
        seeds: TrialSeeds {
            sim: 0,
            strategy: 0,
        },
        ..spec.clone()
    };
    let mut robot = RecordedRobot::new(trial, joints.to_vec());
    let robot = TrialRobot::from(&mut robot);
    let mut strategy = Replayed::choices(
        format!("subject:{}", trial.subject),
        trial.steps.iter().map(|s| s.joint).collect(),
    );
    let mut record = run_recorded_choices(&spec, robot, truth, &mut strategy, &[])?;
    // The `position` column says what the data recorded (or the limit the joint then stood
    // at), not where the stand-in robot put a joint to show the recorded movement.
    for (row, step) in record.rows[1..].iter_mut().zip(&trial.steps) {
        let info = &joints[step.joint];
        let open = step.config_before.is_open(step.joint) != step.moved;
        let limit = if open {
            info.open_limit()
        } else {
            info.closed_limit()
        };
        if let Some(action) = row.action.as_mut() {
            action.position = Some(step.position.unwrap_or(limit));
        }
    }
    Ok(record)
}

/// The names the rows of a recorded trial carry: the live run's, as its recording keeps them.
pub fn recorded_key(info: &TrialInfo) -> TrialKey {
    TrialKey {
        lockbox: info.lockbox.clone(),
        family: info.family.clone(),
        prior: info.prior_label.clone(),
        model: info.model_label.clone(),
        strategy: info.strategy.clone(),
        role: info.role,
        trial: info.trial,
    }
}

/// What `seed_derivation` says in the manifest of a folder of replayed recorded behaviour: it
/// also marks the folder as one a replay may write over.
pub use lockbox_results::manifest::REPLAYED;

/// Why recorded behaviour could not be replayed into results.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A recorded trial could not be replayed.
    #[error("{source_name}: replaying subject {subject} trial {trial}: {error}")]
    Trial {
        /// Where the data came from.
        source_name: String,
        /// The subject.
        subject: String,
        /// The recorded trial's id.
        trial: String,
        /// What went wrong.
        error: Box<TrialError>,
    },
    /// The specification holds a value no trial can have.
    #[error(transparent)]
    Spec(Box<TrialError>),
    /// The rows could not be written.
    #[error("cannot write the results: {0}")]
    Csv(#[from] csv::Error),
}

/// Recorded behaviour replayed, as the files of a results folder.
pub struct ReplayedResults {
    /// `steps.csv`.
    pub steps: String,
    /// `trials.csv`.
    pub trials: String,
    /// `manifest.json`: a [`Manifest::Replay`].
    pub manifest: Manifest,
}

/// A subject as results name it: the strategy column of its rows.
pub(crate) fn subject_label(subject: &str) -> String {
    format!("subject:{subject}")
}

/// Every trial of `data` replayed through the belief of `spec` ([`replay_recorded`]) on
/// `layout`, as a results folder `name` holds them: each subject a strategy `subject:<id>`, its
/// trials numbered 0, 1, … in file order, seeds 0 (nothing was drawn).
pub fn replay_to_results(
    data: &RecordedData,
    layout: &Layout,
    spec: &TrialSpec,
    name: &str,
) -> Result<ReplayedResults, ReplayError> {
    let truth = layout.truth();
    let joints = layout.joint_infos();
    let subjects = data.subjects();
    let mut next_trial = vec![0usize; subjects.len()];
    let seeds = TrialSeeds {
        sim: 0,
        strategy: 0,
    };
    let mut steps = csv::Writer::from_writer(Vec::new());
    let mut trials = csv::Writer::from_writer(Vec::new());
    let mut most_steps = 0;
    for trial in &data.trials {
        let s = subjects
            .iter()
            .position(|x| *x == trial.subject)
            .expect("subjects() lists every trial's subject");
        let record = replay_recorded(trial, &joints, spec, Some(&truth)).map_err(|error| {
            ReplayError::Trial {
                source_name: data.source.clone(),
                subject: trial.subject.clone(),
                trial: trial.trial.clone(),
                error: Box::new(error),
            }
        })?;
        let key = TrialKey {
            strategy: subject_label(&trial.subject),
            trial: next_trial[s],
            ..spec.key()
        };
        write_steps(&mut steps, &key, seeds, &record)?;
        let n = trial.steps.len();
        write_trial(&mut trials, &key, seeds, layout.n_joints(), n, Ok(&record))?;
        most_steps = most_steps.max(n);
        next_trial[s] += 1;
    }
    let text = |w: csv::Writer<Vec<u8>>| -> Result<String, ReplayError> {
        let bytes = w
            .into_inner()
            .map_err(|e| csv::Error::from(e.into_error()))?;
        Ok(String::from_utf8(bytes).expect("the results are UTF-8"))
    };
    let belief = &spec.belief;
    let model = belief
        .model
        .model()
        .map_err(|e| ReplayError::Spec(Box::new(e)))?;
    let alpha = model.alpha_in(belief.alpha);
    let model_label = belief.model.label.clone();
    let strategies: Vec<String> = subjects.iter().map(|s| subject_label(s)).collect();
    let manifest = Manifest::Replay(SweepManifest {
        name: name.to_string(),
        description: format!(
            "recorded behaviour from {} replayed through the belief (prior {}, model {}, α = \
             {alpha}); each subject is a strategy subject:<id>",
            data.source,
            belief.prior_label(),
            model_label.as_deref().unwrap_or("exact"),
        ),
        engine_version: env!("CARGO_PKG_VERSION").to_string(),
        sweep_hash: String::new(),
        seed: 0,
        trials: next_trial.iter().copied().max().unwrap_or(0),
        steps: most_steps,
        alpha,
        beta: alpha,
        lockboxes: vec![ManifestLockbox {
            name: layout.name().to_string(),
            family: layout.family().to_string(),
            path: Some(spec.lockbox.path.clone().unwrap_or_default()),
            joints: Some(layout.n_joints()),
        }],
        priors: vec![belief.prior_label()],
        models: model_label.iter().cloned().collect(),
        model_switches: match model_label {
            Some(_) => vec![model
                .switches()
                .into_iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect()],
            None => Vec::new(),
        },
        strategy_specs: strategies.clone(),
        strategies,
        prior_specs: vec![belief.prior.spec.clone()],
        prior_params: if belief.prior.params.is_empty() {
            Vec::new()
        } else {
            vec![manifest_params(&belief.prior.params)]
        },
        strategy_params: Vec::new(),
        seed_derivation: REPLAYED.to_string(),
        shard: None,
    });
    Ok(ReplayedResults {
        steps: text(steps)?,
        trials: text(trials)?,
        manifest,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::run;
    use crate::experiment::spec::{LockboxSpec, Named};
    use crate::test_support::robot_layout;

    /// A simulated trial of a native strategy, written down as recorded data (joint, moved)
    /// and replayed, gives the simulated trial's every row back: same joints, outcomes and
    /// metrics, step by step.
    #[test]
    fn a_simulated_trial_recorded_and_replayed_gives_its_own_rows() {
        let layout = robot_layout();
        let truth = layout.truth();
        for (name, prior_name, parents) in [
            ("maxce", "uniform", 1),
            ("minent", "adversarial", 1),
            ("maxce", "uniform", 2),
        ] {
            let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), name);
            spec.steps = 20;
            spec.seeds = TrialSeeds {
                sim: 5,
                strategy: 5,
            };
            spec.belief.parents = parents;
            spec.belief.prior = Named::plain(prior_name);
            let mut robot = spec.sim_robot(&layout).unwrap();
            let live = run(&spec, &mut robot, Some(&truth), Watch::default()).unwrap();
            let choices: Vec<(usize, bool)> = live.rows[1..]
                .iter()
                .map(|r| (r.joint.unwrap(), r.observed == Some(false)))
                .collect();
            let recorded = RecordedTrial::from_choices("s", "1", layout.initial_config(), &choices);
            let joints = layout.joint_infos();
            let replayed = replay_recorded(&recorded, &joints, &spec, Some(&truth)).unwrap();
            // Only the simulator knows whether a lock truly held a joint; recorded behaviour
            // does not say, so that column alone is blank in the replay.
            let mut expected = live.rows.clone();
            for action in expected.iter_mut().filter_map(|r| r.action.as_mut()) {
                action.truly_locked = None;
            }
            assert_eq!(replayed.rows, expected, "{name}/{prior_name}/p{parents}");
            assert_eq!(replayed.steps_to_open, live.steps_to_open);
        }
    }

    /// A position the data recorded stays in the `position` column, for a joint that moved
    /// and one that did not (door5 rattled to 3° while locked); a step without one gives the
    /// limit the joint stands at. Either way the recorded movement is the row's.
    #[test]
    fn recorded_positions_are_the_rows_positions() {
        let layout = robot_layout();
        let steps = [(4, false), (0, true), (0, true), (4, false)];
        let mut recorded = RecordedTrial::from_choices("s", "1", layout.initial_config(), &steps);
        recorded.steps[0].position = Some(3.0);
        recorded.steps[1].position = Some(88.0);
        let spec = TrialSpec::new(LockboxSpec::of_layout(&layout, None), "maxce");
        let joints = layout.joint_infos();
        let replayed = replay_recorded(&recorded, &joints, &spec, None).unwrap();
        let facts: Vec<(bool, Option<f64>)> = replayed.rows[1..]
            .iter()
            .map(|r| r.action.as_ref().map(|a| (a.moved, a.position)).unwrap())
            .collect();
        // door1 opens to 88°, then closes to its closed limit 0; door5 stays at 0 the 2nd time.
        let expected = [
            (false, Some(3.0)),
            (true, Some(88.0)),
            (true, Some(0.0)),
            (false, Some(0.0)),
        ];
        assert_eq!(facts, expected);
    }

    /// The recorded robot refuses a joint the recorded trial did not actuate, naming both.
    #[test]
    fn the_recorded_robot_refuses_another_joint() {
        let layout = robot_layout();
        let recorded = RecordedTrial::from_choices("s", "1", layout.initial_config(), &[(0, true)]);
        let mut robot = RecordedRobot::new(&recorded, layout.joint_infos());
        robot.reset(None).unwrap();
        let err = robot.actuate(2).unwrap_err().to_string();
        assert!(err.contains("joint 2") && err.contains("joint 0"), "{err}");
        let err = {
            let mut robot = RecordedRobot::new(&recorded, layout.joint_infos());
            robot.reset(None).unwrap();
            robot.actuate(0).unwrap();
            robot.actuate(0).unwrap_err().to_string()
        };
        assert!(err.contains("ends after 1 actions"), "{err}");
    }
}
