//! Mesh size fields (`mesh_size` as {near, far, from, to, around}) through the real stages:
//! the mesh is fine near the feature and coarse far from it, follows the field in between,
//! costs far fewer nodes than the uniform fine mesh, and classify-bonds calibrates it.
//!
//! Tolerances: gmsh's Frontal-Delaunay triangles scatter by about +-20 % around the target
//! size cell by cell, but a band's mean over 90 or more cells lands within a few percent of it
//! (measured 0.95-1.0 of the field's size in every band of the three scenes). 25 % leaves room
//! for another gmsh version while still failing a field that is ignored, misplaced or applied
//! with the wrong numbers: those are off by the far/near ratio, 4.

use chain_tests::*;
use math::Point;
use scenario::{MeshSize, Scenario, SizeField};
use std::path::{Path, PathBuf};

/// Cells of a mesh.msh as (centroid, mean edge length), and its node count.
fn cells(s: &Scenario, mesh_path: &Path) -> (Vec<(Point, f64)>, usize) {
    let raw = mesh(mesh_path);
    let m = geometry::mesh::cells(s, &raw).expect("mesh.msh reads back");
    // Every node is a cell's: the field's helper points left nothing behind in mesh.msh.
    assert_eq!(m.points.len(), raw.nodes.len(), "nodes outside the cells in {}", mesh_path.display());
    assert!(raw.elements.iter().all(|e| e.entity_dim == 2 && e.element_type == msh::TRI3), "only triangles");
    let out = m
        .cells
        .iter()
        .map(|c| {
            let p: Vec<Point> = c.nodes.iter().map(|&i| m.points[i]).collect();
            let n = p.len();
            let edge = (0..n)
                .map(|a| {
                    let d = p[a] - p[(a + 1) % n];
                    d.x.hypot(d.y)
                })
                .sum::<f64>()
                / n as f64;
            let g = p.iter().fold(Point::origin(), |g, q| g + q.coords / n as f64);
            (g, edge)
        })
        .collect();
    (out, m.points.len())
}

/// The scene with every body's `mesh_size` replaced by the number `h`, written into `dir`.
fn uniform_variant(scene: &Path, dir: &Path, h: f64) -> PathBuf {
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(scene).unwrap()).unwrap();
    for b in v["bodies"].as_array_mut().unwrap() {
        b["mesh_size"] = h.into();
    }
    let path = dir.join(format!("uniform-{h}.json"));
    std::fs::write(&path, v.to_string()).unwrap();
    path
}

fn node_count(scene: &Path, out: &Path) -> usize {
    run_ok("dvib-mesh", &[scene, Path::new("-o"), out]);
    mesh(out).nodes.len()
}

/// The band means of a graded mesh: cells within `from` of the features, four equal bands from
/// `from` to `to`, and beyond `to`. Returns per band (cells, mean edge, mean field size there).
fn bands(s: &Scenario, field: &SizeField, cells: &[(Point, f64)]) -> Vec<(usize, f64, f64)> {
    let excavation = s.excavation.as_ref().map(|e| e.polygon.as_slice());
    let step = (field.to - field.from) / 4.0;
    let edges: Vec<f64> = (0..=4).map(|k| field.from + k as f64 * step).collect();
    let mut out = vec![(0usize, 0.0, 0.0); 6];
    for (g, edge) in cells {
        let d = field.distance((*g).into(), excavation);
        let band = if d <= field.from {
            0
        } else if d >= field.to {
            5
        } else {
            edges.iter().rposition(|e| d > *e).unwrap() + 1
        };
        out[band].0 += 1;
        out[band].1 += edge;
        out[band].2 += field.size_at_distance(d);
    }
    for b in &mut out {
        assert!(b.0 > 0, "an empty band: {out:?}");
        b.1 /= b.0 as f64;
        b.2 /= b.0 as f64;
    }
    out
}

/// The graded mesh of a one-body field scene against the field and the uniform meshes.
fn check_graded(scene_name: &str) {
    let scene = root().join("tests/scenes").join(format!("{scene_name}.json"));
    let dir = scratch(&format!("size-fields-{scene_name}"));
    let s = chain_tests::scenario(&scene);
    let field = s.bodies[0].mesh_size.field().expect("the scene's body has a size field").clone();
    // The whole geometry chain, classify-bonds included, runs on the graded mesh.
    let c = geometry_chain(&scene, &dir);
    let (graded, nodes) = cells(&s, &c.mesh);
    let b = bands(&s, &field, &graded);
    println!("{scene_name}: bands (cells, mean edge m, mean field size m): {b:?}");
    let (near, far) = (b[0].1, b[5].1);
    assert!(
        (near / field.near - 1.0).abs() <= 0.25,
        "{scene_name}: mean edge {near} within `from`, field near {}",
        field.near
    );
    assert!(
        (far / field.far - 1.0).abs() <= 0.25,
        "{scene_name}: mean edge {far} beyond `to`, field far {}",
        field.far
    );
    for (k, band) in b.iter().enumerate() {
        assert!(
            (band.1 / band.2 - 1.0).abs() <= 0.25,
            "{scene_name}: band {k}: mean edge {} vs field {}",
            band.1,
            band.2
        );
    }
    for k in 1..b.len() {
        assert!(b[k].1 > b[k - 1].1, "{scene_name}: mean edge not increasing with distance at band {k}: {b:?}");
    }
    // Node counts: well below the uniform `near` mesh, above the uniform `far` one.
    let fine = node_count(&uniform_variant(&scene, &dir, field.near), &dir.join("uniform-near.msh"));
    let coarse = node_count(&uniform_variant(&scene, &dir, field.far), &dir.join("uniform-far.msh"));
    println!(
        "{scene_name}: nodes {nodes} (uniform near {fine}, uniform far {coarse}; {:.1} % of near)",
        100.0 * nodes as f64 / fine as f64
    );
    assert!((nodes as f64) < 0.4 * fine as f64, "{scene_name}: {nodes} nodes vs {fine} for uniform near");
    assert!(nodes > coarse, "{scene_name}: {nodes} nodes vs {coarse} for uniform far");
    check_calibration(&s, &c.model);
}

/// classify-bonds on a graded mesh: every bond's k l0^2 is the sum, over the cells holding its
/// node pair with its kind, of lambda E V_c / N_c (as tests/tests/bonds.rs checks on uniform
/// meshes), the bond lengths span the field's sizes, and the lumped mass is rho A t.
fn check_calibration(s: &Scenario, model: &Path) {
    let m = chain_files::from_msh(&mesh(model), s.thickness).expect("model.msh reads back");
    check_bond_calibration(s, &m, false);
    let field = s.bodies[0].mesh_size.field().unwrap();
    let (lo, hi) = m.bonds.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), b| (lo.min(b.l0), hi.max(b.l0)));
    assert!(
        lo < 1.25 * field.near && hi > 0.75 * field.far,
        "bond lengths {lo}..{hi} m for a field {}..{} m",
        field.near,
        field.far
    );
    let mass: f64 = m.mass.iter().sum();
    let body = &s.bodies[0];
    let exact = s.materials[&body.material].density * scenario::polygon::signed_area(&body.polygon) * s.thickness;
    assert!((mass - exact).abs() <= 1e-9 * exact, "mass {mass} vs rho A t = {exact}");
}

#[test]
fn a_point_field_is_fine_at_the_point_and_coarse_far_away() {
    check_graded("field-point");
}

#[test]
fn a_segment_field_is_fine_along_the_segment_and_coarse_far_away() {
    check_graded("field-segment");
}

#[test]
fn an_excavation_field_is_fine_around_the_opening_and_coarse_far_away() {
    check_graded("field-excavation");
}

#[test]
fn a_uniform_body_beside_a_field_body_keeps_its_size() {
    // The impact: the target graded around the flyer's landing patch, the flyer at its 2 mm.
    let dir = scratch("size-fields-mixed");
    let src = root().join("pipelines/impact/impact.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&src).unwrap()).unwrap();
    v["bodies"][0]["mesh_size"] = serde_json::json!({
        "near": 0.001, "far": 0.004, "from": 0.005, "to": 0.04,
        "around": [{"segment": [[0.04, 0.1], [0.06, 0.1]]}]
    });
    let scene = dir.join("impact-field.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let s = chain_tests::scenario(&scene);
    let out = dir.join("mesh.msh");
    run_ok("dvib-mesh", &[&scene, Path::new("-o"), &out]);
    let uniform = dir.join("uniform.msh");
    run_ok("dvib-mesh", &[&src, Path::new("-o"), &uniform]);
    // Flyer cells: centroids above the target's top edge.
    let flyer = |cells: &[(Point, f64)]| {
        let e: Vec<f64> = cells.iter().filter(|(g, _)| g.y > 0.1).map(|(_, e)| *e).collect();
        (e.len(), e.iter().sum::<f64>() / e.len() as f64)
    };
    let (n_field, e_field) = flyer(&cells(&s, &out).0);
    let (n_uniform, e_uniform) = flyer(&cells(&chain_tests::scenario(&src), &uniform).0);
    println!("flyer: {n_field} cells, mean edge {e_field} m beside the field; {n_uniform} cells, {e_uniform} m alone");
    // 5 %: the same 2 mm size; only the sizes' interpolation inside the body differs (gmsh
    // extends boundary sizes inward without fields, not with them). A flyer meshed by the
    // target's field would be at 1-1.6 mm (it lies within 0.0115 m of the segment).
    assert!((e_field / e_uniform - 1.0).abs() < 0.05, "flyer mean edge {e_field} vs {e_uniform} m");
    assert!((n_field as f64 / n_uniform as f64 - 1.0).abs() < 0.1, "flyer cells {n_field} vs {n_uniform}");
    let b = bands(
        &s,
        s.bodies[0].mesh_size.field().unwrap(),
        &cells(&s, &out).0.into_iter().filter(|(g, _)| g[1] < 0.1).collect::<Vec<_>>(),
    );
    assert!((b[0].1 / 0.001 - 1.0).abs() <= 0.25 && (b[5].1 / 0.004 - 1.0).abs() <= 0.25, "target bands {b:?}");
    assert!(matches!(s.bodies[1].mesh_size, MeshSize::Uniform(h) if h == 0.002));
}

#[test]
fn a_field_mesh_is_deterministic() {
    let scene = root().join("tests/scenes/field-excavation.json");
    let dir = scratch("size-fields-determinism");
    let (a, b) = (dir.join("a.msh"), dir.join("b.msh"));
    run_ok("dvib-mesh", &[&scene, Path::new("-o"), &a]);
    run_ok("dvib-mesh", &[&scene, Path::new("-o"), &b]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap(), "two runs, two meshes");
}
