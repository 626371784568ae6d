//! Removing cells from a calibrated model, as an excavation does (docs/physics.md, section 4):
//! the inverse of calibration. A removed cell takes its share of every bond it held and of the
//! mass of its nodes; bonds and nodes left with no cell go.
//!
//! The shares are those of calibration itself ([`for_each_cell_bond`], [`node_mass_share`]),
//! and a bond is found by the key calibration merges by (node pair, kind and law), so that two
//! unmerged bonds of one node pair (a zone interface: two materials, two laws) each lose only
//! their own cells' shares. A bond or node that a removed cell touched gets its stiffness or
//! mass summed again over the cells that remain, in cell order, as calibration sums them: the
//! result equals, bit for bit, the model calibrated from the remaining cells alone. Bonds and
//! nodes no removed cell touched keep their values (a hand-edited model.msh is honoured there).

use std::collections::{HashMap, HashSet};

use crate::calibrate::{CalibrationError, MaterialConstants, Rule, for_each_cell_bond, node_mass_share};
use crate::model::{BondKind, Model};

/// The model after a removal, and where each of its parts came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Removal {
    /// The remaining model, nodes and bonds renumbered in their old order.
    pub model: Model,
    /// Per node of the new model, its index in the old one.
    pub node_of: Vec<usize>,
    /// Per bond of the new model, its index in the old one.
    pub bond_of: Vec<usize>,
    /// Cells, bonds and nodes removed.
    pub removed: [usize; 3],
}

/// Why a removal could not be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RemovalError {
    /// A cell's bonds could not be calibrated (see [`CalibrationError`]).
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
    #[error("{keep} keep flags for {cells} cells")]
    Length { keep: usize, cells: usize },
    #[error("cell {tag} has material index {material}, past the {materials} materials")]
    BadMaterial { tag: usize, material: usize, materials: usize },
    #[error(
        "cell {tag} holds the bond between nodes {i} and {j} ({kind:?}), which the model does not have: a model of other materials or another inter-block rule?"
    )]
    MissingBond { tag: usize, i: usize, j: usize, kind: BondKind },
    #[error(
        "the bond between nodes {i} and {j} ({kind:?}) has stiffness {model:e} N/m, but its cells give {cells:e} N/m: a model calibrated with other materials or thickness?"
    )]
    Stiffness { i: usize, j: usize, kind: BondKind, model: f64, cells: f64 },
}

type Key = (usize, usize, BondKind, u64);

/// Removes the cells whose `keep` flag is false. `materials` (per material index), `lambda`
/// and `rule` must be those the model was calibrated with.
pub fn remove_cells(
    model: &Model,
    keep: &[bool],
    materials: &[MaterialConstants],
    lambda: f64,
    rule: Rule,
) -> Result<Removal, RemovalError> {
    if keep.len() != model.cells.len() {
        return Err(RemovalError::Length { keep: keep.len(), cells: model.cells.len() });
    }
    let material_of = |tag: usize, m: usize| {
        materials.get(m).ok_or(RemovalError::BadMaterial { tag, material: m, materials: materials.len() })
    };
    // The bonds and nodes a removed cell touches.
    let mut touched: HashSet<Key> = HashSet::new();
    // Their stiffness over every holder: a check that the model is of these materials.
    let mut total: HashMap<Key, f64> = HashMap::new();
    let mut touched_node = vec![false; model.nodes.len()];
    for (c, _) in model.cells.iter().zip(keep).filter(|(_, k)| !**k) {
        let m = material_of(c.tag, c.material)?;
        for_each_cell_bond(&model.nodes, &model.block, c.tag, &c.nodes, c.volume, m, c.material, lambda, rule, |b| {
            touched.insert(b.key());
            *total.entry(b.key()).or_default() += b.stiffness;
        })?;
        for &i in &c.nodes {
            touched_node[i] = true;
        }
    }
    // Their stiffness and mass summed again over the remaining cells, in cell order; the
    // first remaining holder owns a bond, as in calibration.
    let mut remaining: HashMap<Key, (f64, usize, usize)> = HashMap::new();
    let mut mass = model.mass.clone();
    for (m, _) in mass.iter_mut().zip(&touched_node).filter(|(_, t)| **t) {
        *m = 0.0;
    }
    let mut used = vec![false; model.nodes.len()];
    for (c, _) in model.cells.iter().zip(keep).filter(|(_, k)| **k) {
        let m = material_of(c.tag, c.material)?;
        for_each_cell_bond(&model.nodes, &model.block, c.tag, &c.nodes, c.volume, m, c.material, lambda, rule, |b| {
            if let Some(t) = total.get_mut(&b.key()) {
                *t += b.stiffness;
                remaining.entry(b.key()).and_modify(|e| e.0 += b.stiffness).or_insert((b.stiffness, c.tag, c.material));
            }
        })?;
        for &i in &c.nodes {
            used[i] = true;
            if touched_node[i] {
                mass[i] += node_mass_share(m.density, c.volume, c.nodes.len());
            }
        }
    }
    // Nodes: those some remaining cell holds, in their old order.
    let node_of: Vec<usize> = (0..model.nodes.len()).filter(|&i| used[i]).collect();
    let mut new_index = vec![usize::MAX; model.nodes.len()];
    for (k, &i) in node_of.iter().enumerate() {
        new_index[i] = k;
    }
    let mut out = Model {
        node_tags: node_of.iter().map(|&i| model.node_tags[i]).collect(),
        nodes: node_of.iter().map(|&i| model.nodes[i]).collect(),
        mass: node_of.iter().map(|&i| mass[i]).collect(),
        body: node_of.iter().map(|&i| model.body[i]).collect(),
        block: node_of.iter().map(|&i| model.block[i]).collect(),
        cells: Vec::new(),
        bonds: Vec::new(),
    };
    out.cells = model
        .cells
        .iter()
        .zip(keep)
        .filter(|(_, k)| **k)
        .map(|(c, _)| {
            let mut c = c.clone();
            c.nodes.iter_mut().for_each(|i| *i = new_index[*i]);
            c
        })
        .collect();
    // Bonds: a touched one takes its remaining share (or goes), any other stays as it is.
    let mut bond_of = Vec::with_capacity(model.bonds.len());
    let mut found = 0usize;
    for (b, bond) in model.bonds.iter().enumerate() {
        let law_key = materials.get(bond.material).map(|m| m.law_key[bond.kind as usize]);
        let key = law_key.map(|k| (bond.nodes[0], bond.nodes[1], bond.kind, k));
        let mut kept = bond.clone();
        match key {
            Some(key) if touched.contains(&key) => {
                found += 1;
                let cells = total[&key];
                // Round-off of a sum of a few positive shares in another order: 1e-12.
                if !((cells - bond.stiffness).abs() <= 1e-9 * bond.stiffness) {
                    let [i, j] = bond.nodes;
                    return Err(RemovalError::Stiffness { i, j, kind: bond.kind, model: bond.stiffness, cells });
                }
                let Some(&(stiffness, cell, material)) = remaining.get(&key) else { continue };
                kept.stiffness = stiffness;
                kept.cell = cell;
                kept.material = material;
            }
            _ => {}
        }
        kept.nodes = [new_index[bond.nodes[0]], new_index[bond.nodes[1]]];
        if kept.nodes.contains(&usize::MAX) {
            // Held by no remaining cell, yet untouched by the removed ones: not a bond of
            // any cell of this model; it goes with its nodes.
            continue;
        }
        out.bonds.push(kept);
        bond_of.push(b);
    }
    if found != touched.len() {
        // A removed cell holds a bond the model does not have: name one.
        let present: HashSet<Key> = model
            .bonds
            .iter()
            .filter_map(|b| {
                materials.get(b.material).map(|m| (b.nodes[0], b.nodes[1], b.kind, m.law_key[b.kind as usize]))
            })
            .collect();
        for (c, _) in model.cells.iter().zip(keep).filter(|(_, k)| !**k) {
            let m = material_of(c.tag, c.material)?;
            let mut missing = None;
            for_each_cell_bond(
                &model.nodes,
                &model.block,
                c.tag,
                &c.nodes,
                c.volume,
                m,
                c.material,
                lambda,
                rule,
                |b| {
                    if missing.is_none() && !present.contains(&b.key()) {
                        missing = Some(b);
                    }
                },
            )?;
            if let Some(b) = missing {
                return Err(RemovalError::MissingBond { tag: c.tag, i: b.nodes[0], j: b.nodes[1], kind: b.kind });
            }
        }
    }
    let removed = [
        keep.iter().filter(|k| !**k).count(),
        model.bonds.len() - out.bonds.len(),
        model.nodes.len() - out.nodes.len(),
    ];
    Ok(Removal { model: out, node_of, bond_of, removed })
}
