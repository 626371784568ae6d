//! Which data blocks a read keeps: [`DataFilter`] (all, some fields by name, none) and the
//! [`ReadOptions`] that carry it to [`read_bytes_with`](crate::read_bytes_with) and the other
//! `_with` readers.

/// Which `$NodeData` / `$ElementData` blocks a read keeps, by field name (the block's first
/// string tag). The others are stepped over without parsing their values; see
/// [`read_bytes_with`](crate::read_bytes_with).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum DataFilter<'a> {
    /// Every block (what [`read_bytes`](crate::read_bytes) does).
    #[default]
    All,
    /// The blocks whose field is one of these names, in either section, e.g.
    /// `DataFilter::Only(&["displacement", "velocity", "state"])`.
    Only(&'a [&'a str]),
    /// No block: the mesh alone.
    None,
}

impl DataFilter<'_> {
    /// Whether a block of field `name` is kept.
    pub fn keeps(&self, name: &str) -> bool {
        match self {
            DataFilter::All => true,
            DataFilter::Only(names) => names.contains(&name),
            DataFilter::None => false,
        }
    }
}

/// How to read a file: [`read_bytes_with`](crate::read_bytes_with),
/// [`read_from_with`](crate::read_from_with), [`read_with`](crate::read_with).
/// `ReadOptions::default()` reads everything, as [`read_bytes`](crate::read_bytes) does.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadOptions<'a> {
    /// Which data blocks to keep.
    pub data: DataFilter<'a>,
}
