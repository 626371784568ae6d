//! Fragments of a bond model at one frame (docs/physics.md, section 6): connected components of the
//! nodes over the bonds that are neither broken nor failed, their mass, size, centroid and
//! velocity, the Voronoi blocks they hold, which blocks are smashed, and the broken bonds by
//! kind. No I/O: the stage reads the frame and hands it over as slices.
//!
//! # Size: the area of a fragment's cells, shared at cut cells by node count
//! A fragment's size is its equivalent diameter `x = sqrt(4 A / pi)` (m), with `A` (m^2) the
//! **reference (undeformed) area of its cells**. A cell whose nodes all lie in one fragment
//! belongs to it whole. A *cut* cell (its nodes in two or more fragments, i.e. a crack runs
//! through it) is shared among those fragments by node count: each node carries `A_c / N_c` of
//! every cell around it, exactly as it carries `rho V_c / N_c` of the cell's mass in the lumped
//! mass matrix (docs/physics.md, section 1). So:
//! - `A = mass / (rho t)` exactly for a one-material fragment, and the areas of all fragments
//!   sum to the model's area, as their masses sum to its mass;
//! - no density has to be guessed for a node where two materials meet (the alternative,
//!   `sum m_i / (rho_i t)`, needs one density per node);
//! - the size is the fragment's material, not its footprint in the deformed frame: elastic
//!   strain does not change it, and a cut cell stretched across an opening crack adds nothing.
//!
//! The centroid and velocity are mass-weighted over the fragment's nodes, the centroid at the
//! deformed positions `x + u`.

use dvib::{BondKind, Model};
use math::{Point, Vector};

/// A bond state code as dynamic.msh writes it (`state` element data).
pub const INTACT: u8 = 0;
/// An intra-block bond broken past its limit stretch (irreversible).
pub const BROKEN: u8 = 1;
/// An inter-block bond failed past its failure stretch (irreversible).
pub const FAILED: u8 = 2;

/// Inputs that do not fit the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FragmentError {
    /// A per-node or per-bond slice has the wrong length.
    #[error("{what} has {got} entries, the model has {want}")]
    Size { what: &'static str, got: usize, want: usize },
    /// A bond state code other than 0, 1, 2.
    #[error("bond {bond} has state {code}, expected 0 (intact), 1 (broken) or 2 (failed)")]
    State { bond: usize, code: u8 },
    /// A node names a block that the block set does not have.
    #[error("node {node} lies in block {block}, which is not one of the {count} blocks")]
    Block { node: usize, block: i64, count: usize },
    /// A support names a node or a component that the model does not have.
    #[error("a support fixes component {component} of node {node}; the model has {nodes} nodes of 2 components")]
    Fixed { node: usize, component: usize, nodes: usize },
}

/// Disjoint sets over `0..n` with path halving and union by size.
#[derive(Debug, Clone)]
pub struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        UnionFind { parent: (0..n).collect(), size: vec![1; n] }
    }

    /// The representative of `i`'s set.
    pub fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Join the sets of `a` and `b`; whether they were apart.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
        true
    }

    /// A label per element, `0..count`, numbered in order of each set's lowest element (so
    /// label 0 is the set holding element 0), and the count.
    pub fn labels(&mut self) -> (Vec<usize>, usize) {
        let n = self.parent.len();
        let mut label_of_root = vec![usize::MAX; n];
        let mut labels = vec![0; n];
        let mut count = 0;
        for (i, label) in labels.iter_mut().enumerate() {
            let r = self.find(i);
            if label_of_root[r] == usize::MAX {
                label_of_root[r] = count;
                count += 1;
            }
            *label = label_of_root[r];
        }
        (labels, count)
    }
}

/// Fragment labels per node at one frame: components over the bonds with state [`INTACT`],
/// numbered by their lowest node (fragment 0 holds node 0). Returns the labels and the count.
pub fn label_nodes(model: &Model, state: &[u8]) -> Result<(Vec<usize>, usize), FragmentError> {
    check_states(model, state)?;
    let mut uf = UnionFind::new(model.nodes.len());
    for (b, s) in model.bonds.iter().zip(state) {
        if *s == INTACT {
            uf.union(b.nodes[0], b.nodes[1]);
        }
    }
    Ok(uf.labels())
}

fn check_len(what: &'static str, got: usize, want: usize) -> Result<(), FragmentError> {
    if got == want { Ok(()) } else { Err(FragmentError::Size { what, got, want }) }
}

fn check_states(model: &Model, state: &[u8]) -> Result<(), FragmentError> {
    check_len("the bond state", state.len(), model.bonds.len())?;
    match state.iter().position(|s| *s > FAILED) {
        Some(bond) => Err(FragmentError::State { bond, code: state[bond] }),
        None => Ok(()),
    }
}

/// The reference area each node carries (m^2): `A_c / N_c` of every cell around it, as the
/// lumped mass shares `rho V_c / N_c` (see the module documentation).
pub fn node_areas(model: &Model) -> Vec<f64> {
    let mut area = vec![0.0; model.nodes.len()];
    for c in &model.cells {
        let a = dvib::calibrate::polygon_area(&model.nodes, &c.nodes).abs() / c.nodes.len() as f64;
        for &i in &c.nodes {
            area[i] += a;
        }
    }
    area
}

/// The equivalent diameter of an area: `sqrt(4 A / pi)` (m).
pub fn equivalent_diameter(area: f64) -> f64 {
    (4.0 * area / std::f64::consts::PI).sqrt()
}

/// One fragment at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragment {
    /// Its label: fragments are numbered by their lowest node.
    pub id: usize,
    /// Its lowest node index.
    pub lowest_node: usize,
    /// Number of nodes.
    pub nodes: usize,
    /// Sum of the nodal masses (kg).
    pub mass: f64,
    /// Reference area of its cells, cut cells shared by node count (m^2).
    pub area: f64,
    /// Equivalent diameter `sqrt(4 area / pi)` (m).
    pub size: f64,
    /// Mass-weighted centroid of the deformed positions (m).
    pub centroid: Point,
    /// Mass-weighted velocity (m/s).
    pub velocity: Vector,
    /// The ids of the Voronoi blocks it holds nodes of, ascending (empty for a body without
    /// blocks).
    pub blocks: Vec<usize>,
}

/// The fragments of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Fragmentation {
    /// Fragment id per node.
    pub label: Vec<usize>,
    /// The fragments, by id (ascending lowest node).
    pub fragments: Vec<Fragment>,
}

impl Fragmentation {
    /// The fragment a cell belongs to whole, `None` for a cut cell (nodes in several
    /// fragments).
    pub fn cell_fragment(&self, cell_nodes: &[usize]) -> Option<usize> {
        let first = self.label[*cell_nodes.first()?];
        cell_nodes.iter().all(|&i| self.label[i] == first).then_some(first)
    }

    /// The total mass of the fragments (kg).
    pub fn total_mass(&self) -> f64 {
        self.fragments.iter().map(|f| f.mass).sum()
    }
}

/// The fragments of a model at one frame. `state`: per bond (model order) 0 intact, 1 broken,
/// 2 failed; `displacement`, `velocity`: per node (m, m/s).
pub fn fragmentation(
    model: &Model,
    state: &[u8],
    displacement: &[Vector],
    velocity: &[Vector],
) -> Result<Fragmentation, FragmentError> {
    let n = model.nodes.len();
    check_len("the displacement", displacement.len(), n)?;
    check_len("the velocity", velocity.len(), n)?;
    let (label, count) = label_nodes(model, state)?;
    let area = node_areas(model);
    // Sums per fragment; the first-moment sums are divided by the mass at the end.
    let mut frags: Vec<Fragment> = (0..count)
        .map(|id| Fragment {
            id,
            lowest_node: usize::MAX,
            nodes: 0,
            mass: 0.0,
            area: 0.0,
            size: 0.0,
            centroid: Point::origin(),
            velocity: Vector::zeros(),
            blocks: Vec::new(),
        })
        .collect();
    for i in 0..n {
        let f = &mut frags[label[i]];
        let m = model.mass[i];
        f.lowest_node = f.lowest_node.min(i);
        f.nodes += 1;
        f.mass += m;
        f.area += area[i];
        f.centroid += m * (model.nodes[i] + displacement[i]).coords;
        f.velocity += m * velocity[i];
        if model.block[i] >= 0 {
            f.blocks.push(model.block[i] as usize);
        }
    }
    for f in &mut frags {
        f.size = equivalent_diameter(f.area);
        if f.mass > 0.0 {
            f.centroid /= f.mass;
            f.velocity /= f.mass;
        } else {
            // A massless fragment (a node with no cell): its own position and velocity.
            let i = f.lowest_node;
            f.centroid = model.nodes[i] + displacement[i];
            f.velocity = velocity[i];
        }
        f.blocks.sort_unstable();
        f.blocks.dedup();
    }
    Ok(Fragmentation { label, fragments: frags })
}

/// How one Voronoi block's mass splits over the fragments.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSplit {
    /// The block id.
    pub id: usize,
    /// The mass of its nodes (kg); 0 for a block that holds no node.
    pub mass: f64,
    /// `(fragment id, mass of the block's nodes in it)`, by fragment id.
    pub pieces: Vec<(usize, f64)>,
    /// Whether its largest piece holds at most `1 - fraction` of `mass`, i.e. the other pieces
    /// together hold at least the smash fraction.
    pub smashed: bool,
}

/// Per block `0..block_count`, how its nodes' mass splits over the fragments; a block is
/// smashed when its largest piece holds at most `1 - fraction` (e.g. 0.95) of its mass, i.e.
/// the other pieces together hold at least `fraction` (docs/physics.md, section 6.4): a block
/// ground into many small pieces is smashed even though no piece holds `fraction` of it. Nodes
/// with block -1 (bodies without blocks) are ignored.
pub fn block_splits(
    model: &Model,
    frag: &Fragmentation,
    block_count: usize,
    fraction: f64,
) -> Result<Vec<BlockSplit>, FragmentError> {
    check_len("the fragment labels", frag.label.len(), model.nodes.len())?;
    let mut splits: Vec<BlockSplit> =
        (0..block_count).map(|id| BlockSplit { id, mass: 0.0, pieces: Vec::new(), smashed: false }).collect();
    // (block, fragment, mass) triples, summed after sorting: deterministic and O(n log n).
    let mut triples = Vec::new();
    for (i, &b) in model.block.iter().enumerate() {
        if b < 0 {
            continue;
        }
        if b as u64 >= block_count as u64 {
            return Err(FragmentError::Block { node: i, block: b, count: block_count });
        }
        triples.push((b as usize, frag.label[i], i));
    }
    triples.sort_unstable();
    for (b, f, i) in triples {
        let s = &mut splits[b];
        s.mass += model.mass[i];
        match s.pieces.last_mut() {
            Some((g, m)) if *g == f => *m += model.mass[i],
            _ => s.pieces.push((f, model.mass[i])),
        }
    }
    for s in &mut splits {
        // The rest summed piece by piece rather than `mass - largest`: a block cut in two then
        // compares its smaller piece itself with the fraction, as the rule before this did.
        let largest = (0..s.pieces.len()).max_by(|&a, &b| s.pieces[a].1.total_cmp(&s.pieces[b].1));
        let rest: f64 = s.pieces.iter().enumerate().filter(|(k, _)| Some(*k) != largest).map(|(_, p)| p.1).sum();
        s.smashed = rest > 0.0 && rest >= fraction * s.mass;
    }
    Ok(splits)
}

/// Blocks that fall apart without an intra-block bond broken: the mesh does not resolve
/// them (their nodes are joined only through inter-block bonds, a block smaller than a few
/// cells), so the failure of their inter-block bonds alone splits them. Smashing is
/// intra-block fracture: such a block is not smashed. Clears `smashed` on them and returns
/// their ids.
pub fn unflag_mesh_splits(model: &Model, state: &[u8], splits: &mut [BlockSplit]) -> Result<Vec<usize>, FragmentError> {
    check_states(model, state)?;
    let mut intra_broken = vec![false; splits.len()];
    for (b, &st) in model.bonds.iter().zip(state) {
        let block = model.block[b.nodes[0]];
        if b.kind == BondKind::Intra && st != INTACT && block >= 0 && (block as usize) < splits.len() {
            intra_broken[block as usize] = true;
        }
    }
    let mut ids = Vec::new();
    for s in splits.iter_mut() {
        if s.smashed && !intra_broken[s.id] {
            s.smashed = false;
            ids.push(s.id);
        }
    }
    Ok(ids)
}

/// Bonds that are not intact, by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BrokenBonds {
    /// Intra-block bonds broken (or failed).
    pub intra: usize,
    /// Inter-block bonds failed (or broken).
    pub inter: usize,
}

/// Count the bonds whose state is not intact, by kind.
pub fn broken_bonds(model: &Model, state: &[u8]) -> Result<BrokenBonds, FragmentError> {
    check_states(model, state)?;
    let mut out = BrokenBonds::default();
    for (b, s) in model.bonds.iter().zip(state) {
        if *s != INTACT {
            match b.kind {
                BondKind::Intra => out.intra += 1,
                BondKind::Inter => out.inter += 1,
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dvib::{Bond, Cell};

    /// Two unit triangles sharing an edge (a unit square), one node per block corner.
    fn square() -> Model {
        let nodes = math::points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let bond = |i, j, kind| Bond { nodes: [i, j], kind, l0: 1.0, stiffness: 1.0, cell: 1, material: 0 };
        Model {
            node_tags: vec![1, 2, 3, 4],
            nodes,
            mass: vec![1.0, 2.0, 1.0, 2.0],
            body: vec![0; 4],
            block: vec![0, 0, 1, 1],
            cells: vec![
                Cell { tag: 1, nodes: vec![0, 1, 2].into(), body: 0, material: 0, volume: 0.5 },
                Cell { tag: 2, nodes: vec![0, 2, 3].into(), body: 0, material: 0, volume: 0.5 },
            ],
            bonds: vec![
                bond(0, 1, BondKind::Intra),
                bond(1, 2, BondKind::Inter),
                bond(0, 2, BondKind::Inter),
                bond(2, 3, BondKind::Intra),
                bond(0, 3, BondKind::Inter),
            ],
        }
    }

    #[test]
    fn union_find_labels_by_lowest_element() {
        let mut uf = UnionFind::new(5);
        uf.union(4, 1);
        uf.union(3, 2);
        assert!(!uf.union(1, 4));
        assert_eq!(uf.labels(), (vec![0, 1, 2, 2, 1], 3));
    }

    #[test]
    fn node_areas_sum_to_the_model_area() {
        let a = node_areas(&square());
        assert_eq!(a, vec![1.0 / 3.0, 1.0 / 6.0, 1.0 / 3.0, 1.0 / 6.0]);
    }

    #[test]
    fn cutting_the_square_between_its_blocks() {
        let m = square();
        let zero = vec![Vector::zeros(); 4];
        let v = [[1.0, 0.0], [1.0, 0.0], [0.0, 3.0], [0.0, 3.0]].map(Vector::from);
        let whole = fragmentation(&m, &[0; 5], &zero, &v).unwrap();
        assert_eq!(whole.fragments.len(), 1);
        assert_eq!(whole.fragments[0].blocks, vec![0, 1]);
        assert!((whole.fragments[0].area - 1.0).abs() < 1e-15);
        // Fail the three inter bonds: blocks {0, 1} and {2, 3} part.
        let state = [0, 2, 2, 0, 2];
        let f = fragmentation(&m, &state, &zero, &v).unwrap();
        assert_eq!(f.label, vec![0, 0, 1, 1]);
        let (a, b) = (&f.fragments[0], &f.fragments[1]);
        assert_eq!((a.mass, b.mass, a.nodes, a.lowest_node, b.lowest_node), (3.0, 3.0, 2, 0, 2));
        assert_eq!(a.velocity, Vector::new(1.0, 0.0));
        assert_eq!(b.velocity, Vector::new(0.0, 3.0));
        assert_eq!(a.centroid, Point::new(2.0 / 3.0, 0.0));
        assert_eq!((a.area, b.area), (0.5, 0.5));
        assert_eq!((a.blocks.clone(), b.blocks.clone()), (vec![0], vec![1]));
        assert_eq!(f.cell_fragment(&[0, 1, 2]), None);
        assert_eq!(broken_bonds(&m, &state).unwrap(), BrokenBonds { intra: 0, inter: 3 });
        // Neither block is split: nothing is smashed.
        assert!(block_splits(&m, &f, 2, 0.05).unwrap().iter().all(|s| !s.smashed));
        // Break bond 0-1 too: block 0 splits 1 kg / 2 kg, smashed at 5 %, not at 40 %.
        let state = [1, 2, 2, 0, 2];
        let f = fragmentation(&m, &state, &zero, &v).unwrap();
        assert_eq!(f.fragments.len(), 3);
        let s = block_splits(&m, &f, 2, 0.05).unwrap();
        assert_eq!(s[0].pieces, vec![(0, 1.0), (1, 2.0)]);
        assert!(s[0].smashed && !s[1].smashed);
        assert!(!block_splits(&m, &f, 2, 0.4).unwrap()[0].smashed);
        // A broken intra bond smashed it: it stays smashed.
        let mut s2 = s.clone();
        assert!(unflag_mesh_splits(&m, &state, &mut s2).unwrap().is_empty() && s2[0].smashed);
    }

    #[test]
    fn a_block_the_mesh_does_not_resolve_splits_without_being_smashed() {
        // Block 0 holds nodes 0 and 1 joined only by an inter bond (the block is thinner than
        // a cell): failing the inter bonds splits it, and no intra bond broke.
        let mut m = square();
        m.block = vec![0, 1, 1, 0];
        m.bonds = vec![
            Bond { nodes: [0, 1], kind: BondKind::Inter, l0: 1.0, stiffness: 1.0, cell: 1, material: 0 },
            Bond { nodes: [1, 2], kind: BondKind::Intra, l0: 1.0, stiffness: 1.0, cell: 1, material: 0 },
            Bond { nodes: [0, 2], kind: BondKind::Inter, l0: 1.0, stiffness: 1.0, cell: 1, material: 0 },
            Bond { nodes: [2, 3], kind: BondKind::Inter, l0: 1.0, stiffness: 1.0, cell: 2, material: 0 },
            Bond { nodes: [0, 3], kind: BondKind::Inter, l0: 1.0, stiffness: 1.0, cell: 2, material: 0 },
        ];
        // Every inter bond failed: fragments {0}, {1, 2}, {3}; block 0 = nodes 0 and 3, split.
        let state = [2, 0, 2, 2, 2];
        let zero = vec![Vector::zeros(); 4];
        let f = fragmentation(&m, &state, &zero, &zero).unwrap();
        let mut s = block_splits(&m, &f, 2, 0.05).unwrap();
        assert!(s[0].smashed, "split by fragments");
        assert_eq!(unflag_mesh_splits(&m, &state, &mut s).unwrap(), vec![0]);
        assert!(!s[0].smashed && !s[1].smashed);
    }

    #[test]
    fn a_block_is_smashed_when_its_largest_piece_holds_at_most_1_minus_f() {
        // Loose nodes, every node its own piece (no bonds). Block 0: 90 kg and ten 1 kg
        // chips; block 1: 96 kg and four chips; block 2: pulverised into 25 pieces of 4 kg;
        // block 3: cut 50/50.
        let blocks: [Vec<f64>; 4] = [
            std::iter::once(90.0).chain([1.0; 10]).collect(),
            std::iter::once(96.0).chain([1.0; 4]).collect(),
            vec![4.0; 25],
            vec![50.0, 50.0],
        ];
        let mut m = Model::default();
        for (b, masses) in blocks.iter().enumerate() {
            for &mass in masses {
                m.node_tags.push(m.nodes.len() + 1);
                m.nodes.push(Point::new(m.nodes.len() as f64, 0.0));
                m.mass.push(mass);
                m.body.push(0);
                m.block.push(b as i64);
            }
        }
        let n = m.nodes.len();
        let frag = Fragmentation { label: (0..n).collect(), fragments: Vec::new() };
        let s = block_splits(&m, &frag, 4, 0.05).unwrap();
        // Largest 90 %, 96 %, 4 %, 50 % against 1 - F = 95 %.
        let smashed: Vec<bool> = s.iter().map(|b| b.smashed).collect();
        assert_eq!(smashed, vec![true, false, true, true]);
        // The rule it replaces (two or more pieces of at least F each) missed blocks 0 and 2.
        let old: Vec<bool> =
            s.iter().map(|b| b.pieces.iter().filter(|(_, x)| *x >= 0.05 * b.mass).count() >= 2).collect();
        assert_eq!(old, vec![false, false, false, true]);
        // Whatever the old rule smashes, the new one does too: the second piece is in the rest.
        assert!(old.iter().zip(&smashed).all(|(o, n)| !o || *n));
        // At F = 0.1, block 0's chips (10 kg of 100) are just enough; at 0.11 they are not.
        assert!(block_splits(&m, &frag, 4, 0.1).unwrap()[0].smashed);
        assert!(!block_splits(&m, &frag, 4, 0.11).unwrap()[0].smashed);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let m = square();
        let z = vec![Vector::zeros(); 4];
        assert_eq!(
            fragmentation(&m, &[0; 4], &z, &z).unwrap_err(),
            FragmentError::Size { what: "the bond state", got: 4, want: 5 }
        );
        assert_eq!(fragmentation(&m, &[0, 0, 3, 0, 0], &z, &z).unwrap_err(), FragmentError::State { bond: 2, code: 3 });
        assert!(matches!(fragmentation(&m, &[0; 5], &z[..3], &z), Err(FragmentError::Size { .. })));
        let f = fragmentation(&m, &[0; 5], &z, &z).unwrap();
        assert_eq!(block_splits(&m, &f, 1, 0.05).unwrap_err(), FragmentError::Block { node: 2, block: 1, count: 1 });
    }
}
