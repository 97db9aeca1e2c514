//! The engine's layering (ARCHITECTURE.md, "Layers"): each module may use only modules of lower
//! layers, never one of its own layer or above, so there are no cycles. This test reads every
//! source file and checks each `crate::<module>` path outside comments against the table; and
//! inside each module with parts, each part (a file or folder beside the module's `mod.rs`)
//! against the module's own table, the same way.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The layers, bottom first. Keep in step with ARCHITECTURE.md.
const LAYERS: &[&[&str]] = &[
    &["config", "rng", "location", "tie", "toml_position"],
    &["history", "robot", "truth"],
    &["layout", "belief", "bridge"],
    &["sim", "metrics", "recording"],
    &["strategy", "recorded"],
    &["bound"],
    &["script"],
    &["resolve"],
    &["experiment"],
    &["driver", "replay", "fit"],
    &["design"],
];

/// Test-only fixtures, compiled only under `cfg(test)`; they may use anything.
const UNLAYERED: &[&str] = &["test_support", "lib"];

/// The layers inside each module with parts, bottom first. A module's `mod.rs` (its root: what
/// it re-exports) and its `tests` are outside the table and may use every part. Keep in step
/// with ARCHITECTURE.md.
const INNER: &[(&str, &[&[&str]])] = &[
    (
        "belief",
        &[
            &["hypothesis", "math", "step", "definitional"],
            &["prior"],
            &["model"],
            &["joint"],
        ],
    ),
    ("bound", &[&["plan"], &["oracle"]]),
    (
        "bridge",
        &[&["protocol"], &["link"], &["client", "server", "grant"]],
    ),
    (
        "fit",
        &[
            &["likelihood"],
            &["table", "evidence"],
            &["optimize"],
            &["profile"],
            &["candidate"],
            &["group"],
            &["candidates_file", "simulate"],
            &["recover"],
            &["output"],
        ],
    ),
    (
        "design",
        &[&["boxes", "score"], &["file"], &["run"], &["output"]],
    ),
    ("layout", &[&["model", "error", "raw"], &["build"]]),
    ("metrics", &[&["variants"]]),
    (
        "script",
        &[
            &["limits", "convert", "output"],
            &["guard"],
            &["errors", "api"],
            &["host"],
            &["params"],
            &["score", "prior"],
        ],
    ),
    ("sim", &[&["detection"], &["simulated"]]),
    (
        "strategy",
        &[
            &["decision"],
            &["catalogue"],
            &["definitional", "expert"],
            &["lookahead"],
            &["plan"],
        ],
    ),
];

/// Modules whose parts are not layered yet, and why.
const INNER_NOT_YET: &[(&str, &str)] = &[(
    "experiment",
    "sweep and remote use each other; the trial specification (#22) reworks them",
)];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a source file belongs to: `src/belief/joint.rs` → `belief`.
fn module_of(src: &Path, file: &Path) -> String {
    let relative = file.strip_prefix(src).unwrap();
    let first = relative
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_str()
        .unwrap();
    first.trim_end_matches(".rs").to_string()
}

/// The modules a file names as `crate::<module>`, outside `//` comments.
fn used_modules(text: &str) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let after = &rest[at + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                used.insert(name);
            }
            rest = after;
        }
    }
    used
}

#[test]
fn every_module_uses_only_lower_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations = Vec::new();
    let mut seen = BTreeSet::new();
    for file in &files {
        let module = module_of(&src, file);
        seen.insert(module.clone());
        if UNLAYERED.contains(&module.as_str()) {
            continue;
        }
        let Some(own) = layer_of(&module) else {
            violations.push(format!(
                "module `{module}` is in no layer: add it to LAYERS and ARCHITECTURE.md"
            ));
            continue;
        };
        for used in used_modules(&fs::read_to_string(file).unwrap()) {
            if used == module || used == "test_support" {
                continue;
            }
            match layer_of(&used) {
                Some(layer) if layer < own => {}
                Some(layer) => violations.push(format!(
                    "{}: `{module}` (layer {own}) uses `crate::{used}` (layer {layer})",
                    file.strip_prefix(&src).unwrap().display()
                )),
                None => violations.push(format!(
                    "{}: uses `crate::{used}`, which is in no layer",
                    file.strip_prefix(&src).unwrap().display()
                )),
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layering violations:\n{}",
        violations.join("\n")
    );
    // The table names no module that does not exist.
    for layer in LAYERS {
        for module in *layer {
            assert!(
                seen.contains(*module),
                "LAYERS names `{module}`, which has no source file"
            );
        }
    }
}

#[test]
fn the_checker_sees_uses_and_ignores_comments() {
    let text = "use crate::belief::Belief; // crate::driver in a comment\n/// [`crate::bound`]\nlet x = crate::tie::tied(a, b);";
    let used: Vec<String> = used_modules(text).into_iter().collect();
    assert_eq!(used, ["belief", "tie"]);
}

/// The part of `module` a file under `src/<module>/` belongs to, and how deep it is (1: the
/// part's own file or `mod.rs`; 2 and more: a file inside the part's folder); `None` for the
/// module's `mod.rs`.
fn part_of(src: &Path, module: &str, file: &Path) -> Option<(String, usize)> {
    let relative = file.strip_prefix(src.join(module)).ok()?;
    let names: Vec<&str> = relative
        .components()
        .map(|c| c.as_os_str().to_str().unwrap())
        .collect();
    if names == ["mod.rs"] {
        return None;
    }
    let depth = if names.last() == Some(&"mod.rs") {
        names.len() - 1
    } else {
        names.len()
    };
    Some((names[0].trim_end_matches(".rs").to_string(), depth))
}

/// The parts of `module` a file `depth` levels inside it names, outside `//` comments: as
/// `crate::<module>::<part>`, or relatively (`super::<part>` from a part's own file,
/// `super::super::<part>` from a file inside a part's folder). Names that are not in `parts`
/// (items of the module's root) are left out.
fn used_parts(text: &str, module: &str, depth: usize, parts: &[&str]) -> BTreeSet<String> {
    let relative = "super::".repeat(depth);
    let prefixes = [format!("crate::{module}::"), relative];
    let mut used = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for prefix in &prefixes {
            let mut rest = code;
            while let Some(at) = rest.find(prefix.as_str()) {
                // `super::super::x` holds `super::x`: take a relative prefix only where it starts.
                let before = &code[..code.len() - rest.len() + at];
                let starts =
                    !before.ends_with(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == ':');
                let after = &rest[at + prefix.len()..];
                let name: String = after
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if starts && parts.contains(&name.as_str()) {
                    used.insert(name);
                }
                rest = after;
            }
        }
    }
    used
}

#[test]
fn every_part_of_a_module_uses_only_lower_parts() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut violations = Vec::new();
    for (module, layers) in INNER {
        let parts: Vec<&str> = layers.iter().flat_map(|l| l.iter().copied()).collect();
        let layer_of = |part: &str| layers.iter().position(|l| l.contains(&part));
        let mut files = Vec::new();
        rust_files(&src.join(module), &mut files);
        let mut seen = BTreeSet::new();
        for file in &files {
            let Some((part, depth)) = part_of(&src, module, file) else {
                continue;
            };
            seen.insert(part.clone());
            if part == "tests" {
                continue;
            }
            let shown = file.strip_prefix(&src).unwrap().display().to_string();
            let Some(own) = layer_of(&part) else {
                violations.push(format!(
                    "{shown}: part `{module}::{part}` is in no layer of {module}'s table: add it \
                     to INNER and ARCHITECTURE.md"
                ));
                continue;
            };
            let text = fs::read_to_string(file).unwrap();
            for used in used_parts(&text, module, depth, &parts) {
                if used == part {
                    continue;
                }
                let layer = layer_of(&used).unwrap();
                if layer >= own {
                    violations.push(format!(
                        "{shown}: `{module}::{part}` (layer {own}) uses `{module}::{used}` (layer \
                         {layer})"
                    ));
                }
            }
        }
        for part in &parts {
            assert!(
                seen.contains(*part),
                "INNER names `{module}::{part}`, which has no source file"
            );
        }
    }
    assert!(
        violations.is_empty(),
        "layering violations inside modules:\n{}",
        violations.join("\n")
    );
    // Every module with parts has a table, or a reason it has none yet.
    for entry in fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            let name = path.file_name().unwrap().to_str().unwrap();
            assert!(
                INNER.iter().any(|(m, _)| *m == name)
                    || INNER_NOT_YET.iter().any(|(m, _)| *m == name),
                "module `{name}` has parts but no table in INNER"
            );
        }
    }
}

#[test]
fn the_part_checker_reads_absolute_and_relative_paths() {
    let parts = ["api", "host", "limits"];
    let text = "use crate::script::host::engine;\nuse super::limits::X; // super::api in a comment\nuse super::super::api::Y;";
    // From a part's own file (depth 1): `super::limits`, and `super::super::api` is outside the
    // module, so not a part.
    let used: Vec<String> = used_parts(text, "script", 1, &parts).into_iter().collect();
    assert_eq!(used, ["host", "limits"]);
    // From a file inside a part's folder (depth 2): `super::limits` is a sibling in the part.
    let used: Vec<String> = used_parts(text, "script", 2, &parts).into_iter().collect();
    assert_eq!(used, ["api", "host"]);
}
