//! Bond cells to bonds (docs/physics.md, sections 1 and 2): every node pair of every cell is a bond,
//! calibrated as k = lambda E V_c / (N_c l0^2), with the cell's mass lumped equally on its nodes.

use math::Point;

use crate::model::{Bond, BondKind, Cell, Model, NodeList};

/// Which bonds get the inter-block potential.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Bonds whose two nodes lie in different blocks.
    Bond,
    /// Every bond of a cell whose nodes lie in two or more blocks.
    Cell,
}

/// What calibration needs of a material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialConstants {
    /// Density (kg/m^3).
    pub density: f64,
    /// Young's modulus of the intra-block potential (Pa).
    pub e_intra: f64,
    /// Young's modulus of the inter-block potential (Pa); None when the material has no
    /// inter-block law.
    pub e_inter: Option<f64>,
    /// An identity of the intra and inter law parameters (beta; B, cap, failure factor):
    /// bonds of one node pair merge only when their kind and this key agree.
    pub law_key: [u64; 2],
}

/// Calibration errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("cell {tag} has zero or negative area {area:e} m^2 (degenerate element)")]
    DegenerateCell { tag: usize, area: f64 },
    #[error("cell {tag} has two nodes at the same point")]
    ZeroLengthBond { tag: usize },
    #[error("cell {tag} needs an inter-block law, but material {material} has none")]
    MissingInterLaw { tag: usize, material: usize },
    #[error("cell {tag} refers to node index {node}, past the {nodes} nodes")]
    BadNode { tag: usize, node: usize, nodes: usize },
    #[error("cell {tag} has material index {material}, past the {materials} materials")]
    BadMaterial { tag: usize, material: usize, materials: usize },
}

/// A cell before calibration: its nodes (counter-clockwise or not), owner and material.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSpec {
    pub tag: usize,
    pub nodes: Vec<usize>,
    pub body: usize,
    pub material: usize,
}

/// Counts made while calibrating.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CalibrationSummary {
    /// Bonds before merging (sum over cells of N_c).
    pub cell_bonds: usize,
    /// Bonds removed by merging identical ones.
    pub merged: usize,
}

/// One bond of one cell, before merging: what calibration gives a node pair of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellBond {
    /// Node indices, lower first.
    pub nodes: [usize; 2],
    pub kind: BondKind,
    /// The merge key of its law ([`MaterialConstants::law_key`] of its kind).
    pub law_key: u64,
    /// Initial length (m).
    pub l0: f64,
    /// Its share of the stiffness, `lambda E V_c / (N_c l0^2)` (N/m).
    pub stiffness: f64,
}

impl CellBond {
    /// What identifies the model bond this share belongs to: two shares merge exactly when
    /// their keys are equal (same node pair, kind and law).
    pub fn key(&self) -> (usize, usize, BondKind, u64) {
        (self.nodes[0], self.nodes[1], self.kind, self.law_key)
    }
}

/// The mass each node of a cell receives (kg): `rho V_c / N_c`, the lumping every stage uses.
pub fn node_mass_share(density: f64, volume: f64, nodes: usize) -> f64 {
    density * volume / nodes as f64
}

/// Signed area (m^2) of a cell's polygon.
pub fn polygon_area(points: &[Point], nodes: &[usize]) -> f64 {
    let n = nodes.len();
    let mut twice = 0.0;
    for a in 0..n {
        let (p0, p1) = (points[nodes[a]], points[nodes[(a + 1) % n]]);
        twice += p0.x * p1.y - p1.x * p0.y;
    }
    0.5 * twice
}

/// Whether a cell's nodes lie in two or more blocks.
fn is_cut(block: &[i64], nodes: &[usize]) -> bool {
    nodes.iter().any(|&i| block[i] != block[nodes[0]])
}

/// Calls `f` with every bond of one cell: each node pair, in the cell's node order (a < b),
/// its kind by `rule`, and its calibrated share `k = lambda E V_c / (N_c l0^2)` with the `E` of
/// its kind (docs/physics.md, section 1). `nodes` in the order the model keeps
/// (counter-clockwise); `tag` names the cell in errors.
#[allow(clippy::too_many_arguments)]
pub fn for_each_cell_bond(
    points: &[Point],
    block: &[i64],
    tag: usize,
    nodes: &[usize],
    volume: f64,
    material: &MaterialConstants,
    material_index: usize,
    lambda: f64,
    rule: Rule,
    mut f: impl FnMut(CellBond),
) -> Result<(), CalibrationError> {
    let nc = nodes.len();
    let pairs = nc * (nc - 1) / 2;
    let cut = is_cut(block, nodes);
    for a in 0..nc {
        for b in a + 1..nc {
            let (i, j) = (nodes[a].min(nodes[b]), nodes[a].max(nodes[b]));
            let kind = match rule {
                Rule::Bond if block[i] != block[j] => BondKind::Inter,
                Rule::Cell if cut => BondKind::Inter,
                _ => BondKind::Intra,
            };
            let e = match kind {
                BondKind::Intra => material.e_intra,
                BondKind::Inter => {
                    material.e_inter.ok_or(CalibrationError::MissingInterLaw { tag, material: material_index })?
                }
            };
            let d = points[j] - points[i];
            let l0 = d.x.hypot(d.y);
            if !(l0 > 0.0) {
                return Err(CalibrationError::ZeroLengthBond { tag });
            }
            let stiffness = lambda * e * volume / (pairs as f64 * l0 * l0);
            f(CellBond { nodes: [i, j], kind, law_key: material.law_key[kind as usize], l0, stiffness });
        }
    }
    Ok(())
}

/// Build the calibrated model. `block[i]`: the block of node i (-1 without blocks);
/// `lambda`: 3 (plane stress) or 3.2 (plane strain); `thickness` (m).
#[allow(clippy::too_many_arguments)]
pub fn calibrate(
    points: &[Point],
    node_tags: Vec<usize>,
    block: Vec<i64>,
    cells: &[CellSpec],
    materials: &[MaterialConstants],
    lambda: f64,
    thickness: f64,
    rule: Rule,
) -> Result<(Model, CalibrationSummary), CalibrationError> {
    let n = points.len();
    let mut mass = vec![0.0; n];
    let mut body = vec![usize::MAX; n];
    let mut model_cells = Vec::with_capacity(cells.len());
    // Every cell's bonds with their cell tag and material, then merged by sorting: identical
    // bonds (same key) end up adjacent, in an order that does not depend on hashing.
    let mut raw: Vec<(CellBond, usize, usize)> = Vec::with_capacity(cells.len() * 3);
    let mut summary = CalibrationSummary::default();
    for c in cells {
        if let Some(&node) = c.nodes.iter().find(|&&i| i >= n) {
            return Err(CalibrationError::BadNode { tag: c.tag, node, nodes: n });
        }
        let m = materials.get(c.material).ok_or(CalibrationError::BadMaterial {
            tag: c.tag,
            material: c.material,
            materials: materials.len(),
        })?;
        let area = polygon_area(points, &c.nodes);
        let mut nodes = c.nodes.clone();
        if area < 0.0 {
            nodes.reverse();
        }
        let area = area.abs();
        if !(area > 0.0) {
            return Err(CalibrationError::DegenerateCell { tag: c.tag, area });
        }
        let volume = area * thickness;
        for &i in &nodes {
            mass[i] += node_mass_share(m.density, volume, nodes.len());
            if body[i] == usize::MAX {
                body[i] = c.body;
            }
        }
        for_each_cell_bond(points, &block, c.tag, &nodes, volume, m, c.material, lambda, rule, |b| {
            raw.push((b, c.tag, c.material))
        })?;
        model_cells.push(Cell {
            tag: c.tag,
            nodes: NodeList::from_slice(&nodes),
            body: c.body,
            material: c.material,
            volume,
        });
    }
    summary.cell_bonds = raw.len();
    // Among identical bonds the first cell's (lowest position in `raw`) comes first and owns
    // the bond; the position makes the unstable sort deterministic.
    let mut order: Vec<u32> = (0..raw.len() as u32).collect();
    order.sort_unstable_by_key(|&r| {
        let (i, j, kind, key) = raw[r as usize].0.key();
        (i, j, kind as u8, key, r)
    });
    let mut bonds: Vec<Bond> = Vec::with_capacity(raw.len() / 2 + 1);
    let mut last = None;
    for r in order {
        let (b, cell, material) = raw[r as usize];
        if last == Some(b.key()) {
            if let Some(m) = bonds.last_mut() {
                m.stiffness += b.stiffness;
            }
            summary.merged += 1;
        } else {
            bonds.push(Bond { nodes: b.nodes, kind: b.kind, l0: b.l0, stiffness: b.stiffness, cell, material });
            last = Some(b.key());
        }
    }
    let body = body.into_iter().map(|b| if b == usize::MAX { 0 } else { b }).collect();
    let model = Model { node_tags, nodes: points.to_vec(), mass, body, block, cells: model_cells, bonds };
    Ok((model, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat() -> MaterialConstants {
        MaterialConstants { density: 2000.0, e_intra: 10e9, e_inter: Some(5e9), law_key: [1, 2] }
    }

    /// Two triangles sharing the diagonal of the unit square.
    fn square(blocks: Vec<i64>, rule: Rule) -> (Model, CalibrationSummary) {
        let pts = math::points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let cells = [
            CellSpec { tag: 1, nodes: vec![0, 1, 2], body: 0, material: 0 },
            CellSpec { tag: 2, nodes: vec![0, 3, 2], body: 0, material: 0 }, // clockwise on purpose
        ];
        calibrate(&pts, vec![1, 2, 3, 4], blocks, &cells, &[mat()], 3.0, 0.5, rule).unwrap()
    }

    #[test]
    fn calibration_gives_lambda_e_v_per_cell() {
        let (m, s) = square(vec![-1; 4], Rule::Bond);
        assert_eq!(s.cell_bonds, 6);
        assert_eq!(s.merged, 1, "the shared diagonal merges");
        assert_eq!(m.bonds.len(), 5);
        // Each cell: sum k l0^2 = lambda E V = 3 * 10e9 * 0.25; the diagonal holds both cells'.
        let total: f64 = m.bonds.iter().map(|b| b.stiffness * b.l0 * b.l0).sum();
        assert!((total - 2.0 * 3.0 * 10e9 * 0.25).abs() <= 1e-12 * total);
        let mass: f64 = m.mass.iter().sum();
        assert!((mass - 2000.0 * 0.5).abs() < 1e-12 * mass);
        assert!(m.cells.iter().all(|c| super::polygon_area(&m.nodes, &c.nodes) > 0.0), "cells made counter-clockwise");
    }

    #[test]
    fn rules_bond_and_cell_differ_on_a_cut_cell() {
        // Node 1 alone in block 1: cell 1 is cut, cell 2 is not.
        let (m, _) = square(vec![0, 1, 0, 0], Rule::Bond);
        let inter: Vec<_> = m.bonds.iter().filter(|b| b.kind == BondKind::Inter).map(|b| b.nodes).collect();
        assert_eq!(inter, vec![[0, 1], [1, 2]]);
        let (m, s) = square(vec![0, 1, 0, 0], Rule::Cell);
        let inter = m.bonds.iter().filter(|b| b.kind == BondKind::Inter).count();
        assert_eq!(inter, 3, "all bonds of the cut cell");
        assert_eq!(s.merged, 0, "the diagonal is inter in one cell and intra in the other");
        assert_eq!(m.bonds.len(), 6);
    }
}
