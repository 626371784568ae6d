//! Writing MSH 4.1, ASCII or binary.
//!
//! Output is deterministic. In ASCII every `f64` is written in the shortest form that reads
//! back to the same bits (`ryu`: `0.1`, `2.0`, `1e-300`, `5e-324`, `-0.0`; NaN as `NaN`,
//! infinities as `inf` / `-inf`, which gmsh and meshio read but which lose a NaN's payload).
//! In binary every number is its bytes in the machine's byte order, as gmsh writes them (the
//! crate documentation gives the layout), except the tags of a data block (name, time, step,
//! counts), which are text lines there as in ASCII, the time in the same shortest form.
//!
//! The writer is split by what each part does: [`check`] (what makes a mesh or a data block
//! unwritable, found before anything is written), [`out`] (the buffer that every number and
//! line goes through, as text or as bytes), [`layout`] (the entity blocks of `$Nodes` and
//! `$Elements` and the rows of `$Entities`), [`ascii`] and [`binary`] (the mesh sections in
//! each format) and [`data`] (`$NodeData` / `$ElementData` blocks). This module holds
//! [`Format`] and the public entry points.

use std::io::{self, Write};

use crate::{DataBlock, DataSection, Mesh};

mod ascii;
mod binary;
mod check;
mod data;
mod layout;
mod out;

use check::{check_block, check_mesh};
pub use data::DataHead;
use out::Out;

/// How numbers are written: as text or as their bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Format {
    /// MSH 4.1 ASCII (`$MeshFormat` `4.1 0 8`): every number as text, the shortest that reads
    /// back to the same bits.
    #[default]
    Ascii,
    /// MSH 4.1 binary (`4.1 1 8`, then the integer 1 in the machine's byte order): counts and
    /// tags as 8-byte `size_t` (4-byte `int` for entity tags, dimensions, element types and
    /// data tags), coordinates and values as 8-byte `double`s. Several times faster to write
    /// and read than ASCII, and smaller where values have many digits
    /// (`examples/msh_io_bench.rs` measures both).
    Binary,
}

/// Writes `mesh` as MSH 4.1 ASCII; the same as [`write_with`] with [`Format::Ascii`].
pub fn write<W: Write>(mesh: &Mesh, w: W) -> io::Result<()> {
    write_with(mesh, w, Format::Ascii)
}

/// Writes `mesh` as MSH 4.1 in `format`: `$MeshFormat`, `$PhysicalNames` (when there are names),
/// `$Entities`, `$Nodes`, `$Elements`, then every node data block and every element data
/// block in order.
///
/// `$Entities` lists `mesh.entities` in order, then any entity that nodes or elements use but
/// that is missing there (without physical tags), each with the bounding box of the nodes
/// classified on it and of the nodes of its elements (zeros when it has none), and no
/// bounding entities. Nodes and elements are written in order, a new entity block starting
/// wherever the entity (or the element type) changes.
///
/// For meshio (Debian's 5.x) to read the file right: every node data block lists every node
/// and every element data block every element, in file order (meshio ignores the tags and
/// keeps only the last block of each name); either every element's entity has a physical tag
/// or none has (meshio refuses a mix); a physical name holds no `\\` (meshio splits the
/// line like a shell, so `a\\b` comes back as `a\b`).
///
/// In binary, meshio (Debian's 5.x) reads data blocks only when their tags are 1, 2, ..., n
/// in order (it refuses the file otherwise), so that a file meant for meshio numbers its nodes
/// and elements from 1 in file order.
///
/// Fails with `InvalidInput`, before writing anything, when the mesh cannot be written as it
/// is: a name holding `"` or a line break, an entity dimension outside 0..=3, a tag 0, an
/// element whose node count does not fit its type, a data block with 0 components or a value
/// count other than `tags.len() * components`; in binary also an element type whose node count
/// this crate does not know ([`nodes_per_element`](crate::nodes_per_element) is `None`: a
/// binary file does not give it) and a data tag above `i32::MAX` (binary data tags are `int`).
pub fn write_with<W: Write>(mesh: &Mesh, w: W, format: Format) -> io::Result<()> {
    check_mesh(mesh, format)?;
    mesh.node_data.iter().try_for_each(|b| check_block(b, format))?;
    mesh.element_data.iter().try_for_each(|b| check_block(b, format))?;
    let mut out = Out::new(w);
    match format {
        Format::Ascii => out.mesh(mesh)?,
        Format::Binary => out.mesh_binary(mesh)?,
    }
    for block in &mesh.node_data {
        out.data(DataSection::Node, block, format)?;
    }
    for block in &mesh.element_data {
        out.data(DataSection::Element, block, format)?;
    }
    out.finish()
}

/// Appends one `$NodeData` or `$ElementData` block to a file that [`write()`] started, e.g. one
/// field of one frame of a dynamic run (`block.time` the time, `block.step` the frame index).
///
/// The data are not checked against the mesh; meshio assigns them by position, ignoring the
/// tags, so a block meant for meshio lists every node (element) of the file in file order.
/// Fails with `InvalidInput` as [`write()`] does for a block.
pub fn write_data_block<W: Write>(w: W, section: DataSection, block: &DataBlock) -> io::Result<()> {
    write_data_block_with(w, section, block, Format::Ascii)
}

/// Appends one data block in `format`, as [`write_data_block`] does; the format must be the
/// one the file was started with by [`write_with`] (a file is all ASCII or all binary).
pub fn write_data_block_with<W: Write>(
    w: W,
    section: DataSection,
    block: &DataBlock,
    format: Format,
) -> io::Result<()> {
    check_block(block, format)?;
    let mut out = Out::new(w);
    out.data(section, block, format)?;
    out.finish()
}

/// Appends one data block as [`write_data_block_with`] does, its `count` entries (a tag and
/// `head.components` values each) taken from an iterator instead of a [`DataBlock`], so that
/// a large field is written without being gathered first. The same bytes as the block
/// holding those entries. The checks come entry by entry: a bad name fails before anything is
/// written, a bad entry (tag 0, a binary tag above `i32::MAX`, the wrong number of values) or
/// a count the iterator does not give fails with part of the block written.
pub fn write_data_with<W: Write, V: AsRef<[f64]>>(
    w: W,
    section: DataSection,
    head: &DataHead,
    count: usize,
    entries: impl Iterator<Item = (usize, V)>,
    format: Format,
) -> io::Result<()> {
    check::check_name(head.name, "data block name")?;
    if head.components == 0 {
        return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("data block {:?}: no components", head.name)));
    }
    let mut out = Out::new(w);
    out.data_entries(section, head, count, entries, format)?;
    out.finish()
}
