//! The one error type of the crate.

/// What went wrong reading an MSH file, or checking a [`Mesh`](crate::Mesh).
///
/// Errors reading an ASCII file carry the 1-based line number of the input where the problem was
/// found. In a binary file line numbers mean nothing past the first binary section, so its
/// errors carry the section and the 0-based byte offset instead ([`BinarySyntax`](Self::BinarySyntax),
/// [`BinaryEof`](Self::BinaryEof)); only the `$MeshFormat` header, which comes first in both
/// formats, is reported by line. The binary that read the file adds the file name.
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
    /// A binary file holds something the format does not allow where it is: a node tag 0, an
    /// entity dimension 5, an element type without a known node count, a text line that is not
    /// UTF-8, ...
    #[error("{section}, byte {offset}: expected {expected}, found {found}")]
    BinarySyntax {
        /// The section being read, e.g. `$Nodes`.
        section: String,
        /// 0-based byte offset in the input of the field (or text line) that is wrong.
        offset: usize,
        /// What the format requires there, e.g. `a node tag (an integer >= 1)`.
        expected: String,
        /// What the field holds instead, e.g. `0`.
        found: String,
    },
    /// A binary file ends inside a section, or a count in it asks for more bytes than the rest
    /// of the file holds (which is how a corrupt count shows: nothing is allocated for it).
    #[error("unexpected end of file in {section} (byte {offset}): expected {expected}, {left} bytes left")]
    BinaryEof {
        /// The section being read, e.g. `$Elements`.
        section: String,
        /// 0-based byte offset in the input where the missing data should start.
        offset: usize,
        /// What should follow, e.g. `40 node tags and coordinates (1280 bytes)`.
        expected: String,
        /// Bytes of input left from `offset`.
        left: usize,
    },
    /// A valid MSH file that this crate does not read (another version, a binary file whose
    /// `size_t` is neither 4 nor 8 bytes).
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
    /// Reading the input failed, including text that is not UTF-8 in an ASCII file or in the
    /// `$MeshFormat` header.
    #[error("reading MSH input: {0}")]
    Io(#[from] std::io::Error),
}
