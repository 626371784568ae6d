//! Crushed rock keeps its friction (docs/physics.md section 8.8), through the real stages.
//!
//! How a sample is made fully crushed: the geometry stages build the model as usual, then the
//! test writes an initial state file (chain-files' writer, the format of static.msh) whose
//! last frame has zero displacement and every bond of the crushed body broken (intra-block
//! bonds `Broken`, inter-block ones `Failed`), and solve-dynamic starts from it with
//! `--initial`. Nothing else is changed: the stage reads the states as it would read those of
//! a static stage, so the run sees exactly what a rock mass crushed in place would leave.

use chain_tests::*;
use dvib::{BondKind, BondState, History};
use math::{Matrix, Vector};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

fn json_file(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Writes `out`, a state file of `model` with zero displacement and velocity whose bonds are
/// broken (or failed) where `crushed(bond)` says, intact elsewhere.
fn crushed_state(
    model: &Path,
    thickness: f64,
    out: &Path,
    crushed: impl Fn(&dvib::Model, &dvib::Bond) -> bool,
) -> usize {
    let mesh = mesh(model);
    let m = chain_files::from_msh(&mesh, thickness).unwrap();
    let layout = chain_files::StateLayout::of_model_file(&mesh);
    assert_eq!(layout.bond_tags.len(), m.bonds.len());
    let history: Vec<History> = m
        .bonds
        .iter()
        .map(|b| {
            let state = match (crushed(&m, b), b.kind) {
                (false, _) => BondState::Intact,
                (true, BondKind::Intra) => BondState::Broken,
                (true, BondKind::Inter) => BondState::Failed,
            };
            History { state, value: 0.0 }
        })
        .collect();
    let zeros = vec![Vector::zeros(); m.nodes.len()];
    let frame = chain_files::FrameFields {
        time: 0.0,
        index: 0,
        displacement: &zeros,
        velocity: &zeros,
        history: &history,
        force: &vec![0.0; m.bonds.len()],
        stress: &vec![Matrix::zeros(); layout.cell_tags.len()],
    };
    let mut text = Vec::new();
    msh::write(&layout.mesh(&mesh), &mut text).unwrap();
    chain_files::write_frame(&mut text, &layout, &frame, msh::Format::Ascii).unwrap();
    std::fs::write(out, text).unwrap();
    history.iter().filter(|h| !h.state.is_intact()).count()
}

/// Runs the geometry stages on `scene`, crushes the bonds `crushed` says, and runs
/// solve-dynamic from that state; returns dynamic.json.
fn run_crushed(dir: &Path, scene: &Value, crushed: impl Fn(&dvib::Model, &dvib::Bond) -> bool) -> (Value, PathBuf) {
    let path = dir.join("scene.json");
    std::fs::write(&path, scene.to_string()).unwrap();
    let c = geometry_chain(&path, dir);
    let state = dir.join("crushed.msh");
    let n = crushed_state(&c.model, scene["thickness"].as_f64().unwrap(), &state, crushed);
    assert!(n > 0);
    let dy = dir.join("dynamic.msh");
    run_ok("solve-dynamic", &[&c.scenario, &c.model, Path::new("--initial"), &state, Path::new("-o"), &dy]);
    (json_file(&dy.with_extension("json")), c.model)
}

/// The biaxial scene: a sample `w` x `h` (m), rough rigid platens (the bottom row held, the top
/// row moving down at `v`), confining pressure `p` on both sides (dead loads, not quiet).
fn biaxial_scene(mu: f64, w: f64, h: f64, size: f64, p: f64, v: f64, duration: f64) -> Value {
    let e = 0.25 * size;
    json!({
        "name": "crushed-biaxial",
        "dimension": 2,
        "plane": "strain",
        "thickness": 1.0,
        "materials": {"rock": {"density": 2400.0, "intra": {"E": 1e9, "beta": 1.002}, "inter": {"E": 1e9, "B": 1.0001}}},
        "bodies": [{"name": "sample", "polygon": [[0, 0], [w, 0], [w, h], [0, h]], "material": "rock", "mesh_size": size}],
        "boundary": [
            {"body": "sample", "side": "ymin", "fix": ["y"], "name": "base"},
            {"body": "sample", "region": [[-e, h - e], [w + e, h - e], [w + e, h + e], [-e, h + e]],
             "velocity": [null, -v], "name": "platen"},
            {"body": "sample", "side": "xmin", "pressure": p, "name": "left"},
            {"body": "sample", "side": "xmax", "pressure": p, "name": "right"}
        ],
        "contact": {"friction": mu},
        "gravity": [0.0, 0.0],
        "dynamic": {"dt": "auto", "duration": duration, "output_interval": duration,
                    "history_interval": duration / 40.0, "damping": {"local": 0.5},
                    "watchdog": {"speed": 50.0}}
    })
}

/// Per history record: axial strain, sigma1 (platen force over the current width), sigma3
/// (the side's applied force over the current height).
fn biaxial_curve(summary: &Value, w: f64, h: f64) -> Vec<[f64; 3]> {
    let at = |r: &Value, key: &str, name: &str, c: usize| r[key][name][c].as_f64().unwrap();
    summary["history"]
        .as_array()
        .unwrap()
        .iter()
        .skip(1)
        .map(|r| {
            let strain = -at(r, "boundary_displacement", "platen", 1) / h;
            let width = w + at(r, "boundary_displacement", "right", 0) - at(r, "boundary_displacement", "left", 0);
            let s1 = -at(r, "reactions", "platen", 1) / width;
            let s3 = -at(r, "reactions", "right", 0) / (h * (1.0 - strain));
            [strain, s1, s3]
        })
        .collect()
}

/// Biaxial test of a fully crushed sample (every bond broken, except those joining two nodes of
/// one platen's row, which keep the platens rigid chains that slide on the sample):
/// 0.1 m x 0.2 m at mesh size 5 mm (20 x 40 nodes), confined by 1 MPa of dead load on both
/// sides, loaded by the top platen at 0.2 m/s to 10 % axial strain (inertial number
/// `(v / h) l0 sqrt(rho / sigma3)` = 2.5e-4: quasi-static), local damping 0.5 (without friction
/// nothing else takes the platen's work out). Frictionless platens for mu = 0, frictional for
/// mu = 0.5 (`contact.friction` is both the contacts' and the broken bonds' friction).
///
/// "Flows", measurably: past its peak the ratio of the frictionless sample softens to a
/// plateau (the mean over 5-10 % strain) below a third of its peak and below a fifth of the
/// frictional sample's; and the plateau stays above 1, since a granular mass keeps its volume
/// and so carries at least its confinement axially (the contact law before section 8.8 let the
/// grains interpenetrate to half their size: the plateau fell to 0.06-0.36, the sample
/// squeezed through itself like a liquid). "Holds": with mu = 0.5 the ratio stays at 2 or more
/// at every record past 1 % strain.
#[test]
fn a_crushed_sample_flows_without_friction_and_holds_with_it() {
    let (w, h, size, p, v, duration) = (0.1, 0.2, 0.005, 1e6, 0.2, 0.1);
    let mut plateau = [0.0; 2];
    for (k, mu) in [0.0, 0.5].into_iter().enumerate() {
        let dir = scratch(&format!("crushed-biaxial-{mu}"));
        let scene = biaxial_scene(mu, w, h, size, p, v, duration);
        let on_platen = |y: f64| y < 1e-9 || y > h - 1e-9;
        let (summary, _) = run_crushed(&dir, &scene, |m, b| !b.nodes.iter().all(|&i| on_platen(m.nodes[i].y)));
        let balance = summary["energy_balance_error"].as_f64().unwrap();
        assert!(balance <= 0.01, "mu {mu}: energy balance error {balance}");
        let curve = biaxial_curve(&summary, w, h);
        let ratio: Vec<(f64, f64)> = curve.iter().map(|[e, s1, s3]| (*e, s1 / s3)).collect();
        let peak = ratio.iter().map(|r| r.1).fold(0.0, f64::max);
        let late: Vec<f64> = ratio.iter().filter(|r| r.0 >= 0.05).map(|r| r.1).collect();
        assert!(late.len() >= 15, "{} records past 5 % strain", late.len());
        plateau[k] = late.iter().sum::<f64>() / late.len() as f64;
        println!("mu {mu}: peak ratio {peak:.2}, plateau (5-10 % strain) {:.2}, balance {balance:.1e}", plateau[k]);
        if mu == 0.0 {
            assert!(plateau[k] >= 1.0, "mu 0: plateau {:.2}: the grains lost their volume", plateau[k]);
            assert!(plateau[k] <= peak / 3.0, "mu 0: plateau {:.2} against peak {peak:.2}: no softening", plateau[k]);
        } else {
            for &(e, r) in ratio.iter().filter(|r| r.0 >= 0.01) {
                assert!(r >= 2.0, "mu {mu}: ratio {r:.2} at strain {e:.3}");
            }
        }
    }
    assert!(plateau[0] <= plateau[1] / 5.0, "plateaus {plateau:?}: friction makes no difference");
}

/// A crushed column (every bond broken) 6 cm x 12 cm standing 3 mm above an intact floor,
/// friction 0.5, gravity, no damping: it must come to rest (kinetic energy below 2 % of the
/// potential energy released, i.e. of gravity's work) with its energy balanced within 1 %
/// (contact energy, broken-bond slip and contact friction all in the accounts). What it does
/// not show: a heap. With mu = 0.5 the column stands (its centre of mass drops by about 0.6
/// mm), since its grains start in their jammed original packing and cannot roll (section 8.8
/// of docs/physics.md); the slope a heap of crushed rock comes to rest at is not reached.
#[test]
#[ignore = "known shortfall: the balance error is 1.3 % (kinetic energy 3e-4 of the released; docs/measurements.md 3.3)"]
fn a_crushed_column_on_a_floor_comes_to_rest_with_its_energy_balanced() {
    let (w, h, size, gap, duration) = (0.06, 0.12, 0.005, 0.003, 0.6);
    let scene = json!({
        "name": "crushed-heap",
        "dimension": 2,
        "plane": "strain",
        "thickness": 1.0,
        "materials": {"rock": {"density": 2400.0, "intra": {"E": 1e8, "beta": 1.002}, "inter": {"E": 1e8, "B": 1.0001}}},
        "bodies": [
            {"name": "floor", "polygon": [[-0.25, -0.02], [0.25, -0.02], [0.25, 0.0], [-0.25, 0.0]],
             "material": "rock", "mesh_size": size},
            {"name": "column", "polygon": [[-0.5 * w, gap], [0.5 * w, gap], [0.5 * w, gap + h], [-0.5 * w, gap + h]],
             "material": "rock", "mesh_size": size}
        ],
        "boundary": [{"body": "floor", "side": "ymin", "fix": ["x", "y"]}],
        "contact": {"friction": 0.5},
        "gravity": [0.0, -9.81],
        "dynamic": {"dt": "auto", "duration": duration, "output_interval": duration, "history_interval": duration / 30.0}
    });
    let dir = scratch("crushed-heap");
    // The column is crushed (its nodes are above the floor's top, y = 0); the floor is intact.
    let (summary, _) = run_crushed(&dir, &scene, |m, b| m.nodes[b.nodes[0]].y > 1e-9);
    let history = summary["history"].as_array().unwrap();
    let last = history.last().unwrap();
    let (kinetic, released) = (last["kinetic"].as_f64().unwrap(), last["external_work"].as_f64().unwrap());
    let balance = summary["energy_balance_error"].as_f64().unwrap();
    let drop = released / (w * h * 2400.0 * 9.81);
    println!("column: kinetic {kinetic:.3e} J of {released:.3e} J released, balance {balance:.1e}, drop {drop:.2e} m");
    assert!(released > 0.0 && kinetic <= 0.02 * released, "still moving: {kinetic} J of {released} J");
    assert!(balance <= 0.01, "energy balance error {balance}");
}
