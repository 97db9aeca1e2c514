//! Which robots the command line allows a file to start or connect to.
//!
//! A robot address is a program to run (`exec:…`) or a host to connect to (`tcp://…`), and
//! files travel: a sweep file or a driver script someone was sent must not run a command or
//! open a connection just because it is run. So a file's robot is used only when the command
//! line grants it (`--allow-robot ADDRESS`, or a pattern); without a grant a file can do
//! nothing outside the engine. What the user types on the command line (`lockbox run --robot
//! X`) is its own grant and never passes through here.
//!
//! A grant is an exact address (compared as parsed, so quoting and spacing do not matter) or
//! a pattern in which `*` stands for any run of characters, matched against the address as
//! errors show it. A pattern starts with `tcp://` or `exec:`, so one grant never covers both
//! programs and connections.

use super::link::Address;

/// One `--allow-robot` value: an exact address or a pattern with `*`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RobotGrant {
    /// Exactly this robot.
    Exact(Address),
    /// Every robot whose address, as shown, matches this text (`*` = any characters).
    Pattern(String),
}

impl RobotGrant {
    /// Reads an address (`tcp://HOST:PORT`, `exec:COMMAND ARGS`) or a pattern with `*` in it
    /// (`tcp://127.0.0.1:*`, `exec:python3 my_robot.py *`).
    pub fn parse(text: &str) -> Result<RobotGrant, String> {
        let text = text.trim();
        if !text.contains('*') {
            return Address::parse(text).map(RobotGrant::Exact).map_err(|e| {
                format!("{e}; or give a pattern with *, e.g. tcp://127.0.0.1:* or \"exec:python3 my_robot.py *\"")
            });
        }
        if text.starts_with("tcp://") {
            Ok(RobotGrant::Pattern(text.to_string()))
        } else if text.starts_with("exec:") {
            // Spaced and quoted the way addresses are shown, so that the pattern compares with
            // the shown address word for word.
            let shown = Address::parse(text)?.to_string();
            Ok(RobotGrant::Pattern(shown))
        } else {
            Err(format!(
                "robot pattern {text:?}: start it with tcp:// or exec:, e.g. tcp://127.0.0.1:* (a grant never covers both programs and connections)"
            ))
        }
    }

    /// Whether this grant allows `address`.
    pub fn allows(&self, address: &Address) -> bool {
        match self {
            RobotGrant::Exact(granted) => granted == address,
            RobotGrant::Pattern(pattern) => wildcard_match(pattern, &address.to_string()),
        }
    }
}

/// The robots the command line allows files to use; none by default.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RobotGrants(Vec<RobotGrant>);

impl RobotGrants {
    /// No robot allowed: what a file gets unless the command line says otherwise.
    pub fn none() -> RobotGrants {
        RobotGrants::default()
    }

    /// These grants.
    pub fn new(grants: Vec<RobotGrant>) -> RobotGrants {
        RobotGrants(grants)
    }

    /// Whether some grant allows `address`.
    pub fn allows(&self, address: &Address) -> bool {
        self.0.iter().any(|g| g.allows(address))
    }

    /// `Ok` if `address` is allowed; otherwise why not, and the flag (for `grant`, an address
    /// or a pattern) that would allow it, for the caller to put after the file and line.
    pub fn check(&self, address: &Address, grant: &str) -> Result<(), String> {
        if self.allows(address) {
            return Ok(());
        }
        Err(format!(
            "the robot {address} is not allowed: a file may start a program or open a connection \
             only when the command line allows it, and nothing was started; if you trust this \
             file, allow the robot with {}",
            allow_flag(grant)
        ))
    }
}

/// `--allow-robot VALUE`, the value quoted so that a POSIX shell passes it as one argument.
pub(crate) fn allow_flag(value: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "/:._-+=@,".contains(c);
    let quoted = if value.chars().all(plain) {
        value.to_string()
    } else if !value.contains(['"', '$', '`', '\\', '!']) {
        format!("\"{value}\"")
    } else {
        format!("'{}'", value.replace('\'', r"'\''"))
    };
    format!("--allow-robot {quoted}")
}

/// Whether `text` matches `pattern`, in which `*` matches any run of characters (none
/// included) and every other character itself.
fn wildcard_match(pattern: &str, text: &str) -> bool {
    let (p, t): (Vec<char>, Vec<char>) = (pattern.chars().collect(), text.chars().collect());
    let (mut i, mut j) = (0, 0);
    // The last `*` seen and the text position it was last tried at: a mismatch after it
    // lets that star take one more character (enough for a `*`-only language: linear
    // backtracking, no exponential blow-up).
    let mut star: Option<(usize, usize)> = None;
    while j < t.len() {
        if i < p.len() && p[i] == '*' {
            star = Some((i, j));
            i += 1;
        } else if i < p.len() && p[i] == t[j] {
            i += 1;
            j += 1;
        } else if let Some((s, at)) = star {
            i = s + 1;
            j = at + 1;
            star = Some((s, at + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grants(values: &[&str]) -> RobotGrants {
        RobotGrants::new(
            values
                .iter()
                .map(|v| RobotGrant::parse(v).unwrap())
                .collect(),
        )
    }

    fn address(text: &str) -> Address {
        Address::parse(text).unwrap()
    }

    #[test]
    fn nothing_is_allowed_without_a_grant() {
        let none = RobotGrants::none();
        assert!(!none.allows(&address("tcp://127.0.0.1:5555")));
        assert!(!none.allows(&address("exec:python3 robot.py")));
    }

    #[test]
    fn an_exact_grant_compares_addresses_as_parsed() {
        let g = grants(&["exec:python3  'my robot.py' --fake"]);
        assert!(g.allows(&address("exec:python3 \"my robot.py\" --fake")));
        assert!(!g.allows(&address("exec:python3 'my robot.py'")));
        assert!(!g.allows(&address("exec:python3 'my robot.py' --fake --more")));
        let tcp = grants(&["tcp://127.0.0.1:5591"]);
        assert!(tcp.allows(&address("tcp://127.0.0.1:5591")));
        assert!(!tcp.allows(&address("tcp://127.0.0.1:5592")));
        assert!(!tcp.allows(&address("tcp://localhost:5591")));
    }

    #[test]
    fn a_pattern_matches_the_shown_address_with_stars_for_any_characters() {
        let ports = grants(&["tcp://127.0.0.1:*"]);
        assert!(ports.allows(&address("tcp://127.0.0.1:1")));
        assert!(ports.allows(&address("tcp://127.0.0.1:65535")));
        assert!(!ports.allows(&address("tcp://127.0.0.2:1")));
        // A tcp pattern never allows a program, nor an exec pattern a connection.
        assert!(!ports.allows(&address("exec:tcp://127.0.0.1:1")));
        let served = grants(&["exec:lockbox  serve-sim * --stdio"]);
        assert!(served.allows(&address(
            "exec:lockbox serve-sim lockboxes/robot.toml --stdio"
        )));
        assert!(served.allows(&address("exec:lockbox serve-sim a.toml b.toml --stdio")));
        assert!(!served.allows(&address("exec:lockbox serve-sim a.toml --stdio --x")));
        assert!(!served.allows(&address("exec:sh -c 'lockbox serve-sim a --stdio'")));
        // A word with spaces is matched as shown: quoted.
        let quoted = grants(&["exec:sh -c 'touch *'"]);
        assert!(quoted.allows(&address("exec:sh -c \"touch /tmp/x\"")));
        assert!(!quoted.allows(&address("exec:sh -c 'rm /tmp/x'")));
    }

    #[test]
    fn wildcards_backtrack_and_match_the_empty_run() {
        assert!(wildcard_match("a*b*c", "abc"));
        assert!(wildcard_match("a*b*c", "aXbYbZc"));
        assert!(!wildcard_match("a*b*c", "aXbYbZ"));
        assert!(wildcard_match("*", ""));
        assert!(wildcard_match("**x", "yx"));
        assert!(!wildcard_match("x", "xx"));
        assert!(wildcard_match("*aab", "aaaab"));
    }

    #[test]
    fn a_bad_grant_says_what_to_write() {
        let err = RobotGrant::parse("robot.local").unwrap_err();
        assert!(
            err.contains("tcp://HOST:PORT") && err.contains("pattern with *"),
            "{err}"
        );
        let err = RobotGrant::parse("*").unwrap_err();
        assert!(err.contains("start it with tcp:// or exec:"), "{err}");
        assert!(RobotGrant::parse("exec:a '*")
            .unwrap_err()
            .contains("not closed"));
    }

    #[test]
    fn a_refusal_names_the_robot_and_the_flag_quoted_for_a_shell() {
        let err = RobotGrants::none()
            .check(
                &address("exec:sh -c 'touch /tmp/x'"),
                "exec:sh -c 'touch /tmp/x'",
            )
            .unwrap_err();
        assert!(
            err.contains("the robot exec:sh -c 'touch /tmp/x' is not allowed"),
            "{err}"
        );
        assert!(
            err.ends_with("--allow-robot \"exec:sh -c 'touch /tmp/x'\""),
            "{err}"
        );
        assert_eq!(
            allow_flag("tcp://127.0.0.1:5591"),
            "--allow-robot tcp://127.0.0.1:5591"
        );
        assert_eq!(
            allow_flag(r#"exec:sh -c "echo $HOME""#),
            r#"--allow-robot 'exec:sh -c "echo $HOME"'"#
        );
        assert_eq!(
            allow_flag(r#"exec:say "it's""#),
            r#"--allow-robot 'exec:say "it'\''s"'"#
        );
    }
}
