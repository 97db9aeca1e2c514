//! The engine's layering (ARCHITECTURE.md, "Layers"): each module may use only modules of lower
//! layers, never one of its own layer or above, so there are no cycles. This test reads every
//! source file and checks each `crate::<module>` path outside comments against the table.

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
];

/// Test-only fixtures, compiled only under `cfg(test)`; they may use anything.
const UNLAYERED: &[&str] = &["test_support", "lib"];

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
