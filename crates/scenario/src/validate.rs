//! Validation: the rules of docs/scenario.md that can be checked before meshing.
//! Each concept's own checks sit beside its types; this holds [`validate`], which runs them in
//! document order (the first error found is the one reported), and the shared checks.

use crate::error::{ScenarioError, err};
use crate::polygon::{self, Point};
use crate::scene::Scenario;
use crate::{bodies, boundary, materials};

/// The largest number of cells a mesh may have before a scene is taken for a typo.
pub(crate) const MAX_CELLS: f64 = 5e7;

pub(crate) fn finite(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() { Ok(()) } else { Err(err(key, "must be a finite number")) }
}

pub(crate) fn positive(key: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    finite(key, v)?;
    if v > 0.0 { Ok(()) } else { Err(err(key, format!("must be > 0 ({unit}), found {v}"))) }
}

pub(crate) fn check_polygon(key: &str, poly: &[Point]) -> Result<(), ScenarioError> {
    if poly.len() < 3 {
        return Err(err(key, format!("a polygon needs at least 3 vertices, found {}", poly.len())));
    }
    for (i, p) in poly.iter().enumerate() {
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(err(format!("{key}[{i}]"), "coordinates must be finite"));
        }
    }
    if let Some((i, j)) = polygon::self_intersection(poly) {
        return Err(if i == j {
            err(key, format!("vertices {i} and {} coincide", (i + 1) % poly.len()))
        } else {
            err(key, format!("the polygon intersects itself (edges {i} and {j})"))
        });
    }
    let area = polygon::signed_area(poly);
    if area <= 0.0 {
        return Err(err(key, "the polygon is clockwise; outlines must be counter-clockwise"));
    }
    // gmsh's CAD kernel (OpenCASCADE) merges points closer than 1e-7 m, and then cannot make
    // the edge between them ("Could not create line"): refuse such edges here, with a margin.
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let l = (b[0] - a[0]).hypot(b[1] - a[1]);
        if l < MIN_EDGE {
            return Err(err(
                key,
                format!(
                    "edge {i} is {l:.3e} m long, shorter than {MIN_EDGE:e} m (below the tolerance gmsh's CAD kernel meshes with)"
                ),
            ));
        }
    }
    Ok(())
}

/// The shortest polygon edge accepted (m): 10 x OpenCASCADE's confusion tolerance.
pub const MIN_EDGE: f64 = 1e-6;

/// Check every rule of docs/scenario.md that can be checked before meshing.
pub fn validate(s: &Scenario) -> Result<(), ScenarioError> {
    if s.dimension != 2 {
        return Err(err("dimension", format!("only 2 is supported yet, found {}", s.dimension)));
    }
    positive("thickness", s.thickness, "m")?;
    materials::validate_materials(&s.materials)?;
    bodies::validate_bodies(s)?;
    boundary::validate_boundary(s)?;
    for (i, g) in s.gravity.iter().enumerate() {
        finite(&format!("gravity[{i}]"), *g)?;
    }
    s.contact.validate()?;
    if let Some(st) = &s.statics {
        st.validate()?;
    }
    if let Some(ex) = &s.excavation {
        ex.validate()?;
    }
    if let Some(d) = &s.dynamic {
        d.validate()?;
    }
    Ok(())
}
