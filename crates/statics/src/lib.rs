//! Implicit statics of a DVIB bond model (docs/physics.md, section 4, "Implicit statics"): the
//! loads (gravity on the lumped masses, boundary pressures as nodal forces) are ramped
//! linearly over load steps; at each level `F_int(u) = lambda R` is solved by Newton-Raphson
//! with the consistent bond tangent
//!
//! ```text
//! K_b = k_t n (x) n + (f / l) (I - n (x) n),   n the current unit bond vector,
//! ```
//!
//! assembled into a sparse matrix over the free degrees of freedom (fixed components are
//! eliminated: zero displacement, rollers), solved with faer's sparse Cholesky while the
//! tangent is positive definite and sparse LU otherwise, each symbolic factorisation computed
//! once and reused. A backtracking line search on the residual norm guards every step.
//! Convergence: `||lambda R - F_int||_free <= tolerance * ||lambda R||` (the residual over the
//! free components, relative to the whole load vector at that level).
//!
//! Breakage: after a converged level the bond states are updated (irreversibly, through
//! [`dvib::BondPotential::update`]); if any bond broke (or failed), the same level is solved
//! again, until none breaks. Each such solve is a *round* of the step.
//!
//! No I/O here: the `solve-static` stage reads the files and writes the results.

// Index loops over dofs and 2x2 blocks read like the formulas; `!(x > 0.0)` is meant to be
// true for NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod error;
mod linear;
mod newton;
mod supports;
mod system;

pub use error::StaticError;
pub use linear::{LinearFailure, LinearSolver, LinearTimes, MAX_LINEAR_RESIDUAL, Method};
pub use newton::{LineSearch, Round, StaticOptions, StaticSolver, StepRecord, StepTimes, Tangent};
pub use supports::{check_supports, components};
pub use system::System;

pub use dvib::{FixedDof, law_slot};
