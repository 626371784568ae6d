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

/// The shares and volumes the virial needs, built once per model. The shares are kept flat
/// (bond b's cells are entries `start[b]..start[b + 1]`), not as a vector per bond, and
/// without their weights, which follow from the cells (1 for a bond of one cell, else each
/// holder's `V_c / N_c` over their sum): a frame writer holds them through the whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct CellStress {
    start: Vec<u32>,
    cell: Vec<u32>,
    /// Per cell, its number of node pairs `N_c` (each a potential bond).
    pairs: Vec<u32>,
    /// Per cell, its volume V_c (m^3).
    pub volumes: Vec<f64>,
}

impl CellStress {
    /// The shares of every bond of `model` in its cells.
    pub fn new(model: &Model) -> Self {
        let mut s = CellStress {
            start: Vec::with_capacity(model.bonds.len() + 1),
            // About two shares per bond (a merged bond's two cells); the slack is given back.
            cell: Vec::with_capacity(2 * model.bonds.len()),
            pairs: model.cells.iter().map(|c| pairs_of(c.nodes.len())).collect(),
            volumes: model.cells.iter().map(|c| c.volume).collect(),
        };
        s.start.push(0);
        stress_shares(model, &mut s);
        s.cell.shrink_to_fit();
        s
    }

    /// Cell `c`'s stiffness share of a pair it holds, `V_c / N_c`.
    fn part(&self, c: usize) -> f64 {
        self.volumes[c] / self.pairs[c] as f64
    }

    /// Bond b's (cell index, weight) pairs.
    pub fn shares(&self, b: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let cells = &self.cell[self.start[b] as usize..self.start[b + 1] as usize];
        let total: f64 = if cells.len() > 1 { cells.iter().map(|&c| self.part(c as usize)).sum() } else { 1.0 };
        let one = cells.len() == 1;
        cells.iter().map(move |&c| (c as usize, if one { 1.0 } else { self.part(c as usize) / total }))
    }

    /// The stress of every cell (Pa), the symmetric matrix `[[sxx, sxy], [syx, syy]]`, tension
    /// positive. `bond(b)`
    /// gives bond b's current vector `d` (m, from its first node to its second), length `l`
    /// (m) and force `f` (N); a bond of zero length adds nothing.
    pub fn compute(&self, bond: impl FnMut(usize) -> (Vector, f64, f64)) -> Vec<Matrix> {
        self.compute_cells(0..self.volumes.len(), bond)
    }

    /// The stress of the cells `cells` alone, the same bits as [`CellStress::compute`]'s:
    /// `bond` is asked only for the bonds with a share in them, so that the cells can be
    /// computed a part at a time (a frame writer's peak memory) at about the cost of once.
    pub fn compute_cells(
        &self,
        cells: std::ops::Range<usize>,
        mut bond: impl FnMut(usize) -> (Vector, f64, f64),
    ) -> Vec<Matrix> {
        let mut out = vec![Matrix::zeros(); cells.len()];
        let inside = |c: &u32| cells.contains(&(*c as usize));
        for b in 0..self.start.len() - 1 {
            if !self.cell[self.start[b] as usize..self.start[b + 1] as usize].iter().any(inside) {
                continue;
            }
            let (d, l, f) = bond(b);
            if !(l > 0.0) {
                continue;
            }
            let g = f / l;
            for (c, weight) in self.shares(b).filter(|(c, _)| cells.contains(c)) {
                let s = &mut out[c - cells.start];
                s[(0, 0)] += weight * g * d.x * d.x;
                s[(0, 1)] += weight * g * d.x * d.y;
                s[(1, 1)] += weight * g * d.y * d.y;
            }
        }
        // Symmetric by construction: the off-diagonal is summed once.
        for (s, v) in out.iter_mut().zip(&self.volumes[cells]) {
            s[(0, 0)] /= v;
            s[(0, 1)] /= v;
            s[(1, 1)] /= v;
            s[(1, 0)] = s[(0, 1)];
        }
        out
    }

    /// The number of cells.
    pub fn cells(&self) -> usize {
        self.volumes.len()
    }
}

/// The node pairs of a cell of `n` nodes.
fn pairs_of(n: usize) -> u32 {
    (n * n.saturating_sub(1) / 2) as u32
}

/// How each bond's virial enters the cell stress: per bond in order, its (cell index, weight)
/// pairs appended to `out`. A merged bond (the only bond of
/// its node pair, held by several cells) is shared by those cells in proportion to their
/// stiffness shares V_c / N_c (exact where they have one modulus): the stress of the unmerged
/// model. Any other bond counts in its owning cell (`cell`) with weight 1.
fn stress_shares(model: &Model, out: &mut CellStress) {
    // Indices as u32 and in-place sorts: this runs beside the whole model at a stage's start.
    // A node pair is one u64 key, `i << 32 | j`, which sorts as `[i, j]` does and compares in
    // one instruction.
    let pair_key = |i: usize, j: usize| (i as u64) << 32 | j as u64;
    let mut holders: Vec<(u64, u32)> = Vec::with_capacity(3 * model.cells.len());
    for (ci, c) in model.cells.iter().enumerate() {
        let n = c.nodes.len();
        for a in 0..n {
            for b in a + 1..n {
                let (i, j) = (c.nodes[a].min(c.nodes[b]), c.nodes[a].max(c.nodes[b]));
                holders.push((pair_key(i, j), ci as u32));
            }
        }
    }
    holders.sort_unstable();
    let mut pairs: Vec<u64> = model.bonds.iter().map(|b| pair_key(b.nodes[0], b.nodes[1])).collect();
    pairs.sort_unstable();
    let mut index: Vec<(usize, u32)> = model.cells.iter().enumerate().map(|(i, c)| (c.tag, i as u32)).collect();
    index.sort_unstable();
    // One search of each sorted list per bond, its equal run read on from there (a pair has a
    // few holders and one or two bonds): half the searches of a lower and an upper bound each.
    for bond in &model.bonds {
        let key = pair_key(bond.nodes[0], bond.nodes[1]);
        let first = holders.partition_point(|x| x.0 < key);
        let h = &holders[first..first + holders[first..].iter().take_while(|x| x.0 == key).count()];
        let at = pairs.partition_point(|p| *p < key);
        let one_bond = pairs[at..].iter().take(2).take_while(|&&p| p == key).count() == 1;
        if one_bond && h.len() > 1 {
            out.cell.extend(h.iter().map(|x| x.1));
        } else if let Ok(k) = index.binary_search_by_key(&bond.cell, |e| e.0) {
            out.cell.push(index[k].1);
        }
        out.start.push(out.cell.len() as u32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Bond, BondKind, Cell};

    #[test]
    fn a_merged_bond_is_shared_by_its_cells() {
        // Two triangles of areas 0.5 and 1.0 sharing the edge 0-2, merged into one bond.
        let cell = |tag, nodes: Vec<usize>, volume| Cell { tag, nodes: nodes.into(), body: 0, material: 0, volume };
        let bond = |nodes, cell| Bond { nodes, kind: BondKind::Intra, l0: 1.0, stiffness: 1.0, cell, material: 0 };
        let m = Model {
            cells: vec![cell(1, vec![0, 1, 2], 0.5), cell(2, vec![0, 2, 3], 1.0)],
            bonds: vec![bond([0, 1], 1), bond([0, 2], 1), bond([1, 2], 1), bond([2, 3], 2), bond([0, 3], 2)],
            ..Model::default()
        };
        let s = CellStress::new(&m);
        let shares = |b| s.shares(b).collect::<Vec<_>>();
        assert_eq!(shares(0), vec![(0, 1.0)]);
        assert_eq!(shares(1), vec![(0, 1.0 / 3.0), (1, 2.0 / 3.0)]);
        assert_eq!(shares(3), vec![(1, 1.0)]);
    }

    /// The cells computed a part at a time give the whole computation's bits, and each part
    /// asks only for its own bonds.
    #[test]
    fn the_stress_of_a_part_of_the_cells_is_that_of_the_whole() {
        // A strip of 6 squares, each two triangles; bond b gets a vector and a force of its own.
        let mut cells = Vec::new();
        let mut bonds = Vec::new();
        let bond = |nodes, cell| Bond { nodes, kind: BondKind::Intra, l0: 1.0, stiffness: 1.0, cell, material: 0 };
        for k in 0..6 {
            let (a, b, c, d) = (2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3);
            cells.push(Cell { tag: 2 * k + 1, nodes: vec![a, c, d].into(), body: 0, material: 0, volume: 0.5 });
            cells.push(Cell { tag: 2 * k + 2, nodes: vec![a, d, b].into(), body: 0, material: 0, volume: 0.7 });
            bonds.extend([bond([a, c], 2 * k + 1), bond([c, d], 2 * k + 1), bond([a, d], 2 * k + 1)]);
            bonds.push(bond([b, d], 2 * k + 2));
            bonds.push(bond([a, b], 2 * k + 2));
        }
        let m = Model { cells, bonds, ..Model::default() };
        let s = CellStress::new(&m);
        let at = |b: usize| {
            let t = b as f64;
            (Vector::new(1.0 + 0.1 * t, 0.3 - 0.07 * t), (1.0 + 0.1 * t).hypot(0.3 - 0.07 * t), 10.0 - t)
        };
        let whole = s.compute(at);
        for part in [1, 5, 12] {
            let mut asked = Vec::new();
            let mut joined = Vec::new();
            for start in (0..s.cells()).step_by(part) {
                joined.extend(s.compute_cells(start..(start + part).min(s.cells()), |b| {
                    asked.push(b);
                    at(b)
                }));
            }
            assert_eq!(joined, whole, "parts of {part}");
            // Every bond has a share in one or two cells: asked once or twice over the parts.
            assert!(asked.len() >= m.bonds.len() && asked.len() <= 2 * m.bonds.len(), "parts of {part}");
        }
        assert!(whole.iter().all(|s| s[(0, 0)] != 0.0), "every cell has a stress");
    }
}
