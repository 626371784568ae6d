//! Helpers for tests that run the stage binaries as a user would: paths, a scratch directory
//! per test, running a stage and reading what it wrote.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The keys of dynamic.json that are timings, not results: a comparison of two runs leaves
/// them out.
pub const DYNAMIC_TIMINGS: &[&str] =
    &["wall_seconds", "bond_updates_per_second", "threads", "seconds_outside_loop", "frame_seconds", "step_times"];

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ has a parent").to_path_buf()
}

/// A stage binary, built by `cargo build --release --bins` (which `make test` runs first).
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(|d| d.parent()).expect("target/<profile>/deps");
    let path = dir.join(name);
    assert!(path.exists(), "{} is missing: run `make test` (it builds the stage binaries first)", path.display());
    path
}

/// An empty scratch directory for one test, under target/chain-tests.
pub fn scratch(name: &str) -> PathBuf {
    let dir = root().join("target").join("chain-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch directory");
    dir
}

/// Run a stage with arguments; returns its output.
pub fn run(stage: &str, args: &[&Path]) -> Output {
    Command::new(bin(stage)).args(args).arg("--quiet").output().expect("run stage")
}

/// Run a stage and require success, showing its stderr otherwise.
pub fn run_ok(stage: &str, args: &[&Path]) {
    let out = run(stage, args);
    assert!(out.status.success(), "{stage} failed: {}", String::from_utf8_lossy(&out.stderr));
}

/// The files of a scene's run of the geometry stages.
pub struct Chain {
    pub scenario: PathBuf,
    pub blocks: PathBuf,
    pub mesh: PathBuf,
    pub model: PathBuf,
}

/// Run voronoi-gen, dvib-mesh and classify-bonds on a scenario into `dir`.
pub fn geometry_chain(scenario: &Path, dir: &Path) -> Chain {
    let c = Chain {
        scenario: scenario.to_path_buf(),
        blocks: dir.join("blocks.json"),
        mesh: dir.join("mesh.msh"),
        model: dir.join("model.msh"),
    };
    let o = Path::new("-o");
    run_ok("voronoi-gen", &[&c.scenario, o, &c.blocks]);
    run_ok("dvib-mesh", &[&c.scenario, o, &c.mesh]);
    run_ok("classify-bonds", &[&c.scenario, &c.mesh, &c.blocks, o, &c.model]);
    c
}

/// Parse a scenario file.
pub fn scenario(path: &Path) -> scenario::Scenario {
    scenario::parse(&std::fs::read_to_string(path).expect("read scenario")).expect("valid scenario")
}

/// Parse a blocks.json.
pub fn blocks(path: &Path) -> geometry::BlockSet {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read blocks")).expect("valid blocks.json")
}

/// Parse an MSH file, ASCII or binary.
pub fn mesh(path: &Path) -> msh::Mesh {
    msh::read_bytes(&std::fs::read(path).expect("read msh")).expect("valid msh")
}

/// Whether an MSH file is binary (`$MeshFormat` `4.1 1 8`, what `--format binary` writes).
pub fn is_binary(path: &Path) -> bool {
    std::fs::read(path).expect("read msh").starts_with(b"$MeshFormat\n4.1 1 8\n")
}

/// Run a Python snippet with Debian's interpreter (the one that sees python3-meshio), with
/// `sys.argv[1:]` = args; returns stdout, failing the test on error.
pub fn python(code: &str, args: &[&Path]) -> String {
    let out = Command::new("/usr/bin/python3")
        .arg("-c")
        .arg(code)
        .args(args)
        .output()
        .expect("/usr/bin/python3 is missing: run `make deps`");
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// docs/physics.md, sections 1-2 on a classified model: every bond's k l0^2 equals the sum, over the
/// cells holding its node pair with its kind, of lambda E V_c / N_c (merged bonds add up;
/// unmerged ones hold one cell's share), to 1e-12 (the same sums in another order: round-off
/// only). `rule_cell`: the scene's inter_block_rule is `cell` (every bond of a cut cell is
/// inter-block), else `bond` (nodes in different blocks).
pub fn check_bond_calibration(s: &scenario::Scenario, m: &dvib::Model, rule_cell: bool) {
    use dvib::BondKind;
    use std::collections::HashMap;
    let lambda = s.plane.lambda();
    let materials = s.material_list();
    let mut expected: HashMap<([usize; 2], BondKind), f64> = HashMap::new();
    for cell in &m.cells {
        let mat = materials[cell.material].1;
        let n = cell.nodes.len();
        let pairs = (n * (n - 1) / 2) as f64;
        let cut = cell.nodes.iter().any(|&i| m.block[i] != m.block[cell.nodes[0]]);
        for a in 0..n {
            for b in a + 1..n {
                let (i, j) = (cell.nodes[a].min(cell.nodes[b]), cell.nodes[a].max(cell.nodes[b]));
                let inter = if rule_cell { cut } else { m.block[i] != m.block[j] };
                let (kind, e) = if inter {
                    (BondKind::Inter, mat.inter.as_ref().expect("inter law").e)
                } else {
                    (BondKind::Intra, mat.intra.e)
                };
                *expected.entry(([i, j], kind)).or_default() += lambda * e * cell.volume / pairs;
            }
        }
    }
    let mut got: HashMap<([usize; 2], BondKind), f64> = HashMap::new();
    for b in &m.bonds {
        *got.entry((b.nodes, b.kind)).or_default() += b.stiffness * b.l0 * b.l0;
    }
    assert_eq!(got.len(), expected.len(), "bond pairs");
    for (key, e) in &expected {
        let g = got[key];
        assert!((g - e).abs() <= 1e-12 * e, "bond {key:?}: k l0^2 = {g}, expected {e}");
    }
}
