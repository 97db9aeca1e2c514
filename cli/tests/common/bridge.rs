//! Helpers of the bridge tests: the `lockbox` program, servers started for a test (and stopped
//! by their id when it ends), a scripted robot that misbehaves on cue, recordings read back.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::thread;
use std::time::Duration;

use super::repo;

/// The `lockbox` program built for these tests.
pub fn lockbox() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lockbox"));
    command.current_dir(repo());
    command
}

/// The robot address of `lockbox serve-sim LAYOUT --stdio`, started by the engine itself.
pub fn serve_sim_exec(layout: &str) -> String {
    format!(
        "exec:{} serve-sim {layout} --stdio",
        env!("CARGO_BIN_EXE_lockbox")
    )
}

/// Runs `lockbox ARGS` to the end.
pub fn run(args: &[&str]) -> Output {
    lockbox().args(args).output().expect("lockbox runs")
}

/// The text of a stream of an output.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Panics with both streams unless the run succeeded.
pub fn succeeded(output: &Output) {
    assert!(
        output.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        output.status,
        text(&output.stdout),
        text(&output.stderr)
    );
}

/// A server process started for a test; killed (by its own id) when dropped.
pub struct Server {
    child: Child,
    /// `tcp://HOST:PORT`, from the first line it printed.
    pub address: String,
}

impl Server {
    /// Starts `command`, which must print `listening on tcp://HOST:PORT…` first.
    pub fn start(mut command: Command) -> Server {
        let mut child = command
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the server starts");
        let mut first = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut first)
            .unwrap();
        let address = first
            .split_whitespace()
            .find(|w| w.starts_with("tcp://"))
            .unwrap_or_else(|| panic!("no address in {first:?}"))
            .to_string();
        Server { child, address }
    }

    /// `lockbox serve-sim LAYOUT` on a free port.
    pub fn serve_sim(layout: &str) -> Server {
        let mut command = lockbox();
        command.args(["serve-sim", layout, "--listen", "127.0.0.1:0"]);
        Server::start(command)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `python3`, or a panic that says it is missing (CI has it: a silent pass would hide that the
/// adapter went untested).
pub fn python3() -> Command {
    let found = Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "python3 is not installed: the Python adapter's tests need it (install Python 3, standard library only)"
    );
    let mut command = Command::new("python3");
    command.current_dir(repo());
    command
}

/// What the scripted robot does wrong, at the request with id `at`.
#[derive(Clone, Debug)]
pub enum Misstep {
    /// Answers with this line instead.
    Line(String),
    /// Answers correctly, but with `field` set to `value` (a JSON text).
    Field(&'static str, &'static str),
    /// Waits this long, then answers correctly.
    Sleep(Duration),
    /// Closes the connection without answering.
    Close,
}

/// A two-joint robot (a door and a drawer that always move) on a free port, that makes
/// `misstep` at request `at` (hello is request 0, reset 1, the first actuate 2). Serves one
/// connection in a thread of the test.
pub fn scripted_robot(at: u64, misstep: Misstep) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let address = format!("tcp://{}", listener.local_addr().unwrap());
    thread::spawn(move || {
        let Ok((stream, _)) = listener.accept() else {
            return;
        };
        let mut writer = stream.try_clone().unwrap();
        let mut positions = [0.0f64, 0.0];
        for line in BufReader::new(stream).lines() {
            let Ok(line) = line else { return };
            let request: serde_json::Value = serde_json::from_str(&line).unwrap();
            let id = request["id"].as_u64().unwrap();
            let mut reply = match request["type"].as_str().unwrap() {
                "hello" => {
                    serde_json::json!({"id": id, "type": "hello", "protocol": 1, "robot": "scripted", "joints": [
                    {"name": "door", "kind": "revolute", "limits": [0.0, 90.0], "location": [0.0, 0.0], "open": "hi"},
                    {"name": "drawer", "kind": "prismatic", "limits": [0.0, 30.0], "location": [1.0, 0.0], "open": "hi"}]})
                }
                "reset" => {
                    positions = [0.0, 0.0];
                    serde_json::json!({"id": id, "type": "reset", "positions": positions})
                }
                "actuate" => {
                    let j = request["joint"].as_u64().unwrap() as usize;
                    let hi = [90.0, 30.0][j];
                    positions[j] = if positions[j] > 0.0 { 0.0 } else { hi };
                    serde_json::json!({"id": id, "type": "actuate", "joint": j, "locked": false,
                        "positions": positions, "failed_phase": null, "seconds": 0.5})
                }
                _ => serde_json::json!({"id": id, "type": "bye"}),
            };
            let line = if id == at {
                match &misstep {
                    Misstep::Line(line) => line.clone(),
                    Misstep::Field(field, value) => {
                        reply[*field] = serde_json::from_str(value).unwrap();
                        reply.to_string()
                    }
                    Misstep::Sleep(pause) => {
                        thread::sleep(*pause);
                        reply.to_string()
                    }
                    Misstep::Close => return,
                }
            } else {
                reply.to_string()
            };
            if writeln!(writer, "{line}").is_err() {
                return;
            }
        }
    });
    address
}

/// Interrupts `child` as a Ctrl-C does (SIGINT, by its id) and waits for it: its stderr, after
/// checking that it stopped with status 130.
pub fn interrupt(child: Child) -> String {
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let output = child.wait_with_output().unwrap();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    stderr
}

/// The events of a recording, as JSON values (the header first).
pub fn recording_lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The events of type `event` in a recording.
pub fn events<'a>(lines: &'a [serde_json::Value], event: &str) -> Vec<&'a serde_json::Value> {
    lines.iter().filter(|l| l["event"] == event).collect()
}
