//! Benchmarks live in `benches/`; this library holds what more than one of them needs.

use lockbox::belief::Belief;
use lockbox::history::Step;
use lockbox::robot::{Robot, Tracker};
use lockbox::sim::SimRobot;

/// Actuates `actions` on `robot` one by one, observing each reading into `belief`: the history
/// of the state a benchmark times (the planner replays it into its planning belief).
pub fn act(robot: &mut SimRobot, belief: &mut Belief, actions: Vec<usize>) -> Vec<Step> {
    let mut history = Vec::new();
    let mut tracker = Tracker::new(robot.describe());
    tracker.place(robot.positions());
    for j in actions {
        let obs = tracker.observe(j, &robot.actuate(j).unwrap()).unwrap();
        if let Some(locked) = obs.perceived_locked {
            belief.observe(j, &obs.config_before, locked);
        }
        history.push(Step {
            joint: j,
            config_before: obs.config_before,
            config_after: obs.config_after,
            observed: obs.perceived_locked,
            moved: obs.moved,
        });
    }
    history
}
