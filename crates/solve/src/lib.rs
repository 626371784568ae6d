//! Explicit dynamics of a [`dvib::Model`] (PHYSICS.md section 4): velocity Verlet with the
//! lumped mass, mass-proportional and local damping, fixed and prescribed-velocity degrees of
//! freedom, the stable time step bound, energy accounting and a watchdog. No file I/O: the
//! `solve-dynamic` stage reads and writes around it.
//!
//! Speed: the model is converted into structure-of-arrays (positions, velocities, forces as
//! flat `f64` arrays; nodes renumbered into scanline bands for locality) and a CSR of
//! node -> incident bonds in which each bond appears at both ends with its own `u32` other
//! node, `1 / l0`, `k l0`, law slot and state byte. Forces are gathered "full-neighbour" in one
//! parallel pass over fixed node chunks (each end evaluates the bond, bit-identically, so no
//! per-bond force array is written and read back; on this memory-bound kind of machine that
//! measured faster than a bond pass plus a gather, see README.md); every sum runs in a fixed
//! order over fixed chunks, so results are bit-identical for any thread count.
//!
//! Bond laws are any type implementing [`dvib::BondPotential`] (default [`dvib::BondLaw`]);
//! a new law needs no edit here.

mod contact_stage;
mod energy;
mod error;
mod explicit;
pub mod fixtures;
mod huge;
mod kernel;
mod layout;

pub use energy::{Energies, HistoryRecord};
pub use error::SolveError;
pub use explicit::{ExplicitOptions, ExplicitSolver, FixedDof, Frame, StableDt, TimeStep, law_slot};
