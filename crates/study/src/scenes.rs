//! The scenario variants the study runs: the verification scenes (patch, bar, Kirsch plate)
//! built from their closed-form setups, and the paper's scenes with one knob changed.

use anyhow::{Context, Result};
use serde_json::{Value, json};
use std::path::Path;

/// Rock of the verification scenes: E = 60 GPa, rho = 2400 kg/m^3, linear elastic.
pub const E: f64 = 60e9;
pub const RHO: f64 = 2400.0;

pub fn load(root: &Path, rel: &str) -> Result<Value> {
    let p = root.join(rel);
    let text = std::fs::read_to_string(&p).with_context(|| format!("{}", p.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}", p.display()))
}

fn rock() -> Value {
    json!({ "rock": { "density": RHO, "intra": { "E": E, "beta": null } } })
}

/// Patch test plate 0.1 m x 0.1 m, plane stress, rollers on xmin and ymin, `PATCH_PRESSURE`
/// on xmax (docs/physics.md, section 7).
pub const PATCH_SIZE: f64 = 0.1;
pub const PATCH_PRESSURE: f64 = 10e6;
pub fn patch(h: f64) -> Value {
    let l = PATCH_SIZE;
    json!({
        "name": "study-patch",
        "note": "Patch test of the study: E_eff and nu_eff against E and 1/3 (plane stress).",
        "dimension": 2, "plane": "stress", "thickness": 1.0,
        "materials": rock(),
        "bodies": [{ "name": "plate", "polygon": [[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]], "material": "rock", "mesh_size": h }],
        "boundary": [
            { "body": "plate", "side": "xmin", "fix": ["x"] },
            { "body": "plate", "side": "ymin", "fix": ["y"] },
            { "body": "plate", "side": "xmax", "pressure": PATCH_PRESSURE }
        ],
        "gravity": [0.0, 0.0],
        "static": { "load_steps": 1, "tolerance": 1e-10, "max_iterations": 20 }
    })
}

/// Bar wave: a strip BAR_LENGTH x BAR_WIDTH, rollers at x = 0, a step pressure on the free end
/// from t = 0, 2.5 periods (4 L / c) with 50 frames per period.
pub const BAR_LENGTH: f64 = 0.2;
pub const BAR_WIDTH: f64 = 0.02;
pub const BAR_PRESSURE: f64 = 1e6;
pub fn bar(h: f64) -> Value {
    let (l, w) = (BAR_LENGTH, BAR_WIDTH);
    let period = 4.0 * l / (E / RHO).sqrt();
    json!({
        "name": "study-bar",
        "note": "Bar wave of the study: a step load on the free end of a strip; the free end's period gives the wave speed, against sqrt(E / rho).",
        "dimension": 2, "plane": "stress", "thickness": 1.0,
        "materials": rock(),
        "bodies": [{ "name": "bar", "polygon": [[0.0, 0.0], [l, 0.0], [l, w], [0.0, w]], "material": "rock", "mesh_size": h }],
        "boundary": [
            { "body": "bar", "side": "xmin", "fix": ["x"] },
            { "body": "bar", "side": "xmax", "pressure": BAR_PRESSURE }
        ],
        "gravity": [0.0, 0.0],
        "dynamic": { "dt": "auto", "duration": 2.5 * period, "output_interval": period / 50.0, "damping": { "mass": 0.0, "local": 0.0 } }
    })
}

/// The cost scene of section 8: a 0.2 m x 0.1 m plate at 1 mm (about 7e4 bonds), elastic,
/// no blocks, a 1 MPa step on xmax, 5e-4 s with two frames (so the stepping dominates the
/// stage's time); `far_body` adds a small second body 1 m away, which turns contact on.
pub fn cost_plate(far_body: bool) -> Value {
    let h = 0.001;
    let mut v = json!({
        "name": "study-cost",
        "note": "Cost of unused features: one body without blocks, against the same with a far second body.",
        "dimension": 2, "plane": "stress", "thickness": 1.0,
        "materials": rock(),
        "bodies": [{ "name": "plate", "polygon": [[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]], "material": "rock", "mesh_size": h }],
        "boundary": [
            { "body": "plate", "side": "xmin", "fix": ["x"] },
            { "body": "plate", "side": "xmax", "pressure": 1e6 }
        ],
        "gravity": [0.0, 0.0],
        "dynamic": { "dt": "auto", "duration": 5e-4, "output_interval": 5e-4, "damping": { "mass": 0.0, "local": 0.0 } }
    });
    if far_body {
        v["bodies"].as_array_mut().expect("bodies").push(json!({
            "name": "far", "polygon": [[0.0, 1.0], [0.01, 1.0], [0.01, 1.01], [0.0, 1.01]], "material": "rock", "mesh_size": h
        }));
    }
    v
}

/// Kirsch: quarter plate 1 m with a hole of radius KIRSCH_A (outer size 10 a), the quarter
/// circle cut into `n_arc` segments and the mesh size their length; rollers on the symmetry
/// lines, far field sx = -10 MPa, sy = -7.5 MPa (pressures on xmax, ymax).
pub const KIRSCH_A: f64 = 0.1;
pub const KIRSCH_FAR: (f64, f64) = (-10e6, -7.5e6);
pub fn kirsch_h(n_arc: usize) -> f64 {
    std::f64::consts::FRAC_PI_2 * KIRSCH_A / n_arc as f64
}
pub fn kirsch(n_arc: usize) -> Value {
    let a = KIRSCH_A;
    let mut poly = vec![json!([a, 0.0]), json!([1.0, 0.0]), json!([1.0, 1.0]), json!([0.0, 1.0]), json!([0.0, a])];
    for i in 1..n_arc {
        let th = std::f64::consts::FRAC_PI_2 * (1.0 - i as f64 / n_arc as f64);
        poly.push(json!([a * th.cos(), a * th.sin()]));
    }
    json!({
        "name": "study-kirsch",
        "note": "Kirsch plate of the study: hoop stress at the wall of a circular hole against 3 sx - sy (crown) and 3 sy - sx (springline).",
        "dimension": 2, "plane": "stress", "thickness": 1.0,
        "materials": rock(),
        "bodies": [{ "name": "plate", "polygon": poly, "material": "rock", "mesh_size": kirsch_h(n_arc) }],
        "boundary": [
            { "body": "plate", "side": "xmin", "fix": ["x"] },
            { "body": "plate", "side": "ymin", "fix": ["y"] },
            { "body": "plate", "side": "xmax", "pressure": -KIRSCH_FAR.0 },
            { "body": "plate", "side": "ymax", "pressure": -KIRSCH_FAR.1 }
        ],
        "gravity": [0.0, 0.0],
        "static": { "load_steps": 1, "tolerance": 1e-9, "max_iterations": 20 }
    })
}

/// Every body's mesh size (a number or a size field) set to `size`.
pub fn with_mesh_size(mut v: Value, size: Value) -> Value {
    for b in v["bodies"].as_array_mut().into_iter().flatten() {
        b["mesh_size"] = size.clone();
    }
    v
}

/// A graded size field (dvib-mesh): `near` within `from` of the features, `far` beyond `to`.
pub fn size_field(near: f64, far: f64, from: f64, to: f64, around: Value) -> Value {
    json!({ "near": near, "far": far, "from": from, "to": to, "around": around })
}

/// The impact scene with the target at mesh size `target` (a number or a size field) and
/// the flyer at `flyer`, but never coarser than its own size: the flyer starts 1.5 mm above
/// the target, and the default contact distance (half the finest mesh size) must stay below.
fn impact_sized(mut v: Value, target: Value, flyer: f64) -> Value {
    for b in v["bodies"].as_array_mut().into_iter().flatten() {
        b["mesh_size"] = if b["name"] == "flyer" {
            b["mesh_size"].as_f64().map_or(flyer, |own| own.min(flyer)).into()
        } else {
            target.clone()
        };
    }
    v
}

/// The impact scene at uniform mesh size `h` (the flyer at most its own size).
pub fn impact_mesh(v: Value, h: f64) -> Value {
    impact_sized(v, h.into(), h)
}

/// The impact scene's target with a size field, the flyer at `near` (at most its own size).
pub fn impact_with_field(v: Value, field: Value, near: f64) -> Value {
    impact_sized(v, field, near)
}

pub fn with_seed(mut v: Value, seed: u64) -> Value {
    for b in v["bodies"].as_array_mut().into_iter().flatten() {
        if b["blocks"].is_object() {
            b["blocks"]["seed"] = seed.into();
        }
    }
    v
}

pub fn with_cap(mut v: Value, cap: Option<f64>) -> Value {
    for m in v["materials"].as_object_mut().into_iter().flat_map(|m| m.values_mut()) {
        if m["inter"].is_object() {
            m["inter"]["compression_cap"] = cap.map_or(Value::Null, Value::from);
        }
    }
    v
}

pub fn named(mut v: Value, name: &str) -> Value {
    v["name"] = name.into();
    v
}
