//! Explicit dynamics of a [`dvib::Model`] (docs/physics.md, section 4): velocity Verlet with the
//! lumped mass, mass-proportional and local damping, fixed and prescribed-velocity degrees of
//! freedom, the stable time step bound, energy accounting and a watchdog. No file I/O: the
//! `solve-dynamic` stage reads and writes around it.
//!
//! Speed: the model is converted into structure-of-arrays (positions, velocities, forces as
//! flat `f64` arrays; nodes renumbered into scanline bands for locality) and a CSR of
//! node -> incident bonds in which each bond appears at both ends with its own `u32` other
//! node, `1 / l0`, `k l0`, law slot and history byte (the history value in an array of its
//! own that only bonds with one read). Forces are gathered "full-neighbour" in one
//! parallel pass over fixed node chunks (each end evaluates the bond, bit-identically, so no
//! per-bond force array is written and read back; that measured faster than a bond pass plus
//! a gather, see README.md); every sum runs in a fixed order over fixed chunks, so results are
//! bit-identical for any thread count.
//!
//! Bond laws are any type implementing [`dvib::BondPotential`] (default [`dvib::BondLaw`]);
//! a new law needs no edit here.
//!
//! # Step
//! With `h = dt / 2`, per step:
//! 1. kick and drift, per node: `v += h F / m`, damping, `x += dt v`;
//! 2. per node, over its bonds: strain `D = l / l0 - 1`, state update
//!    ([`dvib::BondPotential::step`]), and `F = F_ext + sum_b (f_b / l_b) (x_other - x_i)` in a fixed
//!    order; then `v += h F / m`, damping.
//!
//! Inside [`ExplicitSolver::run`], step 2 of one step and step 1 of the next are one fused
//! pass over the nodes (double-buffered positions and velocities), with the same operations in
//! the same order, so the result is bit-identical to stepping one at a time.
//!
//! Fixed components have `1 / m = 0` and keep their prescribed velocity (0 for a plain
//! support). Damping acts after each half kick, on free components only, as two exactly
//! accounted velocity maps: mass-proportional damping `C = a M` as `v *= exp(-a h)` (the exact
//! solution of `m v' = -a m v` over the half step), local damping as `|v| -= alpha |F| h / m`
//! clamped at zero (a force `alpha |F|` opposing the velocity that cannot reverse it). Each
//! map is an effective force `m (v - w) / h`; its dissipation is the trapezoid work of that
//! force over the drift of the step, as for every other force in velocity Verlet, so the
//! balance error stays the Verlet error alone.
//!
//! # Determinism
//! Every pass works on fixed chunks of [`NODE_CHUNK`] nodes; each chunk is processed
//! sequentially and per-chunk sums are added in chunk order, so any thread count gives
//! bit-identical results. The force pass of a small model on several threads gives the parts
//! of a chunk to separate tasks, so that the threads share its few chunks evenly; a part
//! keeps the terms of its sums, and the chunk's sums add them in node order (`stats`), so the
//! bits are still those of the whole chunk.
//!
//! # Energy accounting (see `accounts`)
//! Kinetic and strain energy are evaluated at output; the work of the constant loads
//! (gravity, nodal forces) is `sum F . (u - u_start)`, which is what the trapezoid rule on
//! force . displacement increments telescopes to for constant forces; the reactions of
//! prescribed-velocity DOFs are integrated by the trapezoid rule per step. A bond that breaks
//! or fails between `x_n` and `x_{n+1}` releases what the integrator took out of the
//! mechanical energy: `Phi_old(D_n) + (f_old(D_n) + f_new(D_{n+1})) (l_{n+1} - l_n) / 2 -
//! Phi_new(D_{n+1})`, the energy it held at the start of the step plus the trapezoid work
//! done on it during the step, minus what its compressive branch still stores. (Charging
//! `Phi_old(D_{n+1}) - Phi_new(D_{n+1})` instead, the energy at the first strain past the
//! limit, leaves a balance error of first order in dt: about 8 % at 0.9 of the bound in the
//! pull test, 2.3 % at half that; this form leaves a second-order one.)
//! Any change of a bond's history (its state, or its law's own value) is charged the same
//! way, so a new law with a history needs no edit here.
//!
//! # Modules
//! `options` (what a caller sets), `solver` (the state and its construction), `layout` (the
//! structure-of-arrays), `kernel` (the per-chunk passes), `step` (velocity Verlet), `bound`
//! (the stable time step), `accounts` (energies, history records, watchdog), `contact_stage`
//! (contact inside the loop), `output` (frames and fields in model order), `restart` (the state
//! between two steps, out and back in).

mod accounts;
mod bound;
mod contact_stage;
mod energy;
mod error;
pub mod fixtures;
mod huge;
mod kernel;
mod kicks;
mod layout;
mod options;
mod output;
mod release;
mod restart;
mod rotation;
mod solver;
mod split;
mod stats;
mod step;
mod straight;

pub use dvib::law_slot;
pub use energy::{Energies, HistoryRecord};
pub use error::SolveError;
pub use huge::{release_free_heap, return_large_blocks};
pub use options::{DEFAULT_DT_FRACTION, ExplicitOptions, FixedDof, StableDt, TimeStep, Wall};
pub use output::Frame;
pub use restart::{AccountsState, ContactStageState, ReleaseState, RestartState, WatchState};
pub use solver::{ExplicitSolver, NODE_CHUNK, StepTimes};
