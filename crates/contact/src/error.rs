//! The one error type of this crate.

/// Everything that can go wrong in the contact stage. Inputs never panic: a bad input is one
/// of these, named with the offending index and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// A slice does not have one entry per node (or, for `cells`, a valid shape).
    #[error("{what}: {len} entries, expected {expected}")]
    Length {
        /// Which input (`"positions"`, `"velocities"`, `"forces"`, `"mass"`, ...).
        what: &'static str,
        /// Its length.
        len: usize,
        /// The length expected (the number of nodes, for per-node slices).
        expected: usize,
    },
    /// A cell names a node that does not exist.
    #[error("cell {cell}: node index {node} out of range ({n_nodes} nodes)")]
    NodeIndex {
        /// Index of the cell in the input slice.
        cell: usize,
        /// The node index it names.
        node: usize,
        /// The number of nodes.
        n_nodes: usize,
    },
    /// A bond given to [`crate::pieces`] names a node that does not exist.
    #[error("bond {bond}: node index {node} out of range ({n_nodes} nodes)")]
    BondIndex {
        /// Position of the bond in the iterator.
        bond: usize,
        /// The node index it names.
        node: usize,
        /// The number of nodes.
        n_nodes: usize,
    },
    /// A cell has fewer than 3 nodes.
    #[error("cell {cell}: {len} nodes, a cell needs at least 3")]
    CellSize {
        /// Index of the cell in the input slice.
        cell: usize,
        /// Its node count.
        len: usize,
    },
    /// More nodes than the 32-bit indices used internally can hold.
    #[error("{n_nodes} nodes: at most {max} are supported")]
    TooManyNodes {
        /// The number of nodes given.
        n_nodes: usize,
        /// The largest supported count.
        max: usize,
    },
    /// A parameter is not finite or outside its range.
    #[error("parameter {name} = {value}: {expected}")]
    Parameter {
        /// Parameter name (`"distance"`, `"stiffness"`, `"friction"`, `"skin"`, ...).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A per-node or per-bond input value is not finite or outside its range.
    #[error("{what} of {index}: {value} ({expected})")]
    Value {
        /// Which input (`"mass of node"`, `"reference position of node"`, `"bond length"`, ...).
        what: &'static str,
        /// The node or bond index.
        index: usize,
        /// The value found (the first non-finite component for a position).
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A median was asked of an empty list.
    #[error("{what}: the list is empty, no median to take")]
    Empty {
        /// Which list.
        what: &'static str,
    },
    /// A position or velocity of a surface node is not finite at a force evaluation.
    #[error("{what} of node {node} is not finite: [{x}, {y}]")]
    NonFinite {
        /// `"position"` or `"velocity"`.
        what: &'static str,
        /// The node index.
        node: usize,
        /// Its first component.
        x: f64,
        /// Its second component.
        y: f64,
    },
}
