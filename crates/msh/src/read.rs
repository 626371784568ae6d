//! Reading MSH 4.1 ASCII, line by line.
//!
//! Every record of the format sits on its own line in what gmsh writes, so the reader works on
//! lines: a line holds exactly one record, and an error names the line and what it should
//! hold. Counts read from the file never size an allocation beyond what the rest of the input
//! could hold.

use std::io::Read;
use std::str::{FromStr, SplitAsciiWhitespace};

use crate::model::nodes_per_element;
use crate::{DataBlock, DataSection, Element, Entity, Mesh, MshError, Node, PhysicalName};

/// Reads a whole MSH 4.1 ASCII file from a reader (e.g. a `File`); see [`read()`].
pub fn read_from<R: Read>(mut reader: R) -> Result<Mesh, MshError> {
    let mut text = String::new();
    reader.read_to_string(&mut text)?;
    read(&text)
}

/// Parses the text of an MSH 4.1 ASCII file.
///
/// The file must start with `$MeshFormat` saying `4.1 0 8`; see the crate documentation for
/// the sections read and skipped.
pub fn read(text: &str) -> Result<Mesh, MshError> {
    let mut lines = Lines { rest: text, line: 0 };
    let mut mesh = Mesh::default();
    match lines.next() {
        Some("$MeshFormat") => read_format(&mut lines)?,
        Some(other) => return Err(syntax(lines.line, "$MeshFormat first", quote(other))),
        None => {
            return Err(MshError::UnexpectedEof { section: "$MeshFormat".into(), line: lines.line + 1 });
        }
    }
    while let Some(header) = lines.next() {
        match header {
            "$MeshFormat" => read_format(&mut lines)?,
            "$PhysicalNames" => read_physical_names(&mut lines, &mut mesh.physical_names)?,
            "$Entities" => read_entities(&mut lines, &mut mesh.entities)?,
            "$Nodes" => read_nodes(&mut lines, &mut mesh.nodes)?,
            "$Elements" => read_elements(&mut lines, &mut mesh.elements)?,
            "$NodeData" => mesh.node_data.push(read_data(&mut lines, DataSection::Node)?),
            "$ElementData" => mesh.element_data.push(read_data(&mut lines, DataSection::Element)?),
            _ if header.starts_with('$') && !header.starts_with("$End") => skip_section(&mut lines, header)?,
            _ => {
                return Err(syntax(lines.line, "a section header such as $Nodes", quote(header)));
            }
        }
    }
    Ok(mesh)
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

fn syntax(line: usize, expected: impl Into<String>, found: impl Into<String>) -> MshError {
    MshError::Syntax { line, expected: expected.into(), found: found.into() }
}

/// A token or line as an error message shows it: quoted, and cut if long.
fn quote(text: &str) -> String {
    const MAX: usize = 60;
    match text.char_indices().nth(MAX) {
        Some((cut, _)) => format!("'{}...'", &text[..cut]),
        None => format!("'{text}'"),
    }
}

/// `expected N {what}, found {found}`.
fn count_error(line: usize, expected: usize, what: &str, found: usize) -> MshError {
    syntax(line, format!("{expected} {what}"), found.to_string())
}

/// Parses one token.
fn num<T: FromStr>(token: &str, line: usize, what: &str) -> Result<T, MshError> {
    token.parse().map_err(|_| syntax(line, what, quote(token)))
}

/// Parses a node or element tag: an integer >= 1.
fn parse_tag(token: &str, line: usize, what: &str) -> Result<usize, MshError> {
    match token.parse::<usize>() {
        Ok(t) if t >= 1 => Ok(t),
        _ => Err(syntax(line, format!("{what} (an integer >= 1)"), quote(token))),
    }
}

/// Parses an entity dimension: 0 to 3.
fn dim(token: &str, line: usize) -> Result<i32, MshError> {
    match token.parse::<i32>() {
        Ok(d) if (0..=3).contains(&d) => Ok(d),
        _ => Err(syntax(line, "an entity dimension (0 to 3)", quote(token))),
    }
}

/// Parses a line that holds a single number.
fn one<T: FromStr>(text: &str, line: usize, what: &str) -> Result<T, MshError> {
    if text.contains(|c: char| c.is_ascii_whitespace()) {
        return Err(syntax(line, format!("{what} alone on the line"), quote(text)));
    }
    num(text, line, what)
}

/// Splits a line into exactly `N` tokens.
fn exactly<'a, const N: usize>(text: &'a str, line: usize, what: &str) -> Result<[&'a str; N], MshError> {
    let mut tokens = text.split_ascii_whitespace();
    let mut out = [""; N];
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = tokens.next().ok_or_else(|| count_error(line, N, what, i))?;
    }
    match tokens.count() {
        0 => Ok(out),
        extra => Err(count_error(line, N, what, N + extra)),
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
fn expect_end(lines: &mut Lines, section: &str) -> Result<(), MshError> {
    let text = lines.expect(section)?;
    if text.strip_prefix("$End") == section.strip_prefix('$') {
        Ok(())
    } else {
        Err(syntax(lines.line, format!("$End{}", &section[1..]), quote(text)))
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

fn read_format(lines: &mut Lines) -> Result<(), MshError> {
    const S: &str = "$MeshFormat";
    let text = lines.expect(S)?;
    let line = lines.line;
    let [version, file_type, data_size] =
        exactly::<3>(text, line, "numbers in $MeshFormat (version file-type data-size)")?;
    let v: f64 = num(version, line, "an MSH version number")?;
    if v != 4.1 {
        return Err(MshError::Unsupported {
            line,
            what: format!("MSH version {version} is not supported: this reader reads MSH 4.1 (gmsh -format msh41)"),
        });
    }
    match file_type {
        "0" => {}
        "1" => {
            return Err(MshError::Unsupported {
                line,
                what: "binary MSH is not supported: write ASCII MSH 4.1 (gmsh -format msh41, without -bin)".into(),
            });
        }
        _ => {
            return Err(syntax(line, "file type 0 (ASCII) or 1 (binary)", quote(file_type)));
        }
    }
    let _: usize = num(data_size, line, "a data size")?;
    expect_end(lines, S)
}

fn read_physical_names(lines: &mut Lines, names: &mut Vec<PhysicalName>) -> Result<(), MshError> {
    const S: &str = "$PhysicalNames";
    let count: usize = one(lines.expect(S)?, lines.line, "the number of physical names")?;
    for _ in 0..count {
        let text = lines.expect(S)?;
        let line = lines.line;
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

fn read_data(lines: &mut Lines, section: DataSection) -> Result<DataBlock, MshError> {
    let s = match section {
        DataSection::Node => "$NodeData",
        DataSection::Element => "$ElementData",
    };
    let strings: usize = one(lines.expect(s)?, lines.line, "the number of string tags")?;
    let mut name = "";
    for i in 0..strings {
        let text = lines.expect(s)?;
        if i == 0 {
            name = unquote(text);
        }
    }
    let reals: usize = one(lines.expect(s)?, lines.line, "the number of real tags")?;
    let mut time = 0.0;
    for i in 0..reals {
        let v: f64 = one(lines.expect(s)?, lines.line, "a real tag (a number)")?;
        if i == 0 {
            time = v;
        }
    }
    let integers: usize = one(lines.expect(s)?, lines.line, "the number of integer tags")?;
    if integers < 3 {
        return Err(syntax(
            lines.line,
            "at least 3 integer tags (time step, number of components, number of entries)",
            integers.to_string(),
        ));
    }
    let step: i64 = one(lines.expect(s)?, lines.line, "a time step index (an integer)")?;
    let components = match one::<usize>(lines.expect(s)?, lines.line, "a number of components (an integer >= 1)")? {
        0 => {
            return Err(syntax(lines.line, "a number of components (an integer >= 1)", "'0'"));
        }
        c => c,
    };
    let count: usize = one(lines.expect(s)?, lines.line, "a number of entries")?;
    for _ in 3..integers {
        // The partition index, or tags this reader does not use.
        let _: i64 = one(lines.expect(s)?, lines.line, "an integer tag")?;
    }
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
    Ok(block)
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
