//! The one error enum of the static solver.

/// What can go wrong in a static solve. The binary decides the exit status: a
/// [`StaticError::Mechanism`] or a bad input is the scene's fault (exit 2), the others are a
/// run that could not finish (exit 1).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticError {
    /// The supports leave a connected piece free to move as a rigid body: the tangent
    /// stiffness is singular before anything has broken.
    #[error(
        "a mechanism: body {body} ({nodes} nodes) is free to {free} (its supports fix {fixed} displacement components); \
         the stiffness matrix is singular — add `boundary` rules with `fix` that hold it"
    )]
    Mechanism {
        /// Index of the body (scenario order) of the free piece.
        body: usize,
        /// Nodes of the free piece.
        nodes: usize,
        /// The rigid motions left free, in words ("translate in x", "rotate", ...).
        free: String,
        /// How many displacement components of the piece are fixed.
        fixed: usize,
    },
    /// The inputs do not fit together (laws, supports or loads of the wrong size, a node
    /// index past the model, a non-finite load).
    #[error("{0}")]
    Input(String),
    /// Newton-Raphson did not reach the tolerance within the iteration limit.
    #[error(
        "load step {step} (load factor {load_factor}): Newton did not converge in {iterations} iterations \
         (residual {residual:.3e} N, {relative:.3e} of the load, tolerance {tolerance:.1e}){context}"
    )]
    NotConverged {
        step: usize,
        load_factor: f64,
        iterations: usize,
        residual: f64,
        relative: f64,
        tolerance: f64,
        /// Extra words (bonds broken so far).
        context: String,
    },
    /// The tangent could not be factorised or gave a useless solution: a mechanism that
    /// appeared during the solve (bonds broken in tension carry no tension stiffness).
    #[error(
        "load step {step}, iteration {iteration}: the tangent stiffness is singular ({why}); \
         a mechanism — {hint}"
    )]
    Singular {
        step: usize,
        iteration: usize,
        why: String,
        hint: String,
        /// Bonds broken or failed when it happened (0: the scene itself is a mechanism).
        broken: usize,
    },
    /// A bond shrank to zero length (nodes on top of each other): the model has collapsed.
    #[error("load step {step}, iteration {iteration}: bond {bond} has zero length (the model collapsed)")]
    Collapsed { step: usize, iteration: usize, bond: usize },
    /// A non-finite value appeared (overflow of an exponential bond, a blow-up).
    #[error("load step {step}, iteration {iteration}: a non-finite value appeared ({what})")]
    NonFinite { step: usize, iteration: usize, what: String },
    /// The sparse matrix has more entries than the index type holds.
    #[error("the tangent has {0} nonzeros, more than this solver indexes (2^32 - 1)")]
    TooLarge(usize),
}
