//! The gmsh script (.geo) that meshes a scene: each body's outline as a plane surface, cut by
//! its zone outlines (OpenCASCADE BooleanFragments) so that no cell straddles a zone boundary,
//! with the body's mesh size on its points. Which zone a cell belongs to is decided afterwards
//! by its centroid (docs/physics.md, section 2), not by entity numbering.
//!
//! A body whose `mesh_size` is a number gets it on its points, as before. When any body has a
//! size field, the sizes come from gmsh fields instead (see [`fields`]).

use scenario::polygon::Point;
use scenario::{Feature, MeshSize, Scenario, SizeField};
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
    // Without fields the script is the same text as before size fields existed (the goldens).
    let any_field = s.bodies.iter().any(|b| b.mesh_size.field().is_some());
    let flag = if any_field { 0 } else { 1 };
    let why = if any_field { " // sizes from the fields at the end only" } else { "" };
    let _ = writeln!(out, "Mesh.MeshSizeFromPoints = {flag};{why}");
    let _ = writeln!(out, "Mesh.MeshSizeFromCurvature = 0;");
    let _ = writeln!(out, "Mesh.MeshSizeExtendFromBoundary = {flag};{why}");
    let _ = writeln!(out, "Geometry.Tolerance = 1e-12;");
    for (bi, body) in s.bodies.iter().enumerate() {
        // A field body's points get `far` (unused while MeshSizeFromPoints = 0: documentation).
        let h = match &body.mesh_size {
            MeshSize::Uniform(h) => *h,
            MeshSize::Field(f) => f.far,
        };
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
    if any_field {
        fields(&mut out, s);
    }
    out
}

/// Points along a feature, at most `spacing` apart (a segment's two ends included).
fn samples(a: Point, b: Point, spacing: f64, out: &mut Vec<Point>) {
    let n = ((a[0] - b[0]).hypot(a[1] - b[1]) / spacing).ceil().max(1.0) as usize;
    for k in 0..=n {
        let t = k as f64 / n as f64;
        out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
    }
}

/// The points a body's Distance field measures to: point features as given, segments and the
/// excavation's outline edges sampled at `near / 2` or closer, so the distance to the sampled
/// points exceeds the distance to the feature by at most `near / 4`.
fn feature_points(f: &SizeField, s: &Scenario) -> Vec<Point> {
    let spacing = 0.5 * f.near;
    let mut pts = Vec::new();
    for feature in &f.around {
        match feature {
            Feature::Point(p) => pts.push(*p),
            Feature::Segment([a, b]) => samples(*a, *b, spacing, &mut pts),
            Feature::Excavation => {
                // Validation guarantees the excavation exists when a field names it.
                let poly = s.excavation.as_ref().map(|e| e.polygon.as_slice()).unwrap_or(&[]);
                for i in 0..poly.len() {
                    samples(poly[i], poly[(i + 1) % poly.len()], spacing, &mut pts);
                }
            }
        }
    }
    pts.dedup();
    pts
}

/// The size fields of a scene with at least one field body (Mesh.MeshSizeFromPoints = 0 and
/// Mesh.MeshSizeExtendFromBoundary = 0: the background field alone sets every size, so neither
/// the points' sizes nor the boundary's 1D mesh spread into a field body's interior).
///
/// - A field body: a Distance field to helper points on its features (free-standing OCC
///   points, in no physical group: gmsh does not save their mesh vertices as elements, and
///   `mesh::from_gmsh` keeps only the triangles of physical surfaces and their nodes), and a
///   Threshold field on it (SizeMin near, SizeMax far, DistMin from, DistMax to: linear in
///   between, the same law as `SizeField::size_at`).
/// - A uniform body in the same scene: a MathEval field of its constant size.
/// - Each body's field is wrapped in a Restrict field over the body's surfaces, their curves
///   and points, so it sets sizes there only (elsewhere Restrict gives gmsh's huge default);
///   the curves matter, since the boundary is meshed first, from the field on the curves.
///   A Min field over the restricted fields is the background field: each body gets its own.
fn fields(out: &mut String, s: &Scenario) {
    let _ = writeln!(
        out,
        "\n// Mesh sizes from fields: one per body, restricted to the body, their Min in the background."
    );
    let mut next = 1;
    let mut restricted = Vec::new();
    for (bi, body) in s.bodies.iter().enumerate() {
        let own = match &body.mesh_size {
            MeshSize::Uniform(h) => {
                let _ = writeln!(out, "// body {bi}: {} m everywhere", num(*h));
                let _ = writeln!(out, "Field[{next}] = MathEval; Field[{next}].F = \"{}\";", num(*h));
                next += 1;
                next - 1
            }
            MeshSize::Field(f) => {
                let pts = feature_points(f, s);
                let _ = writeln!(
                    out,
                    "// body {bi}: {} m within {} m of its features, {} m beyond {} m; {} feature points",
                    num(f.near),
                    num(f.from),
                    num(f.far),
                    num(f.to),
                    pts.len()
                );
                let _ = writeln!(out, "fp{bi}[] = {{}};");
                for p in &pts {
                    let _ = writeln!(
                        out,
                        "p = newp; Point(p) = {{{}, {}, 0, {}}}; fp{bi}[] += p;",
                        num(p[0]),
                        num(p[1]),
                        num(f.near)
                    );
                }
                let distance = next;
                let _ = writeln!(out, "Field[{distance}] = Distance; Field[{distance}].PointsList = {{fp{bi}[]}};");
                let t = next + 1;
                let _ = writeln!(out, "Field[{t}] = Threshold; Field[{t}].InField = {distance};");
                let _ = writeln!(
                    out,
                    "Field[{t}].SizeMin = {}; Field[{t}].SizeMax = {}; Field[{t}].DistMin = {}; Field[{t}].DistMax = {};",
                    num(f.near),
                    num(f.far),
                    num(f.from),
                    num(f.to)
                );
                next += 2;
                t
            }
        };
        let _ = writeln!(out, "bc{bi}[] = Abs(Boundary{{ Surface{{body{bi}[]}}; }});");
        let _ = writeln!(out, "bp{bi}[] = Abs(Boundary{{ Curve{{bc{bi}[]}}; }});");
        let r = next;
        let _ = writeln!(
            out,
            "Field[{r}] = Restrict; Field[{r}].InField = {own}; Field[{r}].SurfacesList = {{body{bi}[]}}; Field[{r}].CurvesList = {{bc{bi}[]}}; Field[{r}].PointsList = {{bp{bi}[]}};"
        );
        next += 1;
        restricted.push(r.to_string());
    }
    let _ = writeln!(out, "Field[{next}] = Min; Field[{next}].FieldsList = {{{}}};", restricted.join(", "));
    let _ = writeln!(out, "Background Field = {next};");
}
