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
