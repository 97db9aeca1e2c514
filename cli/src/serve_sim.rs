//! `lockbox serve-sim LAYOUT --listen HOST:PORT`: the simulated robot served over the robot
//! protocol, a test partner for adapters and a check of the bridge.

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicUsize;
use std::sync::atomic::Ordering::{self, SeqCst};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{bail, Context};
use lockbox::bridge::server::{serve_listener, serve_session, Limits, SessionEnd};
use lockbox::experiment::resume::restore;
use lockbox::layout::Layout;
use lockbox::recording::Recording;
use lockbox::rng::rng_from_seed;
use lockbox::robot::{JointInfo, Perception, Robot, RobotError};
use lockbox::sim::SimRobot;

use crate::robot_options::RobotOptions;

/// Serve the simulated robot of a layout over the robot protocol (docs/robot-protocol.md).
#[derive(clap::Args)]
pub struct Args {
    /// The layout file.
    layout: PathBuf,
    /// Where to listen, HOST:PORT (port 0 picks a free one; the address is printed).
    #[arg(long, value_name = "HOST:PORT", required_unless_present = "stdio")]
    listen: Option<String>,
    /// Speak the protocol on stdin/stdout instead, one session (for `--robot "exec:…"`).
    #[arg(long, conflicts_with = "listen")]
    stdio: bool,
    /// Seed of the robot's generator until a `reset` brings its own.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Close a TCP session that sends no request for this many seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0, value_parser = positive_seconds)]
    idle_timeout: f64,
    /// End a TCP session whose client does not take a reply within this many seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0, value_parser = positive_seconds)]
    write_timeout: f64,
    /// Serve at most this many TCP sessions at once (each has a simulator of its own).
    #[arg(long, value_name = "N", default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..))]
    max_sessions: u32,
    #[command(flatten)]
    robot: RobotOptions,
    /// A testing aid: the process ends at once, as a crashed robot would — no reply, no
    /// goodbye — when asked for its action K + 1 (counting every session's actions).
    #[arg(long, value_name = "K")]
    die_after: Option<usize>,
    /// A testing aid: each session's box starts where this recording left it (reset with the
    /// recorded seed, then the recorded actions replayed and checked), as a real box stays
    /// where the arm left it — so that `lockbox run --resume` can continue the trial on a
    /// simulator whose process ended.
    #[arg(long, value_name = "RECORDING")]
    restore: Option<PathBuf>,
}

/// The simulator of a session, ending the process at the action `--die-after` names.
struct Dying {
    sim: SimRobot,
    left: Option<Arc<AtomicUsize>>,
}

impl Robot for Dying {
    fn describe(&self) -> Vec<JointInfo> {
        self.sim.describe()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RobotError> {
        self.sim.reset(seed)
    }
    fn actuate(&mut self, joint: usize) -> Result<Perception, RobotError> {
        if let Some(left) = &self.left {
            // Every session's actions count against the one K.
            if left
                .fetch_update(SeqCst, SeqCst, |k| k.checked_sub(1))
                .is_err()
            {
                errln!("--die-after: ending the process before this action, as asked");
                std::process::exit(3);
            }
        }
        self.sim.actuate(joint)
    }
    fn state(&mut self) -> Result<Vec<f64>, RobotError> {
        self.sim.state()
    }
}

/// A number of seconds above zero and at most a day.
fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s > 0.0 && s <= 86_400.0 => Ok(s),
        _ => Err(format!(
            "{text:?} is not a number of seconds above 0 and at most 86400"
        )),
    }
}

/// Serves until Ctrl-C (or, with `--stdio`, until the session ends).
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let layout = Layout::load(&args.layout)?;
    let detection = args.robot.detection()?;
    let name = format!("serve-sim {}", layout.name());
    let mut start = SimRobot::new(&layout, rng_from_seed(args.seed)).with_detection(detection);
    if let Some(path) = &args.restore {
        let recording = Recording::load(path).context("--restore")?;
        restore(&mut start, &recording)
            .map_err(|why| anyhow::anyhow!("--restore {}: {why}", path.display()))?;
    }
    let left = args.die_after.map(|k| Arc::new(AtomicUsize::new(k)));
    let robot = || -> Box<dyn Robot + Send> {
        Box::new(Dying {
            sim: start.clone(),
            left: left.clone(),
        })
    };
    if args.stdio {
        let mut sim = robot();
        let stdin = std::io::stdin().lock();
        let stdout = std::io::stdout().lock();
        match serve_session(sim.as_mut(), &name, stdin, stdout) {
            // The engine went away mid-reply: its session is over, nothing to report.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
            ended => {
                ended.context("serving on stdin/stdout")?;
            }
        }
        return Ok(ExitCode::SUCCESS);
    }
    let at = args.listen.as_deref().expect("clap requires --listen");
    let listener =
        TcpListener::bind(at).with_context(|| format!("--listen {at}: cannot listen"))?;
    let local = listener.local_addr().context("the listening address")?;
    let stop = crate::interrupt::stop_flag();
    // The first line says where: tests and scripts that asked for port 0 read it.
    outln!(
        "listening on tcp://{local} ({}, {detection}); Ctrl-C to stop",
        layout.name()
    );
    let limits = Limits {
        idle: Duration::from_secs_f64(args.idle_timeout),
        write: Duration::from_secs_f64(args.write_timeout),
        sessions: args.max_sessions as usize,
    };
    let log = |peer: &str, ended: std::io::Result<SessionEnd>| match ended {
        Ok(SessionEnd::Bye) => errln!("{peer}: session ended (bye)"),
        Ok(SessionEnd::Closed) => errln!("{peer}: connection closed without bye"),
        Ok(SessionEnd::Idle) => errln!(
            "{peer}: no request for {} s, session closed",
            args.idle_timeout
        ),
        Ok(SessionEnd::Stopped) => errln!("{peer}: session ended by the stop"),
        Err(e) => errln!("{peer}: connection failed: {e}"),
    };
    serve_listener(&listener, &name, &robot, limits, stop, &log)
        .with_context(|| format!("serving on {local}"))?;
    if !stop.load(Ordering::SeqCst) {
        bail!("the server stopped unexpectedly");
    }
    errln!("stopped");
    Ok(ExitCode::SUCCESS)
}
