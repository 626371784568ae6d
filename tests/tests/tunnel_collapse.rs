//! The paper's tunnel (pipelines/tunnel/tunnel.json) at a coarser mesh (0.4 m instead of 0.2 m,
//! 200 blocks instead of 400, so that it runs in CI), with its own Voronoi seed and two others,
//! through the whole chain to 1.0 s: the collapse of docs/physics.md section 8 must stay
//! physics to the end. What must hold (the second version's criteria): energy balance error
//! at most 1 %, no node faster than 30 m/s, at most 0.5 % of the cells inside out (none within
//! one piece), the far field (more than two opening heights from the opening) keeps 99 % of
//! its intra-block bonds, and rock has fallen into the opening.

use chain_tests::*;
use std::collections::HashMap;
use std::path::Path;

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The scene's own Voronoi seed (2020) and two others: which blocks fall depends on the seed
/// (docs/measurements.md 1.3), the criteria must not.
#[test]
fn the_coarse_tunnel_runs_its_whole_second_within_the_criteria() {
    for seed in [2020, 7, 11] {
        coarse_tunnel(seed);
    }
}

fn coarse_tunnel(seed: u64) {
    let dir = scratch(&format!("tunnel-collapse-{seed}"));
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("pipelines/tunnel/tunnel.json")).unwrap()).unwrap();
    v["bodies"][0]["mesh_size"] = 0.4.into();
    v["bodies"][0]["blocks"]["count"] = 200.into();
    v["bodies"][0]["blocks"]["seed"] = seed.into();
    v["dynamic"]["output_interval"] = 0.25.into();
    let scene = dir.join("scene.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let c = geometry_chain(&scene, &dir);
    let o = Path::new("-o");
    let st = dir.join("static.msh");
    run_ok("solve-static", &[&c.scenario, &c.model, o, &st]);
    let dy = dir.join("dynamic.msh");
    run_ok("solve-dynamic", &[&c.scenario, &c.model, Path::new("--initial"), &st, o, &dy]);
    let report = dir.join("report.json");
    run_ok("fragment-report", &[&c.scenario, &c.model, &dy, &c.blocks, o, &report]);

    let summary = json(&dy.with_extension("json"));
    let last = summary["history"].as_array().unwrap().last().unwrap().clone();
    assert!((last["time"].as_f64().unwrap() - 1.0).abs() < 1e-3, "ran to 1.0 s");
    let balance = summary["energy_balance_error"].as_f64().unwrap();
    assert!(balance <= 0.01, "energy balance error {balance}");
    let fastest = summary["fastest"]["speed"].as_f64().unwrap();
    assert!(fastest <= 30.0, "fastest node {fastest} m/s");

    let frames = mesh(&dy);
    let cells = frames.elements.iter().filter(|e| e.element_type == msh::TRI3).count();
    let inverted = summary["inverted_cells"].as_u64().unwrap();
    assert!(inverted as f64 <= 0.005 * cells as f64, "{inverted} of {cells} cells inside out");
    // Those are cells that came apart (their nodes in two or three pieces); no node may cross
    // an edge of a cell of its own piece (docs/physics.md, section 8.10).
    let within = summary["inverted_cells_within_a_piece"].as_u64().unwrap();
    assert_eq!(within, 0, "{within} cells inside out within one piece");

    // The far field: bonds whose midpoint lies more than 6 m (two opening heights) from the
    // opening [0, 4] x [8, 11]. Kinds from model.msh, states from the last frame, by tag.
    let model = mesh(&c.model);
    let kind_block = model.element_data.iter().find(|b| b.name == "kind").unwrap();
    let kind: HashMap<usize, f64> = kind_block.iter().map(|(t, v)| (t, v[0])).collect();
    let state_block = frames.element_data.iter().rfind(|b| b.name == "state").unwrap();
    let state: HashMap<usize, f64> = state_block.iter().map(|(t, v)| (t, v[0])).collect();
    let at: HashMap<usize, [f64; 3]> = frames.nodes.iter().map(|n| (n.tag, n.xyz)).collect();
    let (mut far, mut far_intact) = (0usize, 0usize);
    for e in frames.elements.iter().filter(|e| e.element_type == msh::LINE2 && kind.get(&e.tag) == Some(&0.0)) {
        let (a, b) = (at[&(e.nodes[0] as usize)], at[&(e.nodes[1] as usize)]);
        let (x, y) = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]));
        let (dx, dy) = ((x - 4.0).max(0.0), (8.0 - y).max(y - 11.0).max(0.0));
        if dx.hypot(dy) > 6.0 {
            far += 1;
            far_intact += usize::from(state[&e.tag] == 0.0);
        }
    }
    assert!(far > 1000, "{far} far-field intra-block bonds");
    assert!(far_intact as f64 >= 0.99 * far as f64, "far field: {far_intact} of {far} intact");

    let r = json(&report);
    let fallen = r["opening"]["detached"]["mass"].as_f64().unwrap();
    assert!(fallen > 100.0, "rock fallen into the opening: {fallen} kg");
    println!(
        "seed {seed}: balance {balance:.2e}, fastest {fastest:.1} m/s, {inverted} of {cells} cells inside out, far \
         field {far_intact} of {far} intact, {fallen:.0} kg fallen"
    );
}
