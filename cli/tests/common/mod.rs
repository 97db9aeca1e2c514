//! Paths and layouts of the repository, shared by the end-to-end tests.
#![allow(dead_code)] // each test crate uses its own subset

use std::path::{Path, PathBuf};

use lockbox::layout::Layout;

/// The repository root (the workspace folder).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Every shipped layout file, sorted by name.
pub fn shipped_layout_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join("lockboxes"))
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "toml"))
        .collect();
    files.sort();
    files
}

/// Every shipped layout, loaded, sorted by file name.
pub fn shipped_layouts() -> Vec<Layout> {
    shipped_layout_files()
        .iter()
        .map(|p| Layout::load(p).unwrap_or_else(|err| panic!("{err}")))
        .collect()
}

/// The shipped layout `lockboxes/<file>` (e.g. `robot.toml`).
pub fn load_layout(file: &str) -> Layout {
    Layout::load(&repo().join("lockboxes").join(file)).unwrap_or_else(|err| panic!("{err}"))
}

/// A fresh, empty folder `name` under this test binary's own scratch folder `area`.
pub fn scratch_folder(area: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(area).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `text` to `dir/name` (making folders) and returns the path as text.
pub fn write_file(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}
pub mod bridge;

/// A trial's settings as the tests below write them, turned into a trial specification by
/// [`spec_of`]: the goals, steps, Beta prior, seeds, whether to keep the scores, parents.
#[derive(Clone, Copy, Debug)]
pub struct Setup<'a> {
    pub goals: &'a [usize],
    pub steps: usize,
    pub beta: lockbox::belief::BetaPrior,
    pub seeds: lockbox::experiment::TrialSeeds,
    pub trace: bool,
    pub parents: usize,
}

/// The trial specification of `setup` (its prior and policy named by the caller's objects).
pub fn spec_of(setup: &Setup) -> lockbox::experiment::TrialSpec {
    use lockbox::experiment::spec::LockboxSpec;
    let lockbox = LockboxSpec {
        name: "test".into(),
        family: "test".into(),
        path: None,
        goals: setup.goals.to_vec(),
    };
    let mut spec = lockbox::experiment::TrialSpec::new(lockbox, "test");
    spec.steps = setup.steps;
    spec.seeds = setup.seeds;
    spec.belief.alpha = setup.beta.alpha;
    spec.belief.beta = Some(setup.beta.beta);
    spec.belief.parents = setup.parents;
    spec
}

/// `setup` run on any robot with the caller's prior and strategy (`experiment::run_custom`).
pub fn run_trial(
    setup: &Setup,
    robot: &mut dyn lockbox::robot::Robot,
    truth: Option<&lockbox::truth::Truth>,
    prior: &mut dyn lockbox::belief::Prior,
    strategy: &mut dyn lockbox::strategy::Strategy,
) -> Result<lockbox::experiment::TrialRecord, lockbox::experiment::TrialError> {
    let watch = lockbox::experiment::Watch {
        trace: setup.trace,
        ..lockbox::experiment::Watch::default()
    };
    lockbox::experiment::run_custom(&spec_of(setup), robot, truth, prior, strategy, watch)
}

/// `setup` on the simulated robot of `layout` (its goals, whatever `setup` says), perceiving
/// locks by `detection`, measured against the layout's truth.
pub fn run_simulated(
    layout: &Layout,
    detection: lockbox::sim::DetectionMode,
    setup: &Setup,
    prior: &mut dyn lockbox::belief::Prior,
    strategy: &mut dyn lockbox::strategy::Strategy,
) -> Result<lockbox::experiment::TrialRecord, lockbox::experiment::TrialError> {
    let setup = Setup {
        goals: layout.goals(),
        ..*setup
    };
    let mut spec = spec_of(&setup);
    spec.detection = detection.into();
    let mut robot = spec.sim_robot(layout)?;
    let watch = lockbox::experiment::Watch {
        trace: setup.trace,
        ..lockbox::experiment::Watch::default()
    };
    let truth = layout.truth();
    let robot = lockbox::robot::TrialRobot::knowing(&mut robot);
    lockbox::experiment::run_custom(&spec, robot, Some(&truth), prior, strategy, watch)
}
