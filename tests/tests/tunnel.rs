//! The tunnel path on a small layered scene: static stage, excavation, collapse; and its
//! elastic twin (every intra beta null) breaks no intra-block bond.

use chain_tests::*;
use std::path::Path;

/// Runs the whole path; returns (broken intra, failed inter, mean roof displacement y (m)).
fn tunnel(elastic: bool, name: &str) -> (u64, u64, f64) {
    let dir = scratch(name);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("tests/scenes/layers.json")).unwrap()).unwrap();
    v["dynamic"]["duration"] = 0.02.into();
    v["dynamic"]["output_interval"] = 0.005.into();
    if elastic {
        for m in v["materials"].as_object_mut().unwrap().values_mut() {
            m["intra"]["beta"] = serde_json::Value::Null;
        }
    }
    let scene = dir.join("scene.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let c = geometry_chain(&scene, &dir);
    let o = Path::new("-o");
    let st = dir.join("static.msh");
    run_ok("solve-static", &[&c.scenario, &c.model, o, &st]);
    let dy = dir.join("dynamic.msh");
    run_ok("solve-dynamic", &[&c.scenario, &c.model, Path::new("--initial"), &st, o, &dy]);
    // fragment-report reads the excavated state: fragments of the remaining model only.
    let report = dir.join("report.json");
    run_ok("fragment-report", &[&c.scenario, &c.model, &dy, &c.blocks, o, &report]);
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let total: f64 = r["fragments"]["list"].as_array().unwrap().iter().map(|f| f["mass"].as_f64().unwrap()).sum();
    let model = chain_files::from_msh(&mesh(&c.model), 1.0).unwrap();
    let whole: f64 = model.mass.iter().sum();
    assert!(total < whole && total > 0.8 * whole, "fragments hold the remaining mass: {total} of {whole} kg");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dy.with_extension("json")).unwrap()).unwrap();
    let last = summary["history"].as_array().unwrap().last().unwrap();
    // The excavated model's nodes above the opening (x < 0.4, 1.1 <= y < 1.5): their mean
    // vertical displacement at the end, relative to the static state's.
    let frames = mesh(&dy);
    let index = frames.node_index();
    let disp: Vec<&msh::DataBlock> = frames.node_data.iter().filter(|b| b.name == "displacement").collect();
    let (first, end) = (disp[0], disp[disp.len() - 1]);
    let mut sum = 0.0;
    let mut n = 0;
    for (k, node) in frames.nodes.iter().enumerate() {
        let [x, y, _] = node.xyz;
        if x < 0.4 && (1.1..1.5).contains(&y) {
            let i = index.get(node.tag).unwrap();
            assert_eq!(i, k);
            sum += end.value(i)[1] - first.value(i)[1];
            n += 1;
        }
    }
    assert!(n > 0, "nodes above the opening");
    (last["broken_intra"].as_u64().unwrap(), last["failed_inter"].as_u64().unwrap(), sum / n as f64)
}

#[test]
fn the_roof_moves_into_the_opening_and_bonds_break() {
    let (bi, fi, dy) = tunnel(false, "tunnel-small");
    assert!(dy < 0.0, "the roof above the opening moves down: {dy} m");
    assert!(bi + fi > 0, "bonds break around the opening: intra {bi}, inter {fi}");
}

#[test]
fn with_every_beta_null_no_intra_block_bond_breaks() {
    let (bi, fi, dy) = tunnel(true, "tunnel-small-elastic");
    assert_eq!(bi, 0);
    assert!(dy < 0.0, "{dy}");
    let _ = fi;
}

#[test]
fn the_dynamic_stage_starts_from_the_static_state() {
    // Without an excavation, solve-dynamic --initial starts in equilibrium: its first frame
    // has the static stress (both stages share merged bonds between cells alike) and the
    // run stays at rest.
    let dir = scratch("static-to-dynamic");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("tests/scenes/layers.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("excavation");
    v["dynamic"]["duration"] = 0.002.into();
    v["dynamic"]["output_interval"] = 0.001.into();
    let scene = dir.join("scene.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let c = geometry_chain(&scene, &dir);
    let o = Path::new("-o");
    let st = dir.join("static.msh");
    run_ok("solve-static", &[&c.scenario, &c.model, o, &st]);
    let dy = dir.join("dynamic.msh");
    run_ok("solve-dynamic", &[&c.scenario, &c.model, Path::new("--initial"), &st, o, &dy]);
    let (a, b) = (mesh(&st), mesh(&dy));
    let sa = a.element_data.iter().find(|x| x.name == "stress").unwrap();
    let sb = b.element_data.iter().find(|x| x.name == "stress").unwrap();
    assert_eq!(sa.tags, sb.tags);
    let scale = sa.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = sa.values.iter().zip(&sb.values).map(|(x, y)| (x - y).abs()).fold(0.0f64, f64::max);
    // The static solve converged to 1e-8 of the load: the stresses agree far below that.
    assert!(worst <= 1e-6 * scale, "stress differs by {worst} Pa of {scale} Pa");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dy.with_extension("json")).unwrap()).unwrap();
    let history = summary["history"].as_array().unwrap();
    let strain = history[0]["strain"].as_f64().unwrap();
    let kinetic = history.last().unwrap()["kinetic"].as_f64().unwrap();
    assert!(
        kinetic < 1e-6 * strain,
        "the static state is at rest in the dynamic stage: kinetic {kinetic} J, strain {strain} J"
    );
}
