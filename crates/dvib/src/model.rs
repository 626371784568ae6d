//! The in-memory bond model that classify-bonds builds and the solvers read.

/// Which potential family a bond belongs to (PHYSICS.md section 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BondKind {
    /// Both nodes in one Voronoi block (or the body has no blocks): elastobrittle.
    Intra = 0,
    /// Nodes in different blocks (rule `bond`) or a bond of a cut cell (rule `cell`):
    /// exponential cohesion.
    Inter = 1,
}

/// The parameters of a bond's force law (PHYSICS.md section 3); the stiffness k and l0 are
/// per bond, these are shared by every bond of one material and kind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BondLaw {
    /// f = k l0 D while D <= beta - 1, then broken (compression only). `beta: None` is linear
    /// elastic and unbreakable.
    Elastobrittle { beta: Option<f64> },
    /// f = k l0 D exp(-D/dc), dc = B - 1; linear continuation below D = -cap*dc (`cap: None`
    /// keeps the pure exponential); failed (compression only) once D >= failure*dc.
    Exponential { dc: f64, cap: Option<f64>, failure: f64 },
}

/// One bond cell (a mesh element): its nodes, owner and size.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Element tag in the mesh file.
    pub tag: usize,
    /// Node indices (into `Model::nodes`), counter-clockwise.
    pub nodes: Vec<usize>,
    /// Index of the body (scenario order).
    pub body: usize,
    /// Index of the material (into the sorted material names of the scenario).
    pub material: usize,
    /// Volume V_c = area * thickness in 2D (m^3).
    pub volume: f64,
}

/// One bond: a node pair with its calibrated stiffness.
#[derive(Clone, Debug, PartialEq)]
pub struct Bond {
    /// Node indices (into `Model::nodes`), lower index first.
    pub nodes: [usize; 2],
    pub kind: BondKind,
    /// Initial length (m).
    pub l0: f64,
    /// Calibrated stiffness k = Phi''(l0) (N/m); the sum over merged bonds.
    pub stiffness: f64,
    /// Tag of the owning cell (the first one for a merged bond).
    pub cell: usize,
    /// Index of the material of the owning cell.
    pub material: usize,
}

/// A calibrated DVIB model in 2D.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// Node tags of the mesh file, one per node.
    pub node_tags: Vec<usize>,
    /// Reference positions (m).
    pub nodes: Vec<[f64; 2]>,
    /// Lumped mass per node (kg).
    pub mass: Vec<f64>,
    /// Body index per node.
    pub body: Vec<usize>,
    /// Global block index per node, -1 where the body has no blocks.
    pub block: Vec<i64>,
    pub cells: Vec<Cell>,
    pub bonds: Vec<Bond>,
}

impl Model {
    /// How each bond's virial enters the cell stress: per bond, the (cell index, weight)
    /// pairs. A merged bond (the only bond of its node pair, held by several cells) is shared
    /// by those cells in proportion to their stiffness shares V_c / N_c (exact where they
    /// have one modulus): the stress of the unmerged model. Any other bond counts in its
    /// owning cell (`cell`) with weight 1.
    pub fn stress_shares(&self) -> Vec<Vec<(usize, f64)>> {
        let mut holders: Vec<([usize; 2], usize, f64)> = Vec::new();
        for (ci, c) in self.cells.iter().enumerate() {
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
        for b in &self.bonds {
            *per_pair.entry(b.nodes).or_default() += 1;
        }
        let index: std::collections::HashMap<usize, usize> =
            self.cells.iter().enumerate().map(|(i, c)| (c.tag, i)).collect();
        self.bonds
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let s = m.stress_shares();
        assert_eq!(s[0], vec![(0, 1.0)]);
        assert_eq!(s[1], vec![(0, 1.0 / 3.0), (1, 2.0 / 3.0)]);
        assert_eq!(s[3], vec![(1, 1.0)]);
    }
}
