//! The one error type of the crate.

/// What went wrong reading an MSH file, or checking a [`Mesh`](crate::Mesh).
///
/// Read errors carry the 1-based line number of the input where the problem was found; the
/// binary that read the file adds the file name.
#[derive(Debug, thiserror::Error)]
pub enum MshError {
    /// A line does not hold what the format requires there.
    #[error("line {line}: expected {expected}, found {found}")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// What the format requires there, e.g. `3 node coordinates`.
        expected: String,
        /// What the line holds instead, e.g. `2` or `'abc'`.
        found: String,
    },
    /// The input ends inside a section (or before any section).
    #[error("unexpected end of file in {section} (line {line})")]
    UnexpectedEof {
        /// The section being read, e.g. `$Elements`.
        section: String,
        /// 1-based number of the line that was expected but is missing.
        line: usize,
    },
    /// A valid MSH file that this crate does not read (binary, another version).
    #[error("line {line}: {what}")]
    Unsupported {
        /// 1-based line number.
        line: usize,
        /// What is not supported and what to do instead.
        what: String,
    },
    /// A [`Mesh`](crate::Mesh) whose parts do not fit together (found by
    /// [`Mesh::validate`](crate::Mesh::validate)), e.g. an element naming a node that does not
    /// exist.
    #[error("inconsistent mesh: {0}")]
    Inconsistent(String),
    /// Reading the input failed (including input that is not UTF-8).
    #[error("reading MSH input: {0}")]
    Io(#[from] std::io::Error),
}
