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
