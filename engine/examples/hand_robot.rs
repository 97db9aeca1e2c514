//! A hand-written robot: two doors, the second locked while the first is shut. It says what it
//! perceives (door angles, whether one seemed locked); the engine derives the rest.
use lockbox::experiment::{run, spec::LockboxSpec, TrialSpec, Watch};
use lockbox::robot::{JointInfo, JointKind, Limit, Perception, Robot, RobotError};

struct Doors(Vec<f64>);
impl Robot for Doors {
    fn describe(&self) -> Vec<JointInfo> {
        let door = |i: f64| JointInfo {
            name: format!("door{i}"),
            kind: JointKind::Revolute,
            location: lockbox::location::Location::planar(i, 0.0),
            limits: (0.0, 90.0),
            open: Limit::Hi,
        };
        vec![door(0.0), door(1.0)]
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.0 = vec![0.0, 0.0];
        Ok(self.0.clone())
    }
    fn actuate(&mut self, j: usize) -> Result<Perception, RobotError> {
        let locked = j == 1 && self.0[0] < 45.0;
        self.0[j] = if locked { self.0[j] } else { 90.0 - self.0[j] };
        Ok(Perception::completed(self.0.clone(), locked))
    }
}

fn main() {
    let doors = LockboxSpec {
        name: "doors".into(),
        family: "hand".into(),
        path: None,
        goals: vec![1],
    };
    let spec = TrialSpec::new(doors, "maxce");
    let record = run(&spec, &mut Doors(vec![]), None, Watch::default()).expect("a trial");
    println!("opened at step {:?} of 30", record.steps_to_open);
}
