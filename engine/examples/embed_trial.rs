//! A trial embedded in a program: a layout, one `TrialSpec`, `run`, the metrics of every step.
use lockbox::experiment::{run, spec::LockboxSpec, TrialSpec, Watch};
use lockbox::layout::Layout;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../lockboxes/robot.toml");
    let layout = Layout::load(std::path::Path::new(path))?;
    let mut spec = TrialSpec::new(LockboxSpec::of_layout(&layout, Some(path)), "maxce");
    spec.seeds.sim = 3; // the simulated robot's noise; the policy's ties draw from seeds.strategy
    let mut robot = spec.sim_robot(&layout)?; // any `lockbox::robot::Robot` will do
    let record = run(&spec, &mut robot, Some(&layout.truth()), Watch::default())?;
    for row in &record.rows {
        let (t, m, joint) = (row.step, row.metrics, row.joint.map_or(-1, |j| j as i64));
        let (kl, h, left) = (m.kl_truth.unwrap_or(f64::NAN), m.entropy, m.not_opened);
        println!("t={t} joint={joint} kl_truth={kl:.4} entropy={h:.4} not_opened={left}");
    }
    let (solved, at) = (record.solved, record.steps_to_open);
    println!("solved: {solved}, steps to open {at:?}");
    Ok(())
}
