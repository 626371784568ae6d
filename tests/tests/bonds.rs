//! classify-bonds on real meshes: bond kinds follow the blocks, calibration and masses hold.

use chain_tests::*;
use dvib::BondKind;
use std::path::Path;

/// Check the model of a scene against docs/physics.md, sections 1-2, recomputing from the cells.
fn check_model(scene: &Path, dir_name: &str, rule_cell: bool) -> dvib::Model {
    let dir = scratch(dir_name);
    let c = geometry_chain(scene, &dir);
    let s = chain_tests::scenario(scene);
    let m = chain_files::from_msh(&mesh(&c.model), s.thickness).expect("model.msh reads back");
    let materials = s.material_list();
    check_bond_calibration(&s, &m, rule_cell);
    if !rule_cell {
        for b in &m.bonds {
            let (bi, bj) = (m.block[b.nodes[0]], m.block[b.nodes[1]]);
            match b.kind {
                BondKind::Inter => assert_ne!(bi, bj, "inter bond inside one block"),
                BondKind::Intra => assert_eq!(bi, bj, "intra bond across blocks"),
            }
        }
    }
    // Total lumped mass per body: density * area * thickness over its cells' materials.
    for (b, body) in s.bodies.iter().enumerate() {
        let mass: f64 = m.mass.iter().zip(&m.body).filter(|(_, x)| **x == b).map(|(v, _)| v).sum();
        let want: f64 =
            m.cells.iter().filter(|c| c.body == b).map(|c| materials[c.material].1.density * c.volume).sum();
        assert!((mass - want).abs() <= 1e-12 * want, "body {b}: mass {mass} vs {want}");
        if body.zones.is_empty() {
            let rho = s.materials[&body.material].density;
            let exact = rho * scenario::polygon::signed_area(&body.polygon) * s.thickness;
            assert!((mass - exact).abs() <= 1e-9 * exact, "body {b}: mass {mass} vs rho A t = {exact}");
        }
    }
    m
}

#[test]
fn impact_model_bonds_and_masses() {
    let m = check_model(&root().join("pipelines/impact/impact.json"), "bonds-impact", false);
    let inter = m.bonds.iter().filter(|b| b.kind == BondKind::Inter).count();
    assert!(inter > 500, "the 100 blocks are cut by many bonds, got {inter}");
    // The flyer has no blocks: every node is -1 there and every bond intra.
    assert!(m.block.iter().zip(&m.body).all(|(k, b)| (*b == 1) == (*k == -1)));
}

#[test]
fn cell_rule_makes_every_bond_of_a_cut_cell_inter() {
    let src = root().join("tests/scenes/small.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&src).unwrap()).unwrap();
    v["inter_block_rule"] = "cell".into();
    let dir = scratch("bonds-cell-rule-scene");
    let scene = dir.join("small-cell.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let cell = check_model(&scene, "bonds-cell-rule", true);
    let bond = check_model(&src, "bonds-bond-rule", false);
    let count = |m: &dvib::Model| m.bonds.iter().filter(|b| b.kind == BondKind::Inter).count();
    assert!(count(&cell) > count(&bond), "rule cell gives more inter bonds: {} vs {}", count(&cell), count(&bond));
}

#[test]
fn zones_pick_materials_by_centroid_in_plane_strain() {
    let scene = root().join("tests/scenes/layers.json");
    let m = check_model(&scene, "bonds-layers", false);
    let s = chain_tests::scenario(&scene);
    let names: Vec<&str> = s.materials.keys().map(|k| k.as_str()).collect();
    for c in &m.cells {
        let g = c.nodes.iter().fold([0.0, 0.0], |a, &i| [a[0] + m.nodes[i][0] / 3.0, a[1] + m.nodes[i][1] / 3.0]);
        let want = if g[1] < 0.8 {
            "floor"
        } else if g[1] < 1.1 {
            "coal"
        } else {
            "roof"
        };
        assert_eq!(names[c.material], want, "cell {} at {g:?}", c.tag);
    }
}
