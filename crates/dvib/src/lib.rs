//! The discretized virtual internal bond (DVIB) model: bond cells, their calibration, and the
//! bond potentials of PHYSICS.md. No I/O: the stages read and write files around it.

pub mod calibrate;
pub mod model;
pub mod potential;

pub use model::{Bond, BondKind, BondLaw, Cell, Model};
pub use potential::{BondPotential, BondState, Elastobrittle, Exponential};
