//! static.msh, static.json and the stress picture.
//!
//! static.msh holds the model's mesh (nodes, cells, bonds, physical groups; not the model's
//! own fields, which stay in model.msh) and the *final* state only, as one time step (real
//! tag = load factor 1, integer tag = the number of load steps): readers that keep one step
//! per field (meshio keeps the last, `model_io::field` the first) then agree. The history of
//! the solve is in static.json. Element data covers every element in file order: cells get
//! -1 for `state` and 0 for `force`, bonds 0 for `stress`.

use crate::Component;
use dvib::{BondLaw, BondState};
use loads::Loads;
use msh::{DataBlock, Mesh};
use report::field_picture::{FieldScene, render_field_png};
use scenario::Scenario;
use stage::StageError;
use statics::{StaticOptions, StaticSolver, StepRecord, StepTimes};
use std::path::Path;

/// What each element of the file is, in file order.
#[derive(Clone, Copy)]
enum Slot {
    Cell(usize),
    Bond(usize),
}

/// Element tags of the file with the model index behind each.
pub struct Layout {
    node_tags: Vec<usize>,
    elements: Vec<(usize, Slot)>,
}

impl Layout {
    /// Cells are the 2D elements and bonds the 1D ones, both in file order (as
    /// `model_io::from_msh` reads them).
    pub fn new(mesh: &Mesh, model: &dvib::Model) -> Result<Self, String> {
        let (mut c, mut b) = (0, 0);
        let mut elements = Vec::with_capacity(mesh.elements.len());
        for e in &mesh.elements {
            if e.entity_dim == 2 {
                elements.push((e.tag, Slot::Cell(c)));
                c += 1;
            } else {
                elements.push((e.tag, Slot::Bond(b)));
                b += 1;
            }
        }
        if c != model.cells.len() || b != model.bonds.len() {
            return Err(format!(
                "{c} cells and {b} bonds in the file, {} and {} in the model",
                model.cells.len(),
                model.bonds.len()
            ));
        }
        Ok(Layout { node_tags: model.node_tags.clone(), elements })
    }
}

/// The final state's fields.
pub struct Fields {
    pub displacement: Vec<[f64; 2]>,
    pub states: Vec<BondState>,
    pub forces: Vec<f64>,
    pub stress: Vec<[[f64; 2]; 2]>,
}

impl Fields {
    pub fn of(s: &StaticSolver<BondLaw>) -> Self {
        Fields {
            displacement: s.displacements(),
            states: s.bond_states().to_vec(),
            forces: s.bond_forces(),
            // The unmerged model's stress: merged bonds shared by their cells (the owner rule
            // of the `cell` field scatters single-cell values by tens of percent).
            stress: s.cell_stress_shared(),
        }
    }
}

/// Write static.msh atomically.
pub fn write_msh(path: &Path, mesh: &Mesh, l: &Layout, f: &Fields, load_steps: usize) -> Result<(), StageError> {
    let (t, step) = (1.0, load_steps as i64);
    let mut out = Mesh { node_data: vec![], element_data: vec![], ..mesh.clone() };
    let mut disp = DataBlock::new("displacement", t, step, 3);
    let mut vel = DataBlock::new("velocity", t, step, 3);
    for (tag, u) in l.node_tags.iter().zip(&f.displacement) {
        disp.push(*tag, &[u[0], u[1], 0.0]);
        vel.push(*tag, &[0.0; 3]);
    }
    let mut state = DataBlock::new("state", t, step, 1);
    let mut force = DataBlock::new("force", t, step, 1);
    let mut stress = DataBlock::new("stress", t, step, 9);
    for &(tag, slot) in &l.elements {
        match slot {
            Slot::Cell(c) => {
                let s = f.stress[c];
                state.push(tag, &[-1.0]);
                force.push(tag, &[0.0]);
                stress.push(tag, &[s[0][0], s[0][1], 0.0, s[1][0], s[1][1], 0.0, 0.0, 0.0, 0.0]);
            }
            Slot::Bond(b) => {
                state.push(tag, &[f.states[b].code() as f64]);
                force.push(tag, &[f.forces[b]]);
                stress.push(tag, &[0.0; 9]);
            }
        }
    }
    out.node_data = vec![disp, vel];
    out.element_data = vec![state, force, stress];
    stage::write_atomic(path, |w| msh::write(&out, w))
}

/// The force of every `boundary` rule at the current load factor (N): for `fix` the sum of
/// the support reactions on its components, for `pressure` the applied nodal forces.
pub fn rule_forces(s: &Scenario, loads: &Loads, solver: &StaticSolver<BondLaw>) -> Vec<serde_json::Value> {
    let reactions = solver.reactions();
    let lf = solver.load_factor();
    s.boundary
        .iter()
        .zip(&loads.rules)
        .map(|(bc, rule)| {
            let mut sum = [0.0; 2];
            let kind = if bc.fix.is_some() {
                for d in &rule.fixed {
                    sum[d.component] += reactions[d.node][d.component];
                }
                "reaction"
            } else {
                for (_, f) in &rule.forces {
                    sum[0] += lf * f[0];
                    sum[1] += lf * f[1];
                }
                "pressure"
            };
            serde_json::json!({
                "body": bc.body,
                "side": format!("{:?}", bc.side).to_lowercase(),
                "type": kind,
                "components": rule.fixed.len(),
                "force": sum,
            })
        })
        .collect()
}

fn times_json(t: &StepTimes) -> serde_json::Value {
    serde_json::json!({
        "assemble_seconds": t.assemble,
        "residual_seconds": t.residual,
        "symbolic_seconds": t.symbolic,
        "factorize_seconds": t.factorize,
        "solve_seconds": t.solve,
        "total_seconds": t.total,
    })
}

/// static.json: the run's parameters, one entry per load step, and totals.
pub fn summary(
    s: &Scenario,
    solver: &StaticSolver<BondLaw>,
    loads: &Loads,
    options: &StaticOptions,
    steps: &[(StepRecord, Vec<serde_json::Value>)],
    wall: f64,
) -> serde_json::Value {
    let (free, nnz) = solver.system_size();
    let model = solver.model();
    let mut total = StepTimes::default();
    let (mut iterations, mut rounds, mut broken, mut failed) = (0, 0, 0, 0);
    let mut list = Vec::with_capacity(steps.len());
    for (rec, rules) in steps {
        total += rec.times;
        iterations += rec.newton_iterations;
        rounds += rec.rounds.len();
        broken += rec.broken_intra;
        failed += rec.failed_inter;
        list.push(serde_json::json!({
            "step": rec.step,
            "load_factor": rec.load_factor,
            "load_norm": rec.load_norm,
            "newton_iterations": rec.newton_iterations,
            "broken_intra": rec.broken_intra,
            "failed_inter": rec.failed_inter,
            "rounds": rec.rounds,
            "boundary": rules,
            "times": times_json(&rec.times),
        }));
    }
    // Balance at the final level: reactions on every fixed component (once) plus the load.
    let applied = solver.applied();
    let reactions = solver.reactions();
    let (mut load_sum, mut reaction_sum, mut scale) = ([0.0; 2], [0.0; 2], 0.0);
    for (a, r) in applied.iter().zip(&reactions) {
        for k in 0..2 {
            load_sum[k] += a[k];
            reaction_sum[k] += r[k];
        }
        scale += a[0].hypot(a[1]);
    }
    let imbalance = (load_sum[0] + reaction_sum[0]).hypot(load_sum[1] + reaction_sum[1]);
    serde_json::json!({
        "scenario": s.name,
        "nodes": model.nodes.len(),
        "cells": model.cells.len(),
        "bonds": model.bonds.len(),
        "free_dofs": free,
        "fixed_dofs": loads.fixed.len(),
        "nonzeros": nnz,
        "load_steps": options.load_steps,
        "tolerance": options.tolerance,
        "max_iterations": options.max_iterations,
        "line_search": options.line_search,
        "convergence": "||lambda R - F_int|| over the free components <= tolerance * ||lambda R||",
        "output": "static.msh holds the final state only (one time step: real tag = load factor 1, integer tag = load_steps)",
        "steps": list,
        "totals": {
            "newton_iterations": iterations,
            "rounds": rounds,
            "broken_intra": broken,
            "failed_inter": failed,
            "applied": load_sum,
            "gravity": loads.gravity_total,
            "reaction": reaction_sum,
            "imbalance": imbalance,
            "balance": if scale > 0.0 { imbalance / scale } else { 0.0 },
            "times": times_json(&total),
            "wall_seconds": wall,
        },
    })
}

/// The stress picture: one component over the cells (reference configuration).
pub fn picture(
    s: &Scenario,
    solver: &StaticSolver<BondLaw>,
    f: &Fields,
    component: Component,
    width: u32,
    steps: &[(StepRecord, Vec<serde_json::Value>)],
) -> Result<Vec<u8>, report::picture::PictureError> {
    let model = solver.model();
    let _ = f;
    let shared = solver.cell_stress_shared();
    let raw: Vec<f64> = shared
        .iter()
        .map(|t| match component {
            Component::Mean => 0.5 * (t[0][0] + t[1][1]),
            Component::Xx => t[0][0],
            Component::Yy => t[1][1],
            Component::Xy => t[0][1],
        })
        .collect();
    let peak = raw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (unit, scale) = if peak >= 1e6 {
        ("MPa", 1e-6)
    } else if peak >= 1e3 {
        ("kPa", 1e-3)
    } else {
        ("Pa", 1.0)
    };
    let name = match component {
        Component::Mean => "mean stress (σxx + σyy)/2",
        Component::Xx => "stress σxx",
        Component::Yy => "stress σyy",
        Component::Xy => "stress σxy",
    };
    let (broken, failed) = steps.iter().fold((0, 0), |(b, f), (r, _)| (b + r.broken_intra, f + r.failed_inter));
    let scene = FieldScene {
        cells: model.cells.iter().map(|c| c.nodes.iter().map(|&i| model.nodes[i]).collect()).collect(),
        values: raw.iter().map(|v| v * scale).collect(),
        caption: vec![
            format!("{}: static {name} per cell, {unit}, tension positive", s.name),
            "virial of each cell's bonds, merged bonds shared by the cells that hold them (as in static.msh)"
                .to_string(),
            format!(
                "load factor 1 after {} steps; broken intra {broken}, failed inter {failed}; undeformed mesh",
                steps.len()
            ),
        ],
        bar_label: format!("{} ({unit})", if component == Component::Mean { "mean stress" } else { &name[7..] }),
        map: None,
    };
    render_field_png(&scene, width)
}
