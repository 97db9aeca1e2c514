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
