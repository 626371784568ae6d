//! Helpers for the tests that run the stages as a user would: the geometry stages (built by
//! `cargo build --release --bins`, as `make test` does first) make a model from a scene in
//! tests/scenes, and solve-static (built by cargo for these tests) solves it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("workspace root")
}

/// A scene file of tests/scenes.
pub fn scene(name: &str) -> PathBuf {
    root().join("tests/scenes").join(name)
}

/// A stage binary: solve-static from cargo, the others beside the test executable's
/// profile directory (target/<profile>/).
pub fn bin(name: &str) -> PathBuf {
    if name == "solve-static" {
        return PathBuf::from(env!("CARGO_BIN_EXE_solve-static"));
    }
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(|d| d.parent()).expect("target/<profile>/deps");
    let path = dir.join(name);
    assert!(
        path.exists(),
        "{} is missing: build the stages first (`cargo build --release --bins`, as `make test` does)",
        path.display()
    );
    path
}

/// An empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("solve-static").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch directory");
    dir
}

/// Run a stage with arguments (and `--quiet`).
pub fn run(stage: &str, args: &[&Path]) -> Output {
    Command::new(bin(stage)).args(args).arg("--quiet").output().expect("run stage")
}

/// Run a stage and require success.
pub fn run_ok(stage: &str, args: &[&Path]) {
    let out = run(stage, args);
    assert!(out.status.success(), "{stage} failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// The files of one scene's run.
pub struct Run {
    pub dir: PathBuf,
    pub scenario: PathBuf,
    pub model: PathBuf,
    pub output: PathBuf,
}

impl Run {
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(self.output.with_extension("json")).expect("static.json"))
            .expect("valid static.json")
    }
    pub fn state(&self) -> msh::Mesh {
        mesh(&self.output)
    }
    pub fn model_mesh(&self) -> msh::Mesh {
        mesh(&self.model)
    }
}

/// Copy (or write) the scenario into `dir`, then run voronoi-gen, dvib-mesh and classify-bonds.
pub fn model(scenario: &serde_json::Value, dir: &Path) -> Run {
    let s = dir.join("scenario.json");
    std::fs::write(&s, serde_json::to_string_pretty(scenario).unwrap()).unwrap();
    let (blocks, mesh, model) = (dir.join("blocks.json"), dir.join("mesh.msh"), dir.join("model.msh"));
    let o = Path::new("-o");
    run_ok("voronoi-gen", &[&s, o, &blocks]);
    run_ok("dvib-mesh", &[&s, o, &mesh]);
    run_ok("classify-bonds", &[&s, &mesh, &blocks, o, &model]);
    Run { dir: dir.to_path_buf(), scenario: s, output: dir.join("static.msh"), model }
}

/// A scene file as JSON, to run as is or edited.
pub fn scene_json(name: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(scene(name)).expect("scene")).expect("scene JSON")
}

/// Model a scene and solve it, requiring success.
pub fn solve(scenario: &serde_json::Value, name: &str) -> Run {
    let r = model(scenario, &scratch(name));
    run_ok("solve-static", &[&r.scenario, &r.model, Path::new("-o"), &r.output]);
    r
}

/// Parse an MSH file.
pub fn mesh(path: &Path) -> msh::Mesh {
    msh::read(&std::fs::read_to_string(path).expect("read msh")).expect("valid msh")
}

/// A field of a mesh by name (the first block of that name).
pub fn field<'a>(m: &'a msh::Mesh, node: bool, name: &str) -> &'a msh::DataBlock {
    let blocks = if node { &m.node_data } else { &m.element_data };
    blocks.iter().find(|b| b.name == name).unwrap_or_else(|| panic!("no field {name}"))
}

/// Node positions by tag order of the file.
pub fn positions(m: &msh::Mesh) -> Vec<math::Point> {
    m.nodes.iter().map(|n| math::Point::new(n.xyz[0], n.xyz[1])).collect()
}

/// Displacements in node order of the file.
pub fn displacements(m: &msh::Mesh) -> Vec<math::Vector> {
    let d = field(m, true, "displacement");
    let index = m.node_index();
    let mut out = vec![math::Vector::repeat(f64::NAN); m.nodes.len()];
    for (t, v) in d.iter() {
        out[index.get(t).expect("node tag")] = math::Vector::new(v[0], v[1]);
    }
    out
}
