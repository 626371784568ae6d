//! report.json and the CSV tables, from the analysis of one frame. Numbers are written in
//! their shortest form that reads back to the same double (serde_json's and Rust's `{}`).

use crate::{Analysis, OpeningAnalysis};
use dvib::Model;
use fragments::opening::Convergence;
use fragments::{Role, Tally};
use serde_json::{Value, json};
use std::fmt::Write;

/// A number, or null where it is not finite (JSON has no NaN).
fn num(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// `{count, mass}` of the fragments of one role.
fn tally(t: Tally) -> Value {
    json!({ "count": t.count, "mass": num(t.mass) })
}

/// A point or vector as `[x, y]`.
fn pair(x: f64, y: f64) -> Value {
    json!([num(x), num(y)])
}

/// A rim node's convergence: its value (m), node tag, reference position, displacement since
/// the excavation, normal into the opening and the role of its fragment; null for none.
fn convergence(model: &Model, c: Option<(&Convergence, Role)>) -> Value {
    let Some((c, role)) = c else { return Value::Null };
    json!({
        "value": num(c.value),
        "node": model.node_tags[c.node],
        "position": pair(c.position.x, c.position.y),
        "displacement": pair(c.displacement.x, c.displacement.y),
        "normal": pair(c.normal.x, c.normal.y),
        "role": role.name(),
    })
}

/// report.json's `opening` (docs/files.md): `material_names` in material index order.
pub fn opening_json(o: &OpeningAnalysis, model: &Model, material_names: &[&str]) -> Value {
    let by_material: serde_json::Map<String, Value> =
        material_names.iter().zip(&o.fill.mass_by_material).map(|(n, m)| (n.to_string(), num(*m))).collect();
    let any = |c: &Option<(Convergence, Role)>| convergence(model, c.as_ref().map(|(c, r)| (c, *r)));
    let wall = |c: &Option<Convergence>| convergence(model, c.as_ref().map(|c| (c, Role::Host)));
    let edges: Vec<Value> = o
        .edges
        .iter()
        .map(|e| {
            json!({
                "from": pair(e.from.x, e.from.y),
                "to": pair(e.to.x, e.to.y),
                "convergence": any(&e.convergence),
                "wall_convergence": wall(&e.wall),
            })
        })
        .collect();
    json!({
        "from_frame": o.origin_frame,
        "from_time": num(o.origin_time),
        "area": num(o.area),
        "polygon_area": num(o.polygon_area),
        "nodes": o.fill.nodes.len(),
        "mass": num(o.fill.mass),
        "mass_by_material": by_material,
        "fill_fraction": num(o.fill.fill_fraction),
        "detached": { "nodes": o.detached.count, "mass": num(o.detached.mass) },
        "convergence": any(&o.convergence),
        "wall_convergence": wall(&o.wall),
        "edges": edges,
    })
}

/// report.json: the keys of docs/files.md, plus `scenario`, `frame`, `time`, `smash_fraction`,
/// `include_unblocked` and, per fragment, `id`, `nodes`, `area`; `opening` after an excavation.
pub fn report_json(a: &Analysis, block_count: usize, model: &Model, material_names: &[&str]) -> Value {
    let list: Vec<Value> = a
        .fragmentation
        .fragments
        .iter()
        .map(|f| {
            json!({
                "id": f.id,
                "nodes": f.nodes,
                "mass": num(f.mass),
                "area": num(f.area),
                "size": num(f.size),
                "centroid": [num(f.centroid[0]), num(f.centroid[1])],
                "velocity": [num(f.velocity[0]), num(f.velocity[1])],
                "blocks": f.blocks,
                "role": a.census.role[f.id].name(),
            })
        })
        .collect();
    let smashed: Vec<usize> = a.blocks.iter().filter(|b| b.smashed).map(|b| b.id).collect();
    let counted = a.census.of(Role::Counted);
    let mut report = json!({
        "scenario": a.scenario,
        "frame": a.frame,
        "time": num(a.time),
        "smash_fraction": a.options.smash_fraction,
        "include_unblocked": a.options.include_unblocked,
        "fragments": { "count": list.len(), "mass": num(a.fragmentation.total_mass()), "list": list },
        "blocks": {
            "count": block_count,
            "smashed": smashed.len(),
            "smashed_ids": smashed,
            "split_by_mesh": a.split_by_mesh.len(),
            "split_by_mesh_ids": a.split_by_mesh,
        },
        "broken_bonds": { "intra": a.broken.intra, "inter": a.broken.inter },
        "excluded": {
            "host": tally(a.census.of(Role::Host)),
            "unblocked": tally(a.census.of(Role::Unblocked)),
            "loose": tally(a.census.of(Role::Loose)),
        },
        "distribution": {
            "count": counted.count,
            "mass": num(counted.mass),
            "x50": a.x50.map_or(Value::Null, num),
            "rosin_rammler": {
                "xc": a.fit.map_or(Value::Null, |f| num(f.xc)),
                "n": a.fit.map_or(Value::Null, |f| num(f.n)),
            },
        },
    });
    if let Some(o) = &a.opening {
        report["opening"] = opening_json(o, model, material_names);
    }
    report
}

/// fragments.csv: a row per fragment (by id), the blocks it holds separated by spaces, and its
/// role.
pub fn fragments_csv(a: &Analysis) -> String {
    let mut s = String::from("id,nodes,mass,area,size,centroid_x,centroid_y,velocity_x,velocity_y,blocks,role\n");
    for f in &a.fragmentation.fragments {
        let blocks: Vec<String> = f.blocks.iter().map(|b| b.to_string()).collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            f.id,
            f.nodes,
            f.mass,
            f.area,
            f.size,
            f.centroid[0],
            f.centroid[1],
            f.velocity[0],
            f.velocity[1],
            blocks.join(" "),
            a.census.role[f.id].name()
        );
    }
    s
}

/// distribution.csv: per distinct size (m) of the counted fragments, the cumulative mass
/// passing `P(x)` (the fraction of the counted mass in fragments `<= x`, ending at 1), the
/// plotting position (the middle of the step, which x50 and the fit use) and the fitted
/// Rosin-Rammler value (empty without a fit).
pub fn distribution_csv(a: &Analysis) -> String {
    let mut s = String::from("size,passing,position,rosin_rammler\n");
    for ((x, p), q) in a.curve.sizes.iter().zip(&a.curve.passing).zip(&a.curve.position) {
        let fit = a.fit.map(|f| f.passing(*x).to_string()).unwrap_or_default();
        let _ = writeln!(s, "{x},{p},{q},{fit}");
    }
    s
}
