//! Writing MSH 4.1, ASCII or binary.
//!
//! Output is deterministic. In ASCII every `f64` is written in the shortest form that reads
//! back to the same bits (`ryu`: `0.1`, `2.0`, `1e-300`, `5e-324`, `-0.0`; NaN as `NaN`,
//! infinities as `inf` / `-inf`, which gmsh and meshio read but which lose a NaN's payload).
//! In binary every number is its bytes in the machine's byte order, as gmsh writes them (the
//! crate documentation gives the layout), except the tags of a data block (name, time, step,
//! counts), which are text lines there as in ASCII, the time in the same shortest form.

use std::collections::HashMap;
use std::io::{self, Write};

use crate::model::nodes_per_element;
use crate::{DataBlock, DataSection, Element, Mesh, Node};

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

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

fn check_name(name: &str, what: &str) -> io::Result<()> {
    if name.contains(['"', '\n', '\r']) {
        return Err(invalid(format!("{what} {name:?} holds a double quote or a line break")));
    }
    Ok(())
}

fn check_mesh(mesh: &Mesh, format: Format) -> io::Result<()> {
    for p in &mesh.physical_names {
        check_name(&p.name, "physical name")?;
        if !(0..=3).contains(&p.dim) {
            return Err(invalid(format!("physical group {:?} has dimension {}", p.name, p.dim)));
        }
    }
    let dims = mesh.entities.iter().map(|e| e.dim);
    let dims = dims.chain(mesh.nodes.iter().map(|n| n.entity_dim));
    let dims = dims.chain(mesh.elements.iter().map(|e| e.entity_dim));
    if let Some(d) = dims.into_iter().find(|d| !(0..=3).contains(d)) {
        return Err(invalid(format!("entity dimension {d} (expected 0 to 3)")));
    }
    if mesh.nodes.iter().any(|n| n.tag == 0) {
        return Err(invalid("node tag 0 (tags start at 1)".into()));
    }
    for e in &mesh.elements {
        if e.tag == 0 || e.nodes.contains(&0) {
            return Err(invalid(format!("element {} has tag 0 or node tag 0 (tags start at 1)", e.tag)));
        }
        let fits = match nodes_per_element(e.element_type) {
            Some(n) => e.nodes.len() == n,
            None if format == Format::Binary => {
                return Err(invalid(format!(
                    "element {} has type {}, whose node count a binary file does not give and this crate does not know",
                    e.tag, e.element_type
                )));
            }
            None => !e.nodes.is_empty(),
        };
        if !fits {
            return Err(invalid(format!("element {} of type {} has {} nodes", e.tag, e.element_type, e.nodes.len())));
        }
    }
    Ok(())
}

fn check_block(block: &DataBlock, format: Format) -> io::Result<()> {
    check_name(&block.name, "data block name")?;
    if block.components == 0 || Some(block.values.len()) != block.tags.len().checked_mul(block.components) {
        return Err(invalid(format!(
            "data block {:?} has {} tags, {} components and {} values",
            block.name,
            block.tags.len(),
            block.components,
            block.values.len()
        )));
    }
    if block.tags.contains(&0) {
        return Err(invalid(format!("data block {:?} has tag 0 (tags start at 1)", block.name)));
    }
    if format == Format::Binary
        && let Some(t) = block.tags.iter().find(|&&t| i32::try_from(t).is_err())
    {
        return Err(invalid(format!(
            "data block {:?} has tag {t}, above i32::MAX (binary data tags are int)",
            block.name
        )));
    }
    Ok(())
}

/// Formats into a buffer and hands it to the writer in large chunks.
struct Out<W: Write> {
    w: W,
    buf: Vec<u8>,
    floats: ryu::Buffer,
}

impl<W: Write> Out<W> {
    const CHUNK: usize = 1 << 16;

    fn new(w: W) -> Self {
        Out { w, buf: Vec::with_capacity(Self::CHUNK + 1024), floats: ryu::Buffer::new() }
    }

    fn str(&mut self, s: &str) {
        self.buf.extend_from_slice(s.as_bytes());
    }

    fn space(&mut self) {
        self.buf.push(b' ');
    }

    /// Ends a line, handing the buffer over once it is large.
    fn newline(&mut self) -> io::Result<()> {
        self.buf.push(b'\n');
        if self.buf.len() >= Self::CHUNK {
            self.w.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    fn float(&mut self, x: f64) {
        let text = self.floats.format(x);
        self.buf.extend_from_slice(text.as_bytes());
    }

    fn uint(&mut self, mut x: u64) {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            digits[i] = b'0' + (x % 10) as u8;
            x /= 10;
            if x == 0 {
                break;
            }
        }
        self.buf.extend_from_slice(&digits[i..]);
    }

    fn int(&mut self, x: i64) {
        if x < 0 {
            self.buf.push(b'-');
        }
        self.uint(x.unsigned_abs());
    }

    /// A line of space-separated integers.
    fn ints(&mut self, xs: &[i64]) -> io::Result<()> {
        for (i, &x) in xs.iter().enumerate() {
            if i > 0 {
                self.space();
            }
            self.int(x);
        }
        self.newline()
    }

    /// A line of space-separated unsigned integers (counts and tags, which may exceed
    /// `i64::MAX`: the reader reads them as `usize`).
    fn uints(&mut self, xs: &[u64]) -> io::Result<()> {
        for (i, &x) in xs.iter().enumerate() {
            if i > 0 {
                self.space();
            }
            self.uint(x);
        }
        self.newline()
    }

    fn finish(mut self) -> io::Result<()> {
        self.w.write_all(&self.buf)?;
        self.w.flush()
    }

    fn mesh(&mut self, mesh: &Mesh) -> io::Result<()> {
        self.str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
        self.physical_names(mesh)?;
        self.entities(mesh)?;
        self.nodes(mesh)?;
        self.elements(mesh)
    }

    /// `$PhysicalNames` (text in both formats), when there are names.
    fn physical_names(&mut self, mesh: &Mesh) -> io::Result<()> {
        if !mesh.physical_names.is_empty() {
            self.str("$PhysicalNames\n");
            self.uint(mesh.physical_names.len() as u64);
            self.newline()?;
            for p in &mesh.physical_names {
                self.int(p.dim.into());
                self.space();
                self.int(p.tag.into());
                self.str(" \"");
                self.str(&p.name);
                self.str("\"");
                self.newline()?;
            }
            self.str("$EndPhysicalNames\n");
        }
        Ok(())
    }

    fn entities(&mut self, mesh: &Mesh) -> io::Result<()> {
        let rows = entity_rows(mesh);
        self.str("$Entities\n");
        let count = |d: i32| rows.iter().filter(|r| r.dim == d).count() as i64;
        self.ints(&[count(0), count(1), count(2), count(3)])?;
        for dim in 0..=3 {
            for row in rows.iter().filter(|r| r.dim == dim) {
                self.int(row.tag.into());
                let (coords, n) = row.coords();
                for &x in &coords[..n] {
                    self.space();
                    self.float(x);
                }
                self.space();
                self.uint(row.physical_tags.len() as u64);
                for &p in row.physical_tags {
                    self.space();
                    self.int(p.into());
                }
                if dim > 0 {
                    self.str(" 0");
                }
                self.newline()?;
            }
        }
        self.str("$EndEntities\n");
        Ok(())
    }

    fn nodes(&mut self, mesh: &Mesh) -> io::Result<()> {
        let nodes = &mesh.nodes;
        let blocks = node_blocks(nodes);
        let min = nodes.iter().map(|n| n.tag).min().unwrap_or(0);
        let max = nodes.iter().map(|n| n.tag).max().unwrap_or(0);
        self.str("$Nodes\n");
        self.uints(&[blocks.len() as u64, nodes.len() as u64, min as u64, max as u64])?;
        for block in blocks {
            let nodes = &nodes[block];
            let first = &nodes[0];
            self.ints(&[first.entity_dim.into(), first.entity_tag.into(), 0, nodes.len() as i64])?;
            for n in nodes {
                self.uint(n.tag as u64);
                self.newline()?;
            }
            for n in nodes {
                self.float(n.xyz[0]);
                self.space();
                self.float(n.xyz[1]);
                self.space();
                self.float(n.xyz[2]);
                self.newline()?;
            }
        }
        self.str("$EndNodes\n");
        Ok(())
    }

    fn elements(&mut self, mesh: &Mesh) -> io::Result<()> {
        let elements = &mesh.elements;
        let blocks = element_blocks(elements);
        let min = elements.iter().map(|e| e.tag).min().unwrap_or(0);
        let max = elements.iter().map(|e| e.tag).max().unwrap_or(0);
        self.str("$Elements\n");
        self.uints(&[blocks.len() as u64, elements.len() as u64, min as u64, max as u64])?;
        for block in blocks {
            let elements = &elements[block];
            let first = &elements[0];
            self.ints(&[
                first.entity_dim.into(),
                first.entity_tag.into(),
                first.element_type.into(),
                elements.len() as i64,
            ])?;
            for e in elements {
                self.uint(e.tag as u64);
                for &n in &e.nodes {
                    self.space();
                    self.uint(n as u64);
                }
                self.newline()?;
            }
        }
        self.str("$EndElements\n");
        Ok(())
    }

    fn data(&mut self, section: DataSection, block: &DataBlock, format: Format) -> io::Result<()> {
        let name = section.name();
        self.str("$");
        self.str(name);
        self.str("\n1\n\"");
        self.str(&block.name);
        self.str("\"\n1\n");
        self.float(block.time);
        self.str("\n3\n");
        self.int(block.step);
        self.newline()?;
        self.uint(block.components as u64);
        self.newline()?;
        self.uint(block.tags.len() as u64);
        self.newline()?;
        let entries = block.tags.iter().zip(block.values.chunks_exact(block.components));
        match format {
            Format::Ascii => {
                for (tag, values) in entries {
                    self.uint(*tag as u64);
                    for &v in values {
                        self.space();
                        self.float(v);
                    }
                    self.newline()?;
                }
            }
            Format::Binary => {
                for (&tag, values) in entries {
                    // `check_block` made sure that the tag fits.
                    self.bin_int(tag as i32);
                    for &v in values {
                        self.bin_double(v);
                    }
                    self.maybe_flush()?;
                }
                self.buf.push(b'\n');
            }
        }
        self.str("$End");
        self.str(name);
        self.newline()
    }

    /// Hands the buffer over once it is large (binary records end with no newline).
    fn maybe_flush(&mut self) -> io::Result<()> {
        if self.buf.len() >= Self::CHUNK {
            self.w.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    fn bin_int(&mut self, x: i32) {
        self.buf.extend_from_slice(&x.to_ne_bytes());
    }

    fn bin_size(&mut self, x: usize) {
        self.buf.extend_from_slice(&(x as u64).to_ne_bytes());
    }

    fn bin_double(&mut self, x: f64) {
        self.buf.extend_from_slice(&x.to_ne_bytes());
    }

    fn mesh_binary(&mut self, mesh: &Mesh) -> io::Result<()> {
        self.str("$MeshFormat\n4.1 1 8\n");
        self.bin_int(1);
        self.str("\n$EndMeshFormat\n");
        self.physical_names(mesh)?;

        let rows = entity_rows(mesh);
        self.str("$Entities\n");
        for dim in 0..=3 {
            self.bin_size(rows.iter().filter(|r| r.dim == dim).count());
        }
        for dim in 0..=3 {
            for row in rows.iter().filter(|r| r.dim == dim) {
                self.bin_int(row.tag);
                let (coords, n) = row.coords();
                for &x in &coords[..n] {
                    self.bin_double(x);
                }
                self.bin_size(row.physical_tags.len());
                for &p in row.physical_tags {
                    self.bin_int(p);
                }
                if dim > 0 {
                    self.bin_size(0);
                }
                self.maybe_flush()?;
            }
        }
        self.str("\n$EndEntities\n");

        let nodes = &mesh.nodes;
        let blocks = node_blocks(nodes);
        self.str("$Nodes\n");
        self.bin_size(blocks.len());
        self.bin_size(nodes.len());
        self.bin_size(nodes.iter().map(|n| n.tag).min().unwrap_or(0));
        self.bin_size(nodes.iter().map(|n| n.tag).max().unwrap_or(0));
        for block in blocks {
            let nodes = &nodes[block];
            self.bin_int(nodes[0].entity_dim);
            self.bin_int(nodes[0].entity_tag);
            self.bin_int(0);
            self.bin_size(nodes.len());
            for n in nodes {
                self.bin_size(n.tag);
                self.maybe_flush()?;
            }
            for n in nodes {
                for &x in &n.xyz {
                    self.bin_double(x);
                }
                self.maybe_flush()?;
            }
        }
        self.str("\n$EndNodes\n");

        let elements = &mesh.elements;
        let blocks = element_blocks(elements);
        self.str("$Elements\n");
        self.bin_size(blocks.len());
        self.bin_size(elements.len());
        self.bin_size(elements.iter().map(|e| e.tag).min().unwrap_or(0));
        self.bin_size(elements.iter().map(|e| e.tag).max().unwrap_or(0));
        for block in blocks {
            let elements = &elements[block];
            let first = &elements[0];
            self.bin_int(first.entity_dim);
            self.bin_int(first.entity_tag);
            self.bin_int(first.element_type);
            self.bin_size(elements.len());
            for e in elements {
                self.bin_size(e.tag);
                for &n in &e.nodes {
                    self.bin_size(n);
                }
                self.maybe_flush()?;
            }
        }
        self.str("\n$EndElements\n");
        Ok(())
    }
}

/// The entity blocks of `$Nodes`: runs of consecutive nodes on the same entity.
fn node_blocks(nodes: &[Node]) -> Vec<std::ops::Range<usize>> {
    runs(nodes.len(), |i, j| nodes[i].entity_dim == nodes[j].entity_dim && nodes[i].entity_tag == nodes[j].entity_tag)
}

/// The entity blocks of `$Elements`: runs of consecutive elements with the same entity and type.
fn element_blocks(elements: &[Element]) -> Vec<std::ops::Range<usize>> {
    runs(elements.len(), |i, j| {
        let (a, b) = (&elements[i], &elements[j]);
        a.entity_dim == b.entity_dim && a.entity_tag == b.entity_tag && a.element_type == b.element_type
    })
}

/// An entity as `$Entities` lists it: with the bounding box of its nodes.
struct Row<'a> {
    dim: i32,
    tag: i32,
    physical_tags: &'a [i32],
    min: [f64; 3],
    max: [f64; 3],
}

impl Row<'_> {
    /// The point (3 numbers) or the box (6) written for the entity: zeros when it has no node.
    fn coords(&self) -> ([f64; 6], usize) {
        let (min, max) = if self.min[0] <= self.max[0] { (self.min, self.max) } else { ([0.0; 3], [0.0; 3]) };
        ([min[0], min[1], min[2], max[0], max[1], max[2]], if self.dim == 0 { 3 } else { 6 })
    }
}

/// The entities of `$Entities`: `mesh.entities` in order, then those that nodes or elements use
/// but that are missing there, each with its bounding box.
fn entity_rows(mesh: &Mesh) -> Vec<Row<'_>> {
    let mut rows: Vec<Row> = Vec::new();
    let mut slot: HashMap<(i32, i32), usize> = HashMap::new();
    let mut add = |rows: &mut Vec<Row<'_>>, dim: i32, tag: i32| -> usize {
        *slot.entry((dim, tag)).or_insert_with(|| {
            rows.push(Row { dim, tag, physical_tags: &[], min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] });
            rows.len() - 1
        })
    };
    for e in &mesh.entities {
        let i = add(&mut rows, e.dim, e.tag);
        if rows[i].physical_tags.is_empty() {
            rows[i].physical_tags = &e.physical_tags;
        }
    }
    let grow = |row: &mut Row, xyz: &[f64; 3]| {
        for (k, &x) in xyz.iter().enumerate() {
            row.min[k] = row.min[k].min(x);
            row.max[k] = row.max[k].max(x);
        }
    };
    let mut last = ((i32::MIN, i32::MIN), 0);
    for n in &mesh.nodes {
        let key = (n.entity_dim, n.entity_tag);
        if key != last.0 {
            last = (key, add(&mut rows, key.0, key.1));
        }
        grow(&mut rows[last.1], &n.xyz);
    }
    let index = mesh.node_index();
    for e in &mesh.elements {
        let key = (e.entity_dim, e.entity_tag);
        if key != last.0 {
            last = (key, add(&mut rows, key.0, key.1));
        }
        for &t in &e.nodes {
            if let Some(i) = index.get(t) {
                grow(&mut rows[last.1], &mesh.nodes[i].xyz);
            }
        }
    }

    rows
}

/// Splits `0..len` into maximal runs of consecutive indices `i` with `same(start, i)`.
fn runs(len: usize, same: impl Fn(usize, usize) -> bool) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=len {
        if i == len || !same(start, i) {
            out.push(start..i);
            start = i;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_split_where_the_key_changes() {
        let keys = [1, 1, 2, 1, 1, 1];
        assert_eq!(runs(keys.len(), |i, j| keys[i] == keys[j]), [0..2, 2..3, 3..6]);
        assert!(runs(0, |_, _| true).is_empty());
    }

    #[test]
    fn numbers_are_written_shortest_and_read_back_bit_exact() {
        let mut out = Out::new(Vec::new());
        for x in [0.1, 1e-300, 5e-324, -0.0, 1.7976931348623157e308, 2.0, 1e16, 1e-7] {
            out.float(x);
            out.space();
        }
        out.int(i64::MIN);
        out.space();
        out.uint(u64::MAX);
        out.space();
        out.uint(0);
        let text = String::from_utf8(out.buf).unwrap();
        assert_eq!(
            text,
            "0.1 1e-300 5e-324 -0.0 1.7976931348623157e308 2.0 1e16 1e-7 -9223372036854775808 18446744073709551615 0"
        );
        for token in text.split(' ').take(8) {
            let x: f64 = token.parse().unwrap();
            assert_eq!(ryu::Buffer::new().format(x), token);
        }
    }
}
