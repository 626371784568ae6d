//! The discretized virtual internal bond (DVIB) model: bond cells and their calibration, the
//! removal of cells (excavation), the bond laws and their registry, and the virial cell
//! stress (docs/physics.md). No I/O: the stages read and write files around it.

pub mod calibrate;
pub mod laws;
pub mod model;
pub mod remove;
pub mod scatter;
pub mod stress;

pub use laws::{Bilinear, BondLaw, BondPotential, BondState, Elastobrittle, Exponential, History, IntactLine};
pub use model::{Bond, BondKind, Cell, CellNodes, FixedDof, Model, NodeList, law_slot};
pub use stress::CellStress;
