//! The line channel to a robot: a TCP connection or a child process's stdin/stdout, with a
//! per-call timeout.
//!
//! Both are read the same way: a thread reads lines (at most [`MAX_LINE_BYTES`] each) into a
//! channel, so that waiting for a reply is a `recv_timeout` whichever the transport. After a
//! timeout or a lost connection the link is broken for good: a late reply would otherwise be
//! taken for the answer to the next request.

use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::thread;
use std::time::{Duration, Instant};

use super::protocol::{quote, MAX_LINE_BYTES};

/// Where a robot is: `tcp://HOST:PORT`, or `exec:COMMAND ARGS` (a program started by the
/// engine, speaking on its stdin and stdout).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Address {
    /// A server listening on `host:port`.
    Tcp(String),
    /// A program and its arguments.
    Exec(Vec<String>),
}

impl Address {
    /// Reads `tcp://HOST:PORT` or `exec:COMMAND ARGS` (arguments split at spaces; `'…'` or
    /// `"…"` keep spaces in one argument).
    pub fn parse(text: &str) -> Result<Address, String> {
        let text = text.trim();
        if let Some(rest) = text.strip_prefix("tcp://") {
            let (host, port) = rest.rsplit_once(':').unwrap_or((rest, ""));
            if host.is_empty() || port.parse::<u16>().is_err() {
                return Err(format!(
                    "robot address {text:?}: write tcp://HOST:PORT, e.g. tcp://127.0.0.1:5555"
                ));
            }
            Ok(Address::Tcp(rest.to_string()))
        } else if let Some(rest) = text.strip_prefix("exec:") {
            let words = split_words(rest).map_err(|e| format!("robot address {text:?}: {e}"))?;
            if words.is_empty() {
                return Err(format!(
                    "robot address {text:?}: name a program after exec:, e.g. \"exec:python3 adapters/python/lockbox_robot.py\""
                ));
            }
            Ok(Address::Exec(words))
        } else {
            Err(format!(
                "robot address {text:?}: write tcp://HOST:PORT or \"exec:COMMAND ARGS\""
            ))
        }
    }
}

impl std::fmt::Display for Address {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Address::Tcp(at) => write!(f, "tcp://{at}"),
            Address::Exec(words) => {
                // Quoted where needed, so that the text parses back to the same words.
                let shown: Vec<String> = words
                    .iter()
                    .map(|w| {
                        match (
                            w.contains(char::is_whitespace) || w.is_empty(),
                            w.contains('\''),
                        ) {
                            (false, _) => w.clone(),
                            (true, false) => format!("'{w}'"),
                            (true, true) => format!("\"{w}\""),
                        }
                    })
                    .collect();
                write!(f, "exec:{}", shown.join(" "))
            }
        }
    }
}

/// Splits a command line at spaces, quotes keeping spaces inside one word.
fn split_words(text: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut quote: Option<char> = None;
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.get_or_insert_with(String::new).push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                word.get_or_insert_with(String::new);
            }
            (None, c) if c.is_whitespace() => words.extend(word.take()),
            (None, c) => word.get_or_insert_with(String::new).push(c),
        }
    }
    if let Some(q) = quote {
        return Err(format!("the quote {q} is not closed"));
    }
    words.extend(word);
    Ok(words)
}

/// What the reading thread hands over.
type Received = Result<Option<String>, String>;

/// An open line channel to a robot.
pub(crate) struct Link {
    address: Address,
    /// Lines to the writing thread, which answers each with how the write went: a robot that
    /// stops reading (its pipe or socket buffer full) cannot block the engine past a timeout.
    writer: Option<mpsc::Sender<String>>,
    written: Receiver<io::Result<()>>,
    lines: Receiver<Received>,
    child: Option<Child>,
    /// The connection, to shut when the link is dropped: its reading and writing threads then
    /// end, even if the robot neither closes nor reads.
    socket: Option<TcpStream>,
    broken: Option<String>,
}

impl Link {
    /// Connects to (or starts) the robot at `address`, waiting at most `timeout` for a TCP
    /// connection.
    pub(crate) fn open(address: &Address, timeout: Duration) -> Result<Link, String> {
        let mut socket = None;
        let (writer, reader, child): (Box<dyn Write + Send>, Box<dyn Read + Send>, _) =
            match address {
                Address::Tcp(at) => {
                    let stream = connect(at, timeout)?;
                    let clone = || {
                        stream
                            .try_clone()
                            .map_err(|e| format!("{address}: cannot read the connection: {e}"))
                    };
                    let reader = clone()?;
                    socket = Some(clone()?);
                    (Box::new(stream), Box::new(reader), None)
                }
                Address::Exec(words) => {
                    let mut command = Command::new(&words[0]);
                    command
                        .args(&words[1..])
                        .stdin(Stdio::piped())
                        .stdout(Stdio::piped())
                        .stderr(Stdio::inherit());
                    // Its own process group: a Ctrl-C at the terminal goes to the engine, which
                    // ends the session cleanly, and not straight to the robot mid-action.
                    #[cfg(unix)]
                    std::os::unix::process::CommandExt::process_group(&mut command, 0);
                    let mut child = command
                        .spawn()
                        .map_err(|e| format!("{address}: cannot start {:?}: {e}", words[0]))?;
                    let stdin = child.stdin.take().expect("piped stdin");
                    let stdout = child.stdout.take().expect("piped stdout");
                    (Box::new(stdin), Box::new(stdout), Some(child))
                }
            };
        let (lines_out, lines_in) = mpsc::channel::<String>();
        let (report, written) = mpsc::channel();
        thread::spawn(move || {
            let mut writer = writer;
            for line in lines_in {
                let sent = writer
                    .write_all(line.as_bytes())
                    .and_then(|()| writer.write_all(b"\n"))
                    .and_then(|()| writer.flush());
                let failed = sent.is_err();
                if report.send(sent).is_err() || failed {
                    return;
                }
            }
        });
        let (send, lines) = mpsc::channel();
        thread::spawn(move || {
            let mut reader = Lines::new(reader);
            loop {
                let line = read_line(&mut reader);
                let end = !matches!(line, Ok(Some(_)));
                if send.send(line).is_err() || end {
                    return;
                }
            }
        });
        Ok(Link {
            address: address.clone(),
            writer: Some(lines_out),
            written,
            lines,
            child,
            socket,
            broken: None,
        })
    }

    /// The address, for messages.
    pub(crate) fn address(&self) -> &Address {
        &self.address
    }

    /// Sends one line (a newline is added), waiting at most `timeout` for it to be taken.
    pub(crate) fn send(&mut self, line: &str, timeout: Duration) -> Result<(), String> {
        if let Some(why) = &self.broken {
            return Err(why.clone());
        }
        let writer = self.writer.as_ref().expect("open until dropped");
        if writer.send(line.to_string()).is_err() {
            return Err(self.break_with("the connection is lost".to_string()));
        }
        match self.written.recv_timeout(timeout) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(e)) => Err(self.break_with(format!("the connection is lost ({e})"))),
            Err(RecvTimeoutError::Disconnected) => {
                Err(self.break_with("the connection is lost".to_string()))
            }
            Err(RecvTimeoutError::Timeout) => Err(self.break_with(format!(
                "the robot took no request for {} s: it is not reading (the per-call timeout: raise `robot_timeout`)",
                timeout.as_secs_f64()
            ))),
        }
    }

    /// The next line, waiting at most `timeout`; `what` names the awaited reply in errors.
    pub(crate) fn receive(&mut self, timeout: Duration, what: &str) -> Result<String, String> {
        if let Some(why) = &self.broken {
            return Err(why.clone());
        }
        let received = match self.lines.recv_timeout(timeout) {
            Ok(Ok(Some(line))) => return Ok(line),
            Ok(Ok(None)) | Err(RecvTimeoutError::Disconnected) => {
                let ended = self
                    .exit_status()
                    .map_or(String::new(), |s| format!("; {s}"));
                format!("the robot closed the connection while {what}{ended}")
            }
            Ok(Err(e)) => format!("the connection failed while {what}: {e}"),
            Err(RecvTimeoutError::Timeout) => format!(
                "no reply within {} s while {what} (the per-call timeout: raise `robot_timeout`)",
                timeout.as_secs_f64()
            ),
        };
        Err(self.break_with(received))
    }

    fn break_with(&mut self, why: String) -> String {
        let why = format!("{}: {why}", self.address);
        self.broken = Some(format!("{why} (the session is over)"));
        why
    }

    /// How the child ended, if it has.
    fn exit_status(&mut self) -> Option<String> {
        let child = self.child.as_mut()?;
        // The pipe closes a moment before the process is reaped.
        let until = Instant::now() + Duration::from_millis(500);
        while Instant::now() < until {
            if let Ok(Some(status)) = child.try_wait() {
                return Some(format!("the program exited with {status}"));
            }
            thread::sleep(Duration::from_millis(10));
        }
        None
    }
}

impl Drop for Link {
    /// Closes the channel; a child gets a moment to exit on its own, then is killed.
    fn drop(&mut self) {
        drop(self.writer.take());
        if let Some(socket) = self.socket.take() {
            let _ = socket.shutdown(std::net::Shutdown::Both);
        }
        if let Some(mut child) = self.child.take() {
            // Polled finely: a sweep through exec ends a session per trial.
            let until = Instant::now() + Duration::from_secs(2);
            while Instant::now() < until {
                if let Ok(Some(_)) = child.try_wait() {
                    return;
                }
                thread::sleep(Duration::from_millis(1));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

fn connect(at: &str, timeout: Duration) -> Result<TcpStream, String> {
    let addresses: Vec<_> = at
        .to_socket_addrs()
        .map_err(|e| format!("tcp://{at}: cannot resolve the address: {e}"))?
        .collect();
    let mut last = None;
    for address in addresses {
        match TcpStream::connect_timeout(&address, timeout) {
            Ok(stream) => {
                // One small line per message: send it now, not after 40 ms.
                let _ = stream.set_nodelay(true);
                return Ok(stream);
            }
            Err(e) => last = Some(e),
        }
    }
    Err(match last {
        Some(e) => format!("tcp://{at}: cannot connect: {e} (is the robot's server running?)"),
        None => format!("tcp://{at}: the address resolves to nothing"),
    })
}

/// What [`Lines::next_line`] found.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Next {
    /// One whole line, without its end.
    Line(String),
    /// A line that cannot be read (longer than [`MAX_LINE_BYTES`], or not UTF-8): the text of
    /// the error, quoting its start. The line has been skipped; the next one may be fine.
    Bad(String),
    /// Nothing more for now: the stream's read timeout passed mid-wait (what had arrived of a
    /// line is kept for the next call).
    Waiting,
    /// The end of the stream.
    End,
}

/// A line reader that never holds more than [`MAX_LINE_BYTES`] of one line, whatever the peer
/// sends: an overlong line is skipped as it streams in (so a 100 MiB line costs no memory),
/// and a read timeout on the stream returns [`Next::Waiting`] without losing the part of a
/// line already read, so a server can look at its clock and its stop flag between reads.
pub(crate) struct Lines<R> {
    reader: BufReader<R>,
    line: Vec<u8>,
    /// The start of an overlong line being skipped, for its error message.
    skipping: Option<String>,
}

impl<R: Read> Lines<R> {
    /// Reads lines from `reader`.
    pub(crate) fn new(reader: R) -> Lines<R> {
        Lines {
            reader: BufReader::new(reader),
            line: Vec::new(),
            skipping: None,
        }
    }

    /// The next line, a bad line's error, a timeout, or the end; `Err` only for a failed read.
    pub(crate) fn next_line(&mut self) -> io::Result<Next> {
        loop {
            let buffer = match self.reader.fill_buf() {
                Ok(buffer) => buffer,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                    ) =>
                {
                    return Ok(Next::Waiting)
                }
                Err(e) => return Err(e),
            };
            if buffer.is_empty() {
                // The end: a last line without its newline is still a line.
                return Ok(match self.skipping.take() {
                    Some(start) => Next::Bad(too_long(&start)),
                    None if self.line.is_empty() => Next::End,
                    None => self.finish_line(),
                });
            }
            let newline = buffer.iter().position(|&b| b == b'\n');
            let taken = newline.map_or(buffer.len(), |at| at + 1);
            if self.skipping.is_none() {
                let chunk = &buffer[..newline.unwrap_or(buffer.len())];
                if self.line.len() + chunk.len() > MAX_LINE_BYTES {
                    let mut start = std::mem::take(&mut self.line);
                    start.extend_from_slice(&chunk[..chunk.len().min(80)]);
                    start.truncate(80);
                    self.skipping = Some(String::from_utf8_lossy(&start).to_string());
                } else {
                    self.line.extend_from_slice(chunk);
                }
            }
            self.reader.consume(taken);
            if newline.is_some() {
                return Ok(match self.skipping.take() {
                    Some(start) => Next::Bad(too_long(&start)),
                    None => self.finish_line(),
                });
            }
        }
    }

    fn finish_line(&mut self) -> Next {
        let mut bytes = std::mem::take(&mut self.line);
        while matches!(bytes.last(), Some(b'\r')) {
            bytes.pop();
        }
        match String::from_utf8(bytes) {
            Ok(line) => Next::Line(line),
            Err(e) => {
                let start = String::from_utf8_lossy(e.as_bytes()).to_string();
                Next::Bad(format!(
                    "a line that is not UTF-8: received {}",
                    quote(&start)
                ))
            }
        }
    }
}

fn too_long(start: &str) -> String {
    format!(
        "a line longer than {MAX_LINE_BYTES} bytes: received {}",
        quote(&format!("{start}…"))
    )
}

/// One line without its end, `None` at the end of the stream; a line longer than
/// [`MAX_LINE_BYTES`] or not UTF-8 is an error naming its start (and is skipped). For streams
/// without a read timeout.
fn read_line<R: Read>(lines: &mut Lines<R>) -> Received {
    loop {
        match lines.next_line() {
            Ok(Next::Waiting) => continue,
            Ok(Next::Line(line)) => return Ok(Some(line)),
            Ok(Next::End) => return Ok(None),
            Ok(Next::Bad(e)) => return Err(e),
            Err(e) => return Err(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_addresses() {
        assert_eq!(
            Address::parse("tcp://127.0.0.1:5555"),
            Ok(Address::Tcp("127.0.0.1:5555".into()))
        );
        assert_eq!(
            Address::parse("exec:python3 'my adapter.py' --fake"),
            Ok(Address::Exec(vec![
                "python3".into(),
                "my adapter.py".into(),
                "--fake".into()
            ]))
        );
        let quoted = Address::parse(r#"exec:sh -c "tee log | python3 'a b.py'""#).unwrap();
        assert_eq!(Address::parse(&quoted.to_string()), Ok(quoted));
        assert!(Address::parse("tcp://host")
            .unwrap_err()
            .contains("tcp://HOST:PORT"));
        assert!(Address::parse("exec:  ")
            .unwrap_err()
            .contains("name a program"));
        assert!(Address::parse("exec:a 'b")
            .unwrap_err()
            .contains("not closed"));
        assert!(Address::parse("robot.local:5").is_err());
    }

    #[test]
    fn reads_lines_with_a_limit() {
        let mut input = Lines::new(io::Cursor::new(b"one\r\ntwo\nthree".to_vec()));
        assert_eq!(read_line(&mut input), Ok(Some("one".into())));
        assert_eq!(read_line(&mut input), Ok(Some("two".into())));
        assert_eq!(read_line(&mut input), Ok(Some("three".into())));
        assert_eq!(read_line(&mut input), Ok(None));
        let mut long = vec![b'x'; MAX_LINE_BYTES + 10];
        long.extend_from_slice(b"\nafter\n");
        let mut long = Lines::new(io::Cursor::new(long));
        assert!(read_line(&mut long).unwrap_err().contains("longer than"));
        assert_eq!(
            read_line(&mut long),
            Ok(Some("after".into())),
            "the long line skipped"
        );
        let mut bad = Lines::new(io::Cursor::new(b"\xff\xfe\nok\n".to_vec()));
        assert!(read_line(&mut bad).unwrap_err().contains("not UTF-8"));
        assert_eq!(read_line(&mut bad), Ok(Some("ok".into())));
    }

    /// A reader that hands out its bytes in pieces, with a timeout between each.
    struct Trickle(Vec<Vec<u8>>);

    impl Read for Trickle {
        fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
            if self.0.is_empty() {
                return Ok(0);
            }
            let mut piece = self.0.remove(0);
            if piece.is_empty() {
                return Err(io::ErrorKind::WouldBlock.into());
            }
            let n = piece.len().min(out.len());
            out[..n].copy_from_slice(&piece[..n]);
            piece.drain(..n);
            if !piece.is_empty() {
                self.0.insert(0, piece);
            }
            Ok(n)
        }
    }

    #[test]
    fn keeps_a_partial_line_across_timeouts() {
        let pieces = [&b"hel"[..], b"", b"lo\nwor", b"", b"ld"];
        let mut lines = Lines::new(Trickle(pieces.iter().map(|p| p.to_vec()).collect()));
        let mut got = Vec::new();
        loop {
            match lines.next_line().unwrap() {
                Next::End => break,
                next => got.push(next),
            }
        }
        assert_eq!(
            got,
            [
                Next::Waiting,
                Next::Line("hello".into()),
                Next::Waiting,
                Next::Line("world".into())
            ]
        );
    }

    #[test]
    fn never_holds_more_than_one_line_limit() {
        // 8 MiB of one line, streamed: skipped, with its start quoted, and the buffer bounded.
        let mut long = vec![b'y'; 8 * MAX_LINE_BYTES];
        long.push(b'\n');
        let mut lines = Lines::new(io::Cursor::new(long));
        let Next::Bad(e) = lines.next_line().unwrap() else {
            panic!("an overlong line is an error")
        };
        assert!(e.contains("longer than") && e.contains("yyyy"), "{e}");
        assert!(lines.line.capacity() <= 2 * MAX_LINE_BYTES);
        assert_eq!(lines.next_line().unwrap(), Next::End);
    }
}
