//! Reading MSH 4.1, ASCII line by line (binary files go to [`crate::read_binary`]).
//!
//! Every record of the ASCII format sits on its own line in what gmsh writes, so the reader
//! works on lines: a line holds exactly one record, and an error names the line and what it
//! should hold. Counts read from the file never size an allocation beyond what the rest of the
//! input could hold.
//!
//! A section whose records are not wanted (a data block that the [`DataFilter`] leaves out;
//! `$Nodes` and `$Elements` for [`data_index`]) is stepped over by [`skip_records`], which
//! looks for the first `$` and counts the lines it passes without splitting them.
//!
//! The text parts of a binary file (`$PhysicalNames`, the tags of `$NodeData`, the `$End`
//! lines) are read by the same functions, generic over [`TextLines`], so that both formats
//! check them alike; only the position in an error differs ([`At`]).

use std::io::Read;
use std::str::{FromStr, SplitAsciiWhitespace};

use crate::model::nodes_per_element;
use crate::{DataBlock, DataInfo, DataSection, Element, Entity, Mesh, MshError, Node, PhysicalName};

/// Which `$NodeData` / `$ElementData` blocks a read keeps, by field name (the block's first
/// string tag). The others are stepped over without parsing their values; see
/// [`read_bytes_with`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum DataFilter<'a> {
    /// Every block (what [`read_bytes`] does).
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

/// How to read a file: [`read_bytes_with`], [`read_from_with`], [`read_with`].
/// `ReadOptions::default()` reads everything, as [`read_bytes`] does.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadOptions<'a> {
    /// Which data blocks to keep.
    pub data: DataFilter<'a>,
}

/// Reads a whole MSH 4.1 file, ASCII or binary, from a reader (e.g. a `File`); see
/// [`read_bytes`].
pub fn read_from<R: Read>(reader: R) -> Result<Mesh, MshError> {
    read_from_with(reader, &ReadOptions::default())
}

/// Reads a whole MSH 4.1 file from a reader, keeping the data blocks that `options` asks for;
/// see [`read_bytes_with`].
pub fn read_from_with<R: Read>(mut reader: R, options: &ReadOptions) -> Result<Mesh, MshError> {
    let mut bytes = Vec::new();
    reader.read_to_end(&mut bytes)?;
    read_bytes_with(&bytes, options)
}

/// Parses an MSH 4.1 file held in memory, ASCII (`4.1 0 8`) or binary (`4.1 1 8`), as
/// `$MeshFormat` says.
///
/// An ASCII file must be UTF-8 ([`MshError::Io`] otherwise); a binary file holds bytes that
/// are not text, and only its text lines (section headers, physical names, data tags) must be
/// UTF-8. See the crate documentation for the sections read and skipped.
pub fn read_bytes(bytes: &[u8]) -> Result<Mesh, MshError> {
    read_bytes_with(bytes, &ReadOptions::default())
}

/// Parses an MSH 4.1 file held in memory as [`read_bytes`] does, but keeps only the data
/// blocks whose field passes `options.data`, in file order; the mesh is read whole.
///
/// A block left out is stepped over without parsing its values: its tags (name, time, step,
/// components, count) are read and checked as always; then, in ASCII, the reader goes to the
/// first `$` after them, which must start the block's `$End` line; in binary, it checks that
/// the `count * (4 + 8 * components)` bytes of the entries are there and jumps over them to
/// the `$End` line. So a left-out block that is cut short, or not closed, is an error naming
/// its section, as when it is read, but the entries themselves (their tags, their values,
/// their number of values in ASCII) are not checked.
///
/// ```
/// # let mut mesh = msh::Mesh::default();
/// # for (name, step) in [("displacement", 0), ("stress", 0), ("displacement", 1), ("stress", 1)] {
/// #     mesh.node_data.push(msh::DataBlock::new(name, step as f64, step, 1));
/// # }
/// # let mut bytes = Vec::new();
/// # msh::write(&mesh, &mut bytes).unwrap();
/// let options = msh::ReadOptions { data: msh::DataFilter::Only(&["displacement", "state"]) };
/// let mesh = msh::read_bytes_with(&bytes, &options)?;
/// assert!(mesh.node_data.iter().all(|b| b.name == "displacement"));
/// assert_eq!(mesh.node_data.len(), 2);
/// # Ok::<(), msh::MshError>(())
/// ```
pub fn read_bytes_with(bytes: &[u8], options: &ReadOptions) -> Result<Mesh, MshError> {
    Ok(parse(bytes, None, Plan { mesh: true, data: options.data })?.mesh)
}

/// Parses an MSH 4.1 file held as text: ASCII, or binary when it happens to be valid UTF-8 (as
/// [`read_bytes`] does).
///
/// The file must start with `$MeshFormat` saying `4.1 0 8` (or `4.1 1 8`); see the crate
/// documentation for the sections read and skipped.
pub fn read(text: &str) -> Result<Mesh, MshError> {
    read_with(text, &ReadOptions::default())
}

/// Parses an MSH 4.1 file held as text, keeping the data blocks that `options` asks for; see
/// [`read_bytes_with`].
pub fn read_with(text: &str, options: &ReadOptions) -> Result<Mesh, MshError> {
    Ok(parse(text.as_bytes(), Some(text), Plan { mesh: true, data: options.data })?.mesh)
}

/// Lists the `$NodeData` / `$ElementData` blocks of an MSH 4.1 file held in memory (ASCII or
/// binary), in file order, from their tags alone: name, section, time, step, components and
/// number of entries.
///
/// Nothing is decoded but section headers, `$PhysicalNames`, `$Entities` and the tags of the
/// data blocks; `$Nodes`, `$Elements` and the entries of the data blocks are stepped over as
/// [`read_bytes_with`] steps over a block it leaves out (in binary, the node and element block
/// headers are read to learn how many bytes to step over). The cost is a scan of the file,
/// not a parse, and a file that [`read_bytes`] reads always gives its index; a file whose
/// nodes or elements are malformed (but whose sections are all there and closed) may give
/// one too.
///
/// ```
/// # let mut mesh = msh::Mesh::default();
/// # let mut block = msh::DataBlock::new("stress", 0.5, 1, 9);
/// # block.push(1, &[0.0; 9]);
/// # mesh.element_data.push(block);
/// # let mut bytes = Vec::new();
/// # msh::write_with(&mesh, &mut bytes, msh::Format::Binary).unwrap();
/// let index = msh::data_index(&bytes)?;
/// let stress = &index[0];
/// assert_eq!((stress.name.as_str(), stress.section), ("stress", msh::DataSection::Element));
/// assert_eq!((stress.time, stress.step, stress.components, stress.len), (0.5, 1, 9, 1));
/// # Ok::<(), msh::MshError>(())
/// ```
pub fn data_index(bytes: &[u8]) -> Result<Vec<DataInfo>, MshError> {
    Ok(parse(bytes, None, Plan { mesh: false, data: DataFilter::None })?.index)
}

/// What a parse decodes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plan<'a> {
    /// Whether `$Nodes` and `$Elements` are decoded (otherwise stepped over).
    pub(crate) mesh: bool,
    /// Which data blocks are decoded and kept.
    pub(crate) data: DataFilter<'a>,
}

/// What a parse found: the mesh, and the tags of every data block, kept or not.
#[derive(Debug, Default)]
pub(crate) struct Parsed {
    pub(crate) mesh: Mesh,
    pub(crate) index: Vec<DataInfo>,
}

impl Parsed {
    /// Records a data block, and keeps it when it was decoded.
    pub(crate) fn add(&mut self, info: DataInfo, block: Option<DataBlock>) {
        if let Some(block) = block {
            match info.section {
                DataSection::Node => self.mesh.node_data.push(block),
                DataSection::Element => self.mesh.element_data.push(block),
            }
        }
        self.index.push(info);
    }
}

/// Parses a file held in memory; `text` is `bytes` when the caller already holds it as text.
fn parse(bytes: &[u8], text: Option<&str>, plan: Plan) -> Result<Parsed, MshError> {
    let header = header(bytes)?;
    if header.binary {
        return crate::read_binary::read(bytes, header.end, header.size, plan);
    }
    let text = match text {
        Some(text) => text,
        None => std::str::from_utf8(bytes).map_err(|e| {
            let at = e.valid_up_to();
            let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
            MshError::Io(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("line {line} is not UTF-8 text (byte {at}), which an ASCII MSH file must be"),
            ))
        })?,
    };
    read_ascii(text, &header, plan)
}

/// What the first two lines of a file (`$MeshFormat` and its format line) say.
struct Header {
    binary: bool,
    /// The data size (`sizeof(size_t)` of the writer): the width of counts and tags in a
    /// binary file.
    size: usize,
    /// Byte offset just after the format line's `\n`.
    end: usize,
    /// 1-based number of the format line.
    line: usize,
}

/// Reads `$MeshFormat` and the format line at the start of `bytes`, reporting by line: the
/// header is text in both formats.
fn header(bytes: &[u8]) -> Result<Header, MshError> {
    let mut pos = 0;
    let mut line = 0;
    let mut text = |what: &str| -> Result<&str, MshError> {
        match next_line(bytes, &mut pos, &mut line) {
            None => Err(MshError::UnexpectedEof { section: "$MeshFormat".into(), line: line + 1 }),
            Some((_, l)) => std::str::from_utf8(l).map_err(|_| {
                MshError::Io(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("line {line} is not UTF-8 text: expected {what}"),
                ))
            }),
        }
    };
    let first = text("$MeshFormat")?;
    if first != "$MeshFormat" {
        return Err(syntax(At::Line(line), "$MeshFormat first", quote(first)));
    }
    let format = text("the format line of $MeshFormat")?;
    let (binary, size) = parse_format(format, At::Line(line))?;
    if binary && size != 8 && size != 4 {
        return Err(MshError::Unsupported {
            line,
            what: format!("binary MSH with data size {size} is not supported: sizeof(size_t) must be 8 (or 4)"),
        });
    }
    Ok(Header { binary, size, end: pos, line })
}

/// The next non-blank line of `data` from `*pos`, without surrounding whitespace, and the
/// offset where it starts; `*pos` moves past its `\n` and `*line` counts the lines passed.
pub(crate) fn next_line<'a>(data: &'a [u8], pos: &mut usize, line: &mut usize) -> Option<(usize, &'a [u8])> {
    while *pos < data.len() {
        let rest = &data[*pos..];
        let (text, advance) = match rest.iter().position(|&b| b == b'\n') {
            Some(i) => (&rest[..i], i + 1),
            None => (rest, rest.len()),
        };
        let start = *pos;
        *pos += advance;
        *line += 1;
        let lead = text.iter().take_while(|b| b.is_ascii_whitespace()).count();
        let trimmed = text[lead..].trim_ascii_end();
        if !trimmed.is_empty() {
            return Some((start + lead, trimmed));
        }
    }
    None
}

fn read_ascii(text: &str, header: &Header, plan: Plan) -> Result<Parsed, MshError> {
    let mut lines = Lines { rest: &text[header.end..], line: header.line };
    let mut out = Parsed::default();
    expect_end(&mut lines, "$MeshFormat")?;
    while let Some(header) = lines.next() {
        match header {
            "$MeshFormat" => read_format(&mut lines)?,
            "$PhysicalNames" => read_physical_names(&mut lines, &mut out.mesh.physical_names)?,
            "$Entities" => read_entities(&mut lines, &mut out.mesh.entities)?,
            "$Nodes" | "$Elements" if !plan.mesh => skip_records(&mut lines, header)?,
            "$Nodes" => read_nodes(&mut lines, &mut out.mesh.nodes)?,
            "$Elements" => read_elements(&mut lines, &mut out.mesh.elements)?,
            "$NodeData" => {
                let (info, block) = read_data(&mut lines, DataSection::Node, plan.data)?;
                out.add(info, block);
            }
            "$ElementData" => {
                let (info, block) = read_data(&mut lines, DataSection::Element, plan.data)?;
                out.add(info, block);
            }
            _ if header.starts_with('$') && !header.starts_with("$End") => skip_section(&mut lines, header)?,
            _ => {
                return Err(syntax(lines.line, "a section header such as $Nodes", quote(header)));
            }
        }
    }
    Ok(out)
}

/// Where a problem is: a line of an ASCII file, or a byte of a section of a binary one.
#[derive(Debug, Clone, Copy)]
pub(crate) enum At {
    /// 1-based line number.
    Line(usize),
    /// 0-based byte offset, in `section`.
    Byte { section: &'static str, offset: usize },
}

impl From<usize> for At {
    fn from(line: usize) -> Self {
        At::Line(line)
    }
}

/// The text lines of a file, as the functions that read text records see them: the lines of an
/// ASCII file, or the text lines between the binary parts of a binary one.
pub(crate) trait TextLines<'a> {
    /// The next non-blank line, without surrounding whitespace, which `section` requires.
    fn expect(&mut self, section: &str) -> Result<&'a str, MshError>;
    /// Where the line last returned is.
    fn at(&self) -> At;
}

impl<'a> TextLines<'a> for Lines<'a> {
    fn expect(&mut self, section: &str) -> Result<&'a str, MshError> {
        Lines::expect(self, section)
    }
    fn at(&self) -> At {
        At::Line(self.line)
    }
}

/// The lines of the input, blank ones left out.
struct Lines<'a> {
    rest: &'a str,
    /// 1-based number of the line last returned (0 before the first).
    line: usize,
}

impl<'a> Lines<'a> {
    /// The next non-blank line, without surrounding whitespace.
    fn next(&mut self) -> Option<&'a str> {
        while !self.rest.is_empty() {
            let (line, rest) = match self.rest.find('\n') {
                Some(i) => (&self.rest[..i], &self.rest[i + 1..]),
                None => (self.rest, ""),
            };
            self.rest = rest;
            self.line += 1;
            let line = line.trim_ascii();
            if !line.is_empty() {
                return Some(line);
            }
        }
        None
    }

    /// The next non-blank line, which `section` requires.
    fn expect(&mut self, section: &str) -> Result<&'a str, MshError> {
        self.next().ok_or_else(|| MshError::UnexpectedEof { section: section.to_owned(), line: self.line + 1 })
    }

    /// Bytes of input not read yet: a bound on how many records can follow.
    fn bytes_left(&self) -> usize {
        self.rest.len()
    }
}

pub(crate) fn syntax(at: impl Into<At>, expected: impl Into<String>, found: impl Into<String>) -> MshError {
    let (expected, found) = (expected.into(), found.into());
    match at.into() {
        At::Line(line) => MshError::Syntax { line, expected, found },
        At::Byte { section, offset } => MshError::BinarySyntax { section: section.into(), offset, expected, found },
    }
}

/// A token or line as an error message shows it: quoted, and cut if long.
pub(crate) fn quote(text: &str) -> String {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((cut, _)) => format!("'{}...'", &text[..cut]),
        None => format!("'{text}'"),
    }
}

/// `expected N {what}, found {found}`.
fn count_error(at: impl Into<At>, expected: usize, what: &str, found: usize) -> MshError {
    syntax(at, format!("{expected} {what}"), found.to_string())
}

/// Parses one token.
fn num<T: FromStr>(token: &str, at: impl Into<At>, what: &str) -> Result<T, MshError> {
    token.parse().map_err(|_| syntax(at, what, quote(token)))
}

/// Parses a node or element tag: an integer >= 1.
fn parse_tag(token: &str, line: usize, what: &str) -> Result<usize, MshError> {
    match token.parse::<usize>() {
        Ok(t) if t >= 1 => Ok(t),
        _ => Err(syntax(line, format!("{what} (an integer >= 1)"), quote(token))),
    }
}

/// Parses an entity dimension: 0 to 3.
fn dim(token: &str, at: impl Into<At>) -> Result<i32, MshError> {
    match token.parse::<i32>() {
        Ok(d) if (0..=3).contains(&d) => Ok(d),
        _ => Err(syntax(at, "an entity dimension (0 to 3)", quote(token))),
    }
}

/// Parses a line that holds a single number.
fn one<T: FromStr>(text: &str, at: impl Into<At>, what: &str) -> Result<T, MshError> {
    let at = at.into();
    if text.contains(|c: char| c.is_ascii_whitespace()) {
        return Err(syntax(at, format!("{what} alone on the line"), quote(text)));
    }
    num(text, at, what)
}

/// Splits a line into exactly `N` tokens.
fn exactly<'a, const N: usize>(text: &'a str, at: impl Into<At>, what: &str) -> Result<[&'a str; N], MshError> {
    let at = at.into();
    let mut tokens = text.split_ascii_whitespace();
    let mut out = [""; N];
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = tokens.next().ok_or_else(|| count_error(at, N, what, i))?;
    }
    match tokens.count() {
        0 => Ok(out),
        extra => Err(count_error(at, N, what, N + extra)),
    }
}

/// The tokens of a record of variable length, parsed one after the other.
struct Fields<'a> {
    tokens: SplitAsciiWhitespace<'a>,
    line: usize,
}

impl<'a> Fields<'a> {
    fn new(text: &'a str, line: usize) -> Self {
        Fields { tokens: text.split_ascii_whitespace(), line }
    }

    fn next<T: FromStr>(&mut self, what: &str) -> Result<T, MshError> {
        match self.tokens.next() {
            Some(token) => num(token, self.line, what),
            None => Err(syntax(self.line, what, "the end of the line")),
        }
    }

    /// Checks that nothing follows the record.
    fn end(mut self, record: &str) -> Result<(), MshError> {
        match self.tokens.next() {
            Some(token) => Err(syntax(self.line, format!("the end of the line after {record}"), quote(token))),
            None => Ok(()),
        }
    }
}

/// The text between the quotes of `"name"`, or the whole text when it is not quoted.
fn unquote(text: &str) -> &str {
    match text.strip_prefix('"').and_then(|t| t.strip_suffix('"')) {
        Some(inner) => inner,
        None => text,
    }
}

/// The first token of `text` and the rest, both without surrounding whitespace.
fn split_first(text: &str) -> (&str, &str) {
    let text = text.trim_ascii();
    match text.find(|c: char| c.is_ascii_whitespace()) {
        Some(i) => (&text[..i], text[i..].trim_ascii()),
        None => (text, ""),
    }
}

/// Reads the `$End...` line of `section` (given as `$Name`).
pub(crate) fn expect_end<'a>(lines: &mut impl TextLines<'a>, section: &str) -> Result<(), MshError> {
    let text = lines.expect(section)?;
    if text.strip_prefix("$End") == section.strip_prefix('$') {
        Ok(())
    } else {
        Err(syntax(lines.at(), format!("$End{}", &section[1..]), quote(text)))
    }
}

fn skip_section(lines: &mut Lines, header: &str) -> Result<(), MshError> {
    let name = &header[1..];
    loop {
        if lines.expect(header)?.strip_prefix("$End") == Some(name) {
            return Ok(());
        }
    }
}

/// Steps over the records of `section` (given as `$Name`) up to its `$End` line without
/// parsing them, still counting lines. The records of the sections stepped over (`$Nodes`,
/// `$Elements`, the entries of a data block) hold no `$`, so the first `$` must start that
/// line: a section that is not closed is an error at the next section's header, or at the end
/// of the file, rather than swallowing what follows up to some later `$End` line.
fn skip_records(lines: &mut Lines, section: &str) -> Result<(), MshError> {
    let rest = lines.rest;
    // Up to the start of the line of the first `$`, or the whole rest.
    let skipped = match rest.find('$') {
        Some(i) => rest[..i].rfind('\n').map_or(0, |j| j + 1),
        None => rest.len(),
    };
    let (skipped, after) = rest.split_at(skipped);
    // Every line ends with `\n` but maybe the last one of the file, which counts too.
    let newlines = skipped.bytes().filter(|&b| b == b'\n').count();
    lines.line += newlines + usize::from(!skipped.is_empty() && !skipped.ends_with('\n'));
    lines.rest = after;
    expect_end(lines, section)
}

/// A `$MeshFormat` after the first one: it must say ASCII too.
fn read_format(lines: &mut Lines) -> Result<(), MshError> {
    const S: &str = "$MeshFormat";
    let text = lines.expect(S)?;
    if parse_format(text, At::Line(lines.line))?.0 {
        return Err(syntax(lines.line, "file type 0 (ASCII), as the first $MeshFormat says", "'1' (binary)"));
    }
    expect_end(lines, S)
}

/// Parses the line `version file-type data-size` of `$MeshFormat`: whether the file is binary,
/// and its data size.
pub(crate) fn parse_format(text: &str, at: At) -> Result<(bool, usize), MshError> {
    let [version, file_type, data_size] =
        exactly::<3>(text, at, "numbers in $MeshFormat (version file-type data-size)")?;
    let v: f64 = num(version, at, "an MSH version number")?;
    if v != 4.1 {
        let what = format!("MSH version {version} is not supported: this reader reads MSH 4.1 (gmsh -format msh41)");
        return Err(match at {
            At::Line(line) => MshError::Unsupported { line, what },
            At::Byte { .. } => syntax(at, "MSH version 4.1", what),
        });
    }
    let binary = match file_type {
        "0" => false,
        "1" => true,
        _ => return Err(syntax(at, "file type 0 (ASCII) or 1 (binary)", quote(file_type))),
    };
    let size: usize = num(data_size, at, "a data size")?;
    Ok((binary, size))
}

pub(crate) fn read_physical_names<'a>(
    lines: &mut impl TextLines<'a>,
    names: &mut Vec<PhysicalName>,
) -> Result<(), MshError> {
    const S: &str = "$PhysicalNames";
    let count: usize = one(lines.expect(S)?, lines.at(), "the number of physical names")?;
    for _ in 0..count {
        let text = lines.expect(S)?;
        let line = lines.at();
        // `dim tag "name"`, where the name may hold spaces.
        let (dim_token, rest) = split_first(text);
        let (tag_token, name) = split_first(rest);
        let dim = dim(dim_token, line)?;
        let tag: i32 = num(tag_token, line, "a physical tag")?;
        let name = match name.strip_prefix('"').and_then(|t| t.strip_suffix('"')) {
            Some(inner) => inner,
            None => {
                return Err(syntax(line, "a physical name in double quotes", quote(name)));
            }
        };
        names.push(PhysicalName { dim, tag, name: name.to_owned() });
    }
    expect_end(lines, S)
}

fn read_entities(lines: &mut Lines, entities: &mut Vec<Entity>) -> Result<(), MshError> {
    const S: &str = "$Entities";
    let text = lines.expect(S)?;
    let line = lines.line;
    let counts =
        exactly::<4>(text, line, "numbers in the $Entities header (numPoints numCurves numSurfaces numVolumes)")?;
    for (dim, count) in counts.into_iter().enumerate() {
        let count: usize = num(count, line, "a number of entities")?;
        let (what, coords) = match dim {
            0 => ("a point", 3),
            1 => ("a curve", 6),
            2 => ("a surface", 6),
            _ => ("a volume", 6),
        };
        for _ in 0..count {
            let mut f = Fields::new(lines.expect(S)?, lines.line);
            let tag: i32 = f.next("an entity tag")?;
            for _ in 0..coords {
                let _: f64 = f.next(if dim == 0 { "a point coordinate" } else { "a bounding box coordinate" })?;
            }
            let n: usize = f.next("the number of physical tags")?;
            let mut physical_tags = Vec::new();
            for _ in 0..n {
                physical_tags.push(f.next("a physical tag")?);
            }
            if dim > 0 {
                let n: usize = f.next("the number of bounding entities")?;
                for _ in 0..n {
                    let _: i32 = f.next("a bounding entity tag")?;
                }
            }
            f.end(what)?;
            entities.push(Entity { dim: dim as i32, tag, physical_tags });
        }
    }
    expect_end(lines, S)
}

fn read_nodes(lines: &mut Lines, nodes: &mut Vec<Node>) -> Result<(), MshError> {
    const S: &str = "$Nodes";
    let text = lines.expect(S)?;
    let header_line = lines.line;
    let [blocks, total, min, max] = exactly::<4>(
        text,
        header_line,
        "numbers in the $Nodes header (numEntityBlocks numNodes minNodeTag maxNodeTag)",
    )?;
    let blocks: usize = num(blocks, header_line, "a number of entity blocks")?;
    let total: usize = num(total, header_line, "a number of nodes")?;
    let _: usize = num(min, header_line, "a minimum node tag")?;
    let _: usize = num(max, header_line, "a maximum node tag")?;
    // A node takes at least 8 bytes: "t\nx y z\n".
    nodes.reserve(total.min(lines.bytes_left() / 8));
    let mut read = 0usize;
    for _ in 0..blocks {
        let text = lines.expect(S)?;
        let line = lines.line;
        let [d, t, p, n] = exactly::<4>(
            text,
            line,
            "numbers in a node block header (entityDim entityTag parametric numNodesInBlock)",
        )?;
        let entity_dim = dim(d, line)?;
        let entity_tag: i32 = num(t, line, "an entity tag")?;
        let parametric = match p {
            "0" => false,
            "1" => true,
            _ => return Err(syntax(line, "parametric 0 or 1", quote(p))),
        };
        let count: usize = num(n, line, "a number of nodes in the block")?;
        let start = nodes.len();
        for _ in 0..count {
            let tag = parse_tag(lines.expect(S)?, lines.line, "a node tag alone on the line")?;
            nodes.push(Node { tag, entity_dim, entity_tag, xyz: [0.0; 3] });
        }
        // Parametric nodes add u (curves), u v (surfaces) or u v w (volumes); they are dropped.
        let extra = if parametric { entity_dim as usize } else { 0 };
        for node in &mut nodes[start..] {
            node.xyz = coordinates(lines.expect(S)?, lines.line, extra)?;
        }
        read += count;
    }
    if read != total {
        return Err(syntax(
            header_line,
            format!("{total} nodes in the blocks, as the $Nodes header says"),
            read.to_string(),
        ));
    }
    expect_end(lines, S)
}

/// Parses `x y z` followed by `extra` parametric coordinates.
fn coordinates(text: &str, line: usize, extra: usize) -> Result<[f64; 3], MshError> {
    let want = 3 + extra;
    let what = if extra == 0 { "node coordinates" } else { "node coordinates (x y z and parametric)" };
    let mut tokens = text.split_ascii_whitespace();
    let mut xyz = [0.0; 3];
    for k in 0..want {
        let token = tokens.next().ok_or_else(|| count_error(line, want, what, k))?;
        let v: f64 = num(token, line, "a node coordinate (a number)")?;
        if let Some(x) = xyz.get_mut(k) {
            *x = v;
        }
    }
    match tokens.count() {
        0 => Ok(xyz),
        more => Err(count_error(line, want, what, want + more)),
    }
}

fn read_elements(lines: &mut Lines, elements: &mut Vec<Element>) -> Result<(), MshError> {
    const S: &str = "$Elements";
    let text = lines.expect(S)?;
    let header_line = lines.line;
    let [blocks, total, min, max] = exactly::<4>(
        text,
        header_line,
        "numbers in the $Elements header (numEntityBlocks numElements minElementTag maxElementTag)",
    )?;
    let blocks: usize = num(blocks, header_line, "a number of entity blocks")?;
    let total: usize = num(total, header_line, "a number of elements")?;
    let _: usize = num(min, header_line, "a minimum element tag")?;
    let _: usize = num(max, header_line, "a maximum element tag")?;
    // An element takes at least 4 bytes: "t n\n".
    elements.reserve(total.min(lines.bytes_left() / 4));
    let mut read = 0usize;
    for _ in 0..blocks {
        let text = lines.expect(S)?;
        let line = lines.line;
        let [d, t, ty, n] = exactly::<4>(
            text,
            line,
            "numbers in an element block header (entityDim entityTag elementType numElementsInBlock)",
        )?;
        let entity_dim = dim(d, line)?;
        let entity_tag: i32 = num(t, line, "an entity tag")?;
        let element_type: i32 = num(ty, line, "an element type")?;
        let count: usize = num(n, line, "a number of elements in the block")?;
        let per_element = nodes_per_element(element_type);
        for _ in 0..count {
            let text = lines.expect(S)?;
            let line = lines.line;
            let mut tokens = text.split_ascii_whitespace();
            // A line from `Lines` is never blank, so it has a first token.
            let tag = parse_tag(tokens.next().unwrap_or(""), line, "an element tag")?;
            let mut nodes = Vec::with_capacity(per_element.unwrap_or(4));
            for token in tokens {
                nodes.push(parse_tag(token, line, "a node tag")?);
            }
            match per_element {
                Some(n) if n != nodes.len() => {
                    let what = format!("node tags after the tag of an element of type {element_type}");
                    return Err(count_error(line, n, &what, nodes.len()));
                }
                None if nodes.is_empty() => {
                    return Err(syntax(line, "node tags after the element tag", "none"));
                }
                _ => {}
            }
            elements.push(Element { tag, element_type, entity_dim, entity_tag, nodes });
        }
        read += count;
    }
    if read != total {
        return Err(syntax(
            header_line,
            format!("{total} elements in the blocks, as the $Elements header says"),
            read.to_string(),
        ));
    }
    expect_end(lines, S)
}

/// The tags of a `$NodeData` / `$ElementData` block, before its entries.
#[derive(Clone, Copy)]
pub(crate) struct DataHeader<'a> {
    pub(crate) name: &'a str,
    pub(crate) time: f64,
    pub(crate) step: i64,
    pub(crate) components: usize,
    pub(crate) count: usize,
}

/// The section header of `section`, e.g. `$NodeData`.
pub(crate) fn data_header_name(section: DataSection) -> &'static str {
    match section {
        DataSection::Node => "$NodeData",
        DataSection::Element => "$ElementData",
    }
}

/// Reads the string, real and integer tags of a data block (text in both formats).
pub(crate) fn read_data_header<'a>(lines: &mut impl TextLines<'a>, s: &str) -> Result<DataHeader<'a>, MshError> {
    let strings: usize = one(lines.expect(s)?, lines.at(), "the number of string tags")?;
    let mut name = "";
    for i in 0..strings {
        let text = lines.expect(s)?;
        if i == 0 {
            name = unquote(text);
        }
    }
    let reals: usize = one(lines.expect(s)?, lines.at(), "the number of real tags")?;
    let mut time = 0.0;
    for i in 0..reals {
        let v: f64 = one(lines.expect(s)?, lines.at(), "a real tag (a number)")?;
        if i == 0 {
            time = v;
        }
    }
    let integers: usize = one(lines.expect(s)?, lines.at(), "the number of integer tags")?;
    if integers < 3 {
        return Err(syntax(
            lines.at(),
            "at least 3 integer tags (time step, number of components, number of entries)",
            integers.to_string(),
        ));
    }
    let step: i64 = one(lines.expect(s)?, lines.at(), "a time step index (an integer)")?;
    let components = match one::<usize>(lines.expect(s)?, lines.at(), "a number of components (an integer >= 1)")? {
        0 => {
            return Err(syntax(lines.at(), "a number of components (an integer >= 1)", "'0'"));
        }
        c => c,
    };
    let count: usize = one(lines.expect(s)?, lines.at(), "a number of entries")?;
    for _ in 3..integers {
        // The partition index, or tags this reader does not use.
        let _: i64 = one(lines.expect(s)?, lines.at(), "an integer tag")?;
    }
    Ok(DataHeader { name, time, step, components, count })
}

impl DataHeader<'_> {
    /// The tags as [`data_index`] lists them.
    pub(crate) fn info(&self, section: DataSection) -> DataInfo {
        let DataHeader { name, time, step, components, count } = *self;
        DataInfo { section, name: name.to_owned(), time, step, components, len: count }
    }
}

/// Reads a data block: its tags, then its entries when `filter` keeps its field (the block is
/// returned), or up to its `$End` line without parsing them.
fn read_data(
    lines: &mut Lines,
    section: DataSection,
    filter: DataFilter,
) -> Result<(DataInfo, Option<DataBlock>), MshError> {
    let s = data_header_name(section);
    let header = read_data_header(lines, s)?;
    let info = header.info(section);
    if !filter.keeps(header.name) {
        skip_records(lines, s)?;
        return Ok((info, None));
    }
    let DataHeader { name, time, step, components, count } = header;
    let mut block = DataBlock::new(name, time, step, components);
    // An entry takes at least 2 bytes per value and 2 for the tag.
    let left = lines.bytes_left();
    block.tags.reserve(count.min(left / 4));
    block.values.reserve(count.saturating_mul(components).min(left / 2));
    let what_tag = match section {
        DataSection::Node => "a node tag",
        DataSection::Element => "an element tag",
    };
    for _ in 0..count {
        let text = lines.expect(s)?;
        let line = lines.line;
        let mut tokens = text.split_ascii_whitespace();
        block.tags.push(parse_tag(tokens.next().unwrap_or(""), line, what_tag)?);
        let mut found = 0;
        for token in tokens.by_ref().take(components) {
            block.values.push(num(token, line, "a data value (a number)")?);
            found += 1;
        }
        let found = found + tokens.count();
        if found != components {
            return Err(count_error(line, components, "values after the tag", found));
        }
    }
    expect_end(lines, s)?;
    Ok((info, Some(block)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quote_cuts_long_text_on_a_char_boundary() {
        assert_eq!(quote("abc"), "'abc'");
        let long = "é".repeat(100);
        assert_eq!(quote(&long), format!("'{}...'", "é".repeat(60)));
    }

    #[test]
    fn exactly_counts_tokens() {
        assert_eq!(exactly::<2>(" a  b ", 3, "x").unwrap(), ["a", "b"]);
        assert_eq!(exactly::<2>("a", 3, "x").unwrap_err().to_string(), "line 3: expected 2 x, found 1");
        assert_eq!(exactly::<2>("a b c d", 3, "x").unwrap_err().to_string(), "line 3: expected 2 x, found 4");
    }

    #[test]
    fn lines_skip_blanks_and_count_them() {
        let mut lines = Lines { rest: "a\n\n  \r\nb\r\nc", line: 0 };
        assert_eq!((lines.next(), lines.line), (Some("a"), 1));
        assert_eq!((lines.next(), lines.line), (Some("b"), 4));
        assert_eq!((lines.next(), lines.line), (Some("c"), 5));
        assert_eq!(lines.next(), None);
    }
}
