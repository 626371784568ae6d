//! The gmsh script (.geo) that meshes a scene: each body's outline as a plane surface, cut by
//! its zone outlines (OpenCASCADE BooleanFragments) so that no cell straddles a zone boundary,
//! with the body's mesh size on its points. Which zone a cell belongs to is decided afterwards
//! by its centroid (PHYSICS.md section 2), not by entity numbering.

use scenario::polygon::Point;
use scenario::Scenario;
use std::fmt::Write;

/// Shortest round-trip text of a coordinate, so the script carries the scenario's exact doubles.
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn outline(out: &mut String, poly: &[Point], h: f64) -> String {
    let n = poly.len();
    for p in poly {
        let _ = writeln!(out, "p = newp; Point(p) = {{{}, {}, 0, {}}};", num(p[0]), num(p[1]), num(h));
        let _ = writeln!(out, "pts[] += p;");
    }
    let _ = writeln!(out, "ls[] = {{}};");
    for i in 0..n {
        let _ = writeln!(out, "l = newl; Line(l) = {{pts[{i}], pts[{}]}}; ls[] += l;", (i + 1) % n);
    }
    let _ = writeln!(out, "cl = newll; Curve Loop(cl) = ls[];");
    let _ = writeln!(out, "s = news; Plane Surface(s) = {{cl}};");
    "s".into()
}

/// The .geo text for a scenario. Physical surfaces: one per body, named as the body, holding
/// every surface of the body (dvib-mesh adds the zone groups from cell centroids).
pub fn script(s: &Scenario) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "// Written by dvib-mesh from scenario '{}'. Mesh with:", s.name);
    let _ = writeln!(out, "//   gmsh -2 THIS.geo -format msh41 -o mesh.msh");
    let _ = writeln!(out, "SetFactory(\"OpenCASCADE\");");
    let _ = writeln!(out, "General.NumThreads = 1; // one thread: the same mesh on every run");
    let _ = writeln!(out, "Mesh.Algorithm = 6; // Frontal-Delaunay: well-shaped triangles");
    let _ = writeln!(out, "Mesh.MeshSizeFromPoints = 1;");
    let _ = writeln!(out, "Mesh.MeshSizeFromCurvature = 0;");
    let _ = writeln!(out, "Mesh.MeshSizeExtendFromBoundary = 1;");
    let _ = writeln!(out, "Geometry.Tolerance = 1e-12;");
    for (bi, body) in s.bodies.iter().enumerate() {
        let h = body.mesh_size;
        let _ = writeln!(out, "\n// body {bi}: {}", body.name);
        let _ = writeln!(out, "pts[] = {{}};");
        let surf = outline(&mut out, &body.polygon, h);
        let _ = writeln!(out, "body{bi}[] = {{{surf}}};");
        if !body.zones.is_empty() {
            let _ = writeln!(out, "zones{bi}[] = {{}};");
            for z in &body.zones {
                let _ = writeln!(out, "// zone {}", z.name);
                let _ = writeln!(out, "pts[] = {{}};");
                let zs = outline(&mut out, &z.polygon, h);
                let _ = writeln!(out, "zones{bi}[] += {zs};");
            }
            let _ = writeln!(
                out,
                "body{bi}[] = BooleanFragments{{ Surface{{body{bi}[]}}; Delete; }}{{ Surface{{zones{bi}[]}}; Delete; }};"
            );
        }
        let _ = writeln!(out, "MeshSize{{ PointsOf{{ Surface{{body{bi}[]}}; }} }} = {};", num(h));
        let _ = writeln!(out, "Physical Surface(\"{}\", {}) = {{body{bi}[]}};", body.name, bi + 1);
    }
    out
}
