//! Paths as people wrote them: a layout path a sweep file names is joined to the sweep file's
//! folder (`scripts/` + `../lockboxes/robot.toml`), and results show it with the `.` and `..`
//! folded away (`lockboxes/robot.toml`), still relative to where the user ran the command.

use std::path::{Component, Path, PathBuf};

/// `path` with `.` components dropped and each `..` folding the folder before it, lexically
/// (without looking at the file system): `scripts/../lockboxes/robot.toml` →
/// `lockboxes/robot.toml`. A `..` with no folder before it stays (`../x`), and one at the root
/// of an absolute path is dropped (`/..` is `/`). Separators are the platform's.
///
/// ```
/// use lockbox_results::paths::normalise;
/// assert_eq!(normalise("scripts/../lockboxes/robot.toml"), "lockboxes/robot.toml");
/// assert_eq!(normalise("./a/./b/../c.toml"), "a/c.toml");
/// assert_eq!(normalise("../../x/../y.toml"), "../../y.toml");
/// ```
pub fn normalise(path: &str) -> String {
    normalise_path(Path::new(path))
        .to_string_lossy()
        .into_owned()
}

/// [`normalise`] on a [`Path`].
pub fn normalise_path(path: &Path) -> PathBuf {
    let mut parts: Vec<Component> = Vec::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => match parts.last() {
                Some(Component::Normal(_)) => {
                    parts.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => parts.push(part),
            },
            other => parts.push(other),
        }
    }
    if parts.is_empty() {
        return PathBuf::from(".");
    }
    parts.iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folds_dots_lexically() {
        let cases = [
            ("scripts/../lockboxes/robot.toml", "lockboxes/robot.toml"),
            ("lockboxes/robot.toml", "lockboxes/robot.toml"),
            ("./scripts/../lockboxes/a.toml", "lockboxes/a.toml"),
            ("a/b/c/../../d.toml", "a/d.toml"),
            ("../lockboxes/a.toml", "../lockboxes/a.toml"),
            ("x/../../a.toml", "../a.toml"),
            (
                "/work/scripts/../lockboxes/a.toml",
                "/work/lockboxes/a.toml",
            ),
            ("/../a.toml", "/a.toml"),
            ("a/..", "."),
            ("a//b.toml", "a/b.toml"),
        ];
        for (given, expected) in cases {
            assert_eq!(normalise(given), expected, "{given}");
        }
    }
}
