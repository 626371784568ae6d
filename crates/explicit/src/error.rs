//! The error enum of the crate.

/// Everything that can go wrong building or running a solver. Every input reachable from a
/// file gives one of these, never a panic; indices are those of the [`dvib::Model`] (model
/// order), not the solver's internal order.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The model as a whole is inconsistent (array lengths, sizes beyond `u32`).
    #[error("invalid model: {what}")]
    InvalidModel { what: String },
    /// A node has a non-finite position or a non-positive or non-finite mass.
    #[error("node {node}: {what}")]
    InvalidNode { node: usize, what: String },
    /// A bond refers to a missing node, cell or law, or has a bad length or stiffness.
    #[error("bond {bond}: {what}")]
    InvalidBond { bond: usize, what: String },
    /// A cell has a non-positive or non-finite volume, or a duplicated tag.
    #[error("cell {cell}: {what}")]
    InvalidCell { cell: usize, what: String },
    /// A bond law's parameters are invalid ([`dvib::BondPotential::validate`]).
    #[error("bond law {index}: {what}")]
    InvalidLaw { index: usize, what: String },
    /// An option is out of range; `key` names the field of [`crate::ExplicitOptions`].
    #[error("option `{key}`: {what}")]
    InvalidOption { key: &'static str, what: String },
    /// The time step exceeds the stable bound of docs/physics.md, section 4 and
    /// `allow_unstable_dt` was not set.
    #[error(
        "dt = {dt:e} s is above the stable bound {bound:e} s (set by node {node}); lower dt or \
         set allow_unstable_dt to go on"
    )]
    DtAboveBound { dt: f64, bound: f64, node: usize },
    /// An automatic time step was asked for but no bound exists.
    #[error("no stable time step bound exists ({reason}); give an explicit dt")]
    NoStableBound { reason: String },
    /// The watchdog stopped the run: a non-finite value or a runaway energy. The solver keeps
    /// the last good state ([`crate::ExplicitSolver::last_good`]).
    #[error(
        "unstable at step {step} (t = {time:e} s): {what}; likely cause: {cause}; the last good \
         state is step {last_good_step}"
    )]
    Unstable { step: u64, time: f64, what: String, cause: String, last_good_step: u64 },
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    ThreadPool(String),
}
