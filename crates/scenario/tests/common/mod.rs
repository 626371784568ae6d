//! The shipped scenarios, for the tests that go over all of them.

use std::path::{Path, PathBuf};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every shipped scenario, `pipelines/*/*.json` and `tests/scenes/*.json`, with its text: the
/// path relative to the root, sorted.
pub fn shipped() -> Vec<(String, String)> {
    let root = root();
    let json_in = |dir: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "json") && p.is_file())
            .collect();
        v.sort();
        v
    };
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(root.join("pipelines")).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()).collect();
    dirs.sort();
    dirs.push(root.join("tests/scenes"));
    let files: Vec<(String, String)> = dirs
        .iter()
        .flat_map(|d| json_in(d))
        .map(|p| {
            let name = p.strip_prefix(&root).unwrap().display().to_string();
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, text)
        })
        .collect();
    assert!(files.len() >= 20, "expected the shipped scenarios, found {}", files.len());
    files
}
