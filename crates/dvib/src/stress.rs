//! The virial cell stress (docs/physics.md, section 6), computed one way for every stage:
//!
//! ```text
//! sigma_c = (1 / V_c) sum_b w_bc (f_b / l_b) d_b (x) d_b
//! ```
//!
//! over the bonds b of cell c, `d_b` the current bond vector, `f_b` its force (tension
//! positive), and `w_bc` the share of bond b in cell c: 1 for a bond of one cell; for a merged
//! bond (one node pair held by several cells with identical laws) each holder's stiffness
//! share `V_c / N_c` over their sum, which is the stress of the unmerged model (exact where
//! the holders have one modulus). Putting a merged bond's whole force in one of its cells
//! instead scatters single-cell values by tens of percent. `sum_c V_c sigma_c` over the model
//! counts every bond once, whatever the shares.

use math::{Matrix, Vector};

use crate::model::Model;

/// The shares and volumes the virial needs, built once per model.
#[derive(Clone, Debug, PartialEq)]
pub struct CellStress {
    /// Per bond, its (cell index, weight) pairs.
    pub shares: Vec<Vec<(usize, f64)>>,
    /// Per cell, its volume V_c (m^3).
    pub volumes: Vec<f64>,
}

impl CellStress {
    /// The shares of every bond of `model` in its cells.
    pub fn new(model: &Model) -> Self {
        CellStress { shares: stress_shares(model), volumes: model.cells.iter().map(|c| c.volume).collect() }
    }

    /// The stress of every cell (Pa), the symmetric matrix `[[sxx, sxy], [syx, syy]]`, tension
    /// positive. `bond(b)`
    /// gives bond b's current vector `d` (m, from its first node to its second), length `l`
    /// (m) and force `f` (N); a bond of zero length adds nothing.
    pub fn compute(&self, mut bond: impl FnMut(usize) -> (Vector, f64, f64)) -> Vec<Matrix> {
        let mut out = vec![Matrix::zeros(); self.volumes.len()];
        for (b, w) in self.shares.iter().enumerate() {
            let (d, l, f) = bond(b);
            if !(l > 0.0) {
                continue;
            }
            let g = f / l;
            for &(c, weight) in w {
                let s = &mut out[c];
                s[(0, 0)] += weight * g * d.x * d.x;
                s[(0, 1)] += weight * g * d.x * d.y;
                s[(1, 1)] += weight * g * d.y * d.y;
            }
        }
        // Symmetric by construction: the off-diagonal is summed once.
        for (s, v) in out.iter_mut().zip(&self.volumes) {
            s[(0, 0)] /= v;
            s[(0, 1)] /= v;
            s[(1, 1)] /= v;
            s[(1, 0)] = s[(0, 1)];
        }
        out
    }
}

/// How each bond's virial enters the cell stress: per bond, the (cell index, weight)
/// pairs. A merged bond (the only bond of its node pair, held by several cells) is shared
/// by those cells in proportion to their stiffness shares V_c / N_c (exact where they
/// have one modulus): the stress of the unmerged model. Any other bond counts in its
/// owning cell (`cell`) with weight 1.
fn stress_shares(model: &Model) -> Vec<Vec<(usize, f64)>> {
    let mut holders: Vec<([usize; 2], usize, f64)> = Vec::new();
    for (ci, c) in model.cells.iter().enumerate() {
        let n = c.nodes.len();
        for a in 0..n {
            for b in a + 1..n {
                let (i, j) = (c.nodes[a].min(c.nodes[b]), c.nodes[a].max(c.nodes[b]));
                holders.push(([i, j], ci, c.volume / (n * (n - 1) / 2) as f64));
            }
        }
    }
    holders.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut per_pair: std::collections::HashMap<[usize; 2], usize> = std::collections::HashMap::new();
    for b in &model.bonds {
        *per_pair.entry(b.nodes).or_default() += 1;
    }
    let index: std::collections::HashMap<usize, usize> =
        model.cells.iter().enumerate().map(|(i, c)| (c.tag, i)).collect();
    model
        .bonds
        .iter()
        .map(|bond| {
            let start = holders.partition_point(|x| x.0 < bond.nodes);
            let end = holders.partition_point(|x| x.0 <= bond.nodes);
            let h = &holders[start..end];
            if per_pair[&bond.nodes] == 1 && h.len() > 1 {
                let total: f64 = h.iter().map(|x| x.2).sum();
                h.iter().map(|x| (x.1, x.2 / total)).collect()
            } else {
                index.get(&bond.cell).map(|&c| vec![(c, 1.0)]).unwrap_or_default()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Bond, BondKind, Cell};

    #[test]
    fn a_merged_bond_is_shared_by_its_cells() {
        // Two triangles of areas 0.5 and 1.0 sharing the edge 0-2, merged into one bond.
        let cell = |tag, nodes: Vec<usize>, volume| Cell { tag, nodes, body: 0, material: 0, volume };
        let bond = |nodes, cell| Bond { nodes, kind: BondKind::Intra, l0: 1.0, stiffness: 1.0, cell, material: 0 };
        let m = Model {
            cells: vec![cell(1, vec![0, 1, 2], 0.5), cell(2, vec![0, 2, 3], 1.0)],
            bonds: vec![bond([0, 1], 1), bond([0, 2], 1), bond([1, 2], 1), bond([2, 3], 2), bond([0, 3], 2)],
            ..Model::default()
        };
        let s = CellStress::new(&m).shares;
        assert_eq!(s[0], vec![(0, 1.0)]);
        assert_eq!(s[1], vec![(0, 1.0 / 3.0), (1, 2.0 / 3.0)]);
        assert_eq!(s[3], vec![(1, 1.0)]);
    }
}
