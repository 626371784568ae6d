//! From scenario, mesh and blocks to the model, and from the model to model.msh / model.json.

use dvib::calibrate::{self, CalibrationSummary, CellSpec};
use dvib::{BondKind, Model};
use geometry::BlockSet;
use geometry::mesh::SceneMesh;
use scenario::{InterBlockRule, Scenario};

/// Build the model; an error says which input (0 mesh, 1 blocks) it concerns.
pub fn build(s: &Scenario, scene: &SceneMesh, blocks: &BlockSet) -> Result<(Model, CalibrationSummary), (u8, String)> {
    // The body of each node, from the first cell that holds it.
    let mut node_body = vec![usize::MAX; scene.points.len()];
    for c in &scene.cells {
        for &i in &c.nodes {
            if node_body[i] == usize::MAX {
                node_body[i] = c.body;
            } else if node_body[i] != c.body {
                return Err((0, format!("node {} belongs to cells of two bodies", scene.node_tags[i])));
            }
        }
    }
    let mut block = vec![-1i64; scene.points.len()];
    for (b, body) in s.bodies.iter().enumerate() {
        let idx: Vec<usize> = (0..scene.points.len()).filter(|&i| node_body[i] == b).collect();
        // Blocks are located in blocks.json's polygons, in its point type (exact predicates).
        let pts: Vec<scenario::polygon::Point> = idx.iter().map(|&i| scene.points[i].into()).collect();
        let area = scenario::polygon::signed_area(&body.polygon);
        let assigned = geometry::locate::assign(&pts, &blocks.bodies[b], &format!("bodies[{b}]"), 1e-9 * area.sqrt())
            .map_err(|e| (1, e.to_string()))?;
        for (k, &i) in idx.iter().enumerate() {
            block[i] = assigned[k];
        }
    }
    let cells: Vec<CellSpec> = scene
        .cells
        .iter()
        .map(|c| {
            let body = &s.bodies[c.body];
            let name = c.zone.map_or(&body.material, |z| &body.zones[z].material);
            CellSpec { tag: c.tag, nodes: c.nodes.clone(), body: c.body, material: s.material_index(name).unwrap_or(0) }
        })
        .collect();
    calibrate::calibrate(
        &scene.points,
        scene.node_tags.clone(),
        block,
        &cells,
        &setup::material_constants(s),
        s.plane.lambda(),
        s.thickness,
        setup::rule(s),
    )
    .map_err(|e| (0, e.to_string()))
}

/// model.json: what the model holds, in numbers a reader can check.
pub fn summary_json(s: &Scenario, model: &Model, summary: &CalibrationSummary, blocks: &BlockSet) -> serde_json::Value {
    let count = |k| model.bonds.iter().filter(|b| b.kind == k).count();
    let bodies: Vec<serde_json::Value> = s
        .bodies
        .iter()
        .enumerate()
        .map(|(b, body)| {
            let nodes = model.body.iter().filter(|x| **x == b).count();
            let cells = model.cells.iter().filter(|c| c.body == b).count();
            let mass: f64 = model.mass.iter().zip(&model.body).filter(|(_, x)| **x == b).map(|(m, _)| m).sum();
            serde_json::json!({
                "name": body.name, "nodes": nodes, "cells": cells, "mass": mass,
                "blocks": blocks.bodies[b].blocks.len(),
            })
        })
        .collect();
    serde_json::json!({
        "scenario": s.name,
        "nodes": model.nodes.len(),
        "cells": model.cells.len(),
        "bonds": { "intra": count(BondKind::Intra), "inter": count(BondKind::Inter), "total": model.bonds.len() },
        "cell_bonds": summary.cell_bonds,
        "merged": summary.merged,
        "blocks": blocks.bodies.iter().map(|b| b.blocks.len()).sum::<usize>(),
        "total_mass": model.mass.iter().sum::<f64>(),
        "plane": match s.plane { scenario::Plane::Stress => "stress", scenario::Plane::Strain => "strain" },
        "lambda": s.plane.lambda(),
        "poisson_ratio": match s.plane { scenario::Plane::Stress => 1.0 / 3.0, scenario::Plane::Strain => 0.25 },
        "inter_block_rule": match s.inter_block_rule { InterBlockRule::Bond => "bond", InterBlockRule::Cell => "cell" },
        "bodies": bodies,
    })
}
