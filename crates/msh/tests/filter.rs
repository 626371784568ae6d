//! Reading only some data blocks ([`msh::read_bytes_with`]) and listing them
//! ([`msh::data_index`]): the blocks kept are those of the full read, the others are stepped
//! over but still checked enough that a cut or unclosed one is an error naming its section.

mod common;

use common::{AWKWARD, assert_bit_equal, sample_mesh};
use msh::{DataBlock, DataFilter, DataInfo, DataSection, Format, Mesh, MshError, ReadOptions};

const ONLY: ReadOptions = ReadOptions { data: DataFilter::Only(&["displacement", "state"]) };
const NONE: ReadOptions = ReadOptions { data: DataFilter::None };

/// A state file as the explicit solver writes it: the sample mesh with its blocks, then
/// `frames` frames of `displacement`, `velocity` (nodes), `state`, `force` and `stress`
/// (elements) appended one block at a time. Returns the bytes and every block in file order.
fn state_file(format: Format, frames: usize) -> (Vec<u8>, Vec<(DataSection, DataBlock)>) {
    let mesh = sample_mesh();
    let mut bytes = Vec::new();
    msh::write_with(&mesh, &mut bytes, format).unwrap();
    let mut blocks: Vec<_> = mesh.node_data.iter().map(|b| (DataSection::Node, b.clone())).collect();
    blocks.extend(mesh.element_data.iter().map(|b| (DataSection::Element, b.clone())));
    for f in 1..=frames {
        // After the sample's own blocks, at steps 0 and 1.
        let time = 0.5 + f as f64 * 0.25;
        let step = 1 + f as i64;
        let value = |k: usize, c: usize| AWKWARD[(k + c + f) % AWKWARD.len()] * 1e-2;
        let mut frame = Vec::new();
        for (name, components) in [("displacement", 3), ("velocity", 3)] {
            let mut b = DataBlock::new(name, time, step, components);
            for (k, n) in mesh.nodes.iter().enumerate() {
                b.push(n.tag, &(0..components).map(|c| value(k, c)).collect::<Vec<_>>());
            }
            frame.push((DataSection::Node, b));
        }
        for (name, components) in [("state", 1), ("force", 3), ("stress", 9)] {
            let mut b = DataBlock::new(name, time, step, components);
            for (k, e) in mesh.elements.iter().enumerate() {
                b.push(e.tag, &(0..components).map(|c| value(k, c)).collect::<Vec<_>>());
            }
            frame.push((DataSection::Element, b));
        }
        // Elements first in odd frames: the index keeps the order of the file.
        if f % 2 == 1 {
            frame.rotate_left(2);
        }
        for (section, block) in &frame {
            msh::write_data_block_with(&mut bytes, *section, block, format).unwrap();
        }
        blocks.extend(frame);
    }
    (bytes, blocks)
}

/// `mesh` with only the data blocks that `filter` keeps.
fn filtered(mesh: &Mesh, filter: DataFilter) -> Mesh {
    let mut mesh = mesh.clone();
    mesh.node_data.retain(|b| filter.keeps(&b.name));
    mesh.element_data.retain(|b| filter.keeps(&b.name));
    mesh
}

#[test]
fn a_filtered_read_is_the_full_read_without_the_other_blocks() {
    for format in [Format::Ascii, Format::Binary] {
        let (bytes, blocks) = state_file(format, 3);
        let full = msh::read_bytes(&bytes).unwrap();
        assert_eq!(full.node_data.len() + full.element_data.len(), blocks.len(), "{format:?}");

        let only = msh::read_bytes_with(&bytes, &ONLY).unwrap();
        assert_bit_equal(&only, &filtered(&full, ONLY.data));
        assert_eq!(only, filtered(&full, ONLY.data));
        fn steps(blocks: &[DataBlock]) -> Vec<(&str, i64)> {
            blocks.iter().map(|b| (b.name.as_str(), b.step)).collect()
        }
        let want = |name| [0, 2, 3, 4].map(|s| (name, s));
        assert_eq!(steps(&only.node_data), want("displacement"), "{format:?}");
        assert_eq!(steps(&only.element_data), [("state", 0), ("state", 1), ("state", 2), ("state", 3), ("state", 4)]);

        // The other entry points give the same.
        assert_eq!(msh::read_from_with(&bytes[..], &ONLY).unwrap(), only);
        if format == Format::Ascii {
            assert_eq!(msh::read_with(std::str::from_utf8(&bytes).unwrap(), &ONLY).unwrap(), only);
        }
        // The default options read everything, as `read_bytes` does.
        assert_eq!(msh::read_bytes_with(&bytes, &ReadOptions::default()).unwrap(), full);
        // A filter that names no field of the file keeps nothing; one that names them all, all.
        let none = msh::read_bytes_with(&bytes, &ReadOptions { data: DataFilter::Only(&["strain"]) }).unwrap();
        assert!(none.node_data.is_empty() && none.element_data.is_empty());
        let every = ["mass", "displacement", "velocity", "state", "force", "stress"];
        assert_eq!(msh::read_bytes_with(&bytes, &ReadOptions { data: DataFilter::Only(&every) }).unwrap(), full);
    }
}

#[test]
fn data_filter_none_keeps_the_mesh_and_no_data_block() {
    for format in [Format::Ascii, Format::Binary] {
        let (bytes, _) = state_file(format, 2);
        let full = msh::read_bytes(&bytes).unwrap();
        let mesh = msh::read_bytes_with(&bytes, &NONE).unwrap();
        assert!(mesh.node_data.is_empty() && mesh.element_data.is_empty(), "{format:?}");
        assert_eq!(mesh, Mesh { node_data: vec![], element_data: vec![], ..full });
        mesh.validate().unwrap();
    }
}

#[test]
fn data_index_lists_every_block_in_file_order_without_its_values() {
    for format in [Format::Ascii, Format::Binary] {
        let (bytes, blocks) = state_file(format, 3);
        let index = msh::data_index(&bytes).unwrap();
        let expected: Vec<DataInfo> = blocks.iter().map(|(section, b)| b.info(*section)).collect();
        assert_eq!(index, expected, "{format:?}");
        assert_eq!(index.len(), 5 + 3 * 5);
        let stress = index.iter().find(|i| i.name == "stress" && i.step == 3).unwrap();
        let elements = sample_mesh().elements.len();
        let want = DataInfo {
            section: DataSection::Element,
            name: "stress".into(),
            time: 1.0,
            step: 3,
            components: 9,
            len: elements,
        };
        assert_eq!(stress, &want);
        // Frame 1 wrote its element blocks first, frame 2 its node blocks.
        let frame = |step| index.iter().filter(|i| i.step == step).map(|i| i.name.as_str()).collect::<Vec<_>>();
        assert_eq!(frame(2), ["state", "force", "stress", "displacement", "velocity"]);
        assert_eq!(frame(3), ["displacement", "velocity", "state", "force", "stress"]);
    }
    // A mesh without data has an empty index; a file that is not MSH 4.1 none at all.
    let mut bytes = Vec::new();
    msh::write(&Mesh { node_data: vec![], element_data: vec![], ..sample_mesh() }, &mut bytes).unwrap();
    assert_eq!(msh::data_index(&bytes).unwrap(), []);
    assert!(msh::data_index(b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n").is_err());
}

/// Where a file's sections are: name, start of the header line, start of the content, start of
/// the `$End` line and the end of that line (past its `\n`). Every binary part of these files is
/// followed by `\n` and the `$End` line, and none holds `\n$End`.
fn sections(bytes: &[u8]) -> Vec<(String, usize, usize, usize, usize)> {
    let find =
        |from: usize, needle: &[u8]| from + bytes[from..].windows(needle.len()).position(|w| w == needle).unwrap();
    let mut out = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let content = find(at, b"\n") + 1;
        let name = String::from_utf8(bytes[at..content - 1].to_vec()).unwrap();
        let end_line = format!("\n$End{}\n", &name[1..]);
        let end = find(content - 1, end_line.as_bytes()) + 1;
        let next = end + end_line.len() - 1;
        out.push((name, at, content, end, next));
        at = next;
    }
    out
}

/// The section name an error gives, if any.
fn section_of(e: &MshError) -> Option<&str> {
    match e {
        MshError::UnexpectedEof { section, .. }
        | MshError::BinaryEof { section, .. }
        | MshError::BinarySyntax { section, .. } => Some(section),
        _ => None,
    }
}

#[test]
fn every_prefix_reads_as_the_full_read_does_and_a_cut_in_a_skipped_block_names_it() {
    let filters = [ONLY, NONE];
    for format in [Format::Ascii, Format::Binary] {
        let (bytes, _) = state_file(format, 1);
        let sections = sections(&bytes);
        assert_eq!(sections.len(), 5 + 5 + 5, "{format:?}");
        let mut cuts_in_skipped = 0;
        for n in 0..=bytes.len() {
            let prefix = &bytes[..n];
            let full = msh::read_bytes(prefix);
            for options in &filters {
                let result = msh::read_bytes_with(prefix, options);
                let e = match (&full, result) {
                    (Ok(full), Ok(mesh)) => {
                        assert_eq!(mesh, filtered(full, options.data), "{format:?}, prefix of {n} bytes");
                        continue;
                    }
                    (Err(_), Err(e)) => e,
                    (full, result) => panic!("{format:?}, prefix of {n} bytes: full {full:?}, filtered {result:?}"),
                };
                // A cut between the header line and the `$End` line of a block left out: an
                // end of file in that section, right at the cut.
                let Some(s) = sections.iter().find(|s| s.2 <= n && n < s.3 && s.0.ends_with("Data")) else {
                    continue;
                };
                // The field name is the second line of the tags, in both formats.
                let field = bytes[s.2..].split(|&b| b == b'\n').nth(1).unwrap();
                if options.data.keeps(std::str::from_utf8(field).unwrap().trim_matches('"')) {
                    continue;
                }
                cuts_in_skipped += 1;
                assert_eq!(section_of(&e), Some(s.0.as_str()), "{format:?}, prefix of {n} bytes: {e}");
                match e {
                    MshError::UnexpectedEof { line, .. } => {
                        let lines = prefix.split(|&b| b == b'\n').count() - usize::from(prefix.ends_with(b"\n"));
                        assert_eq!(line, lines + 1, "{format:?}, prefix of {n} bytes: {e}");
                    }
                    MshError::BinaryEof { offset, left, .. } => assert_eq!(offset + left, n, "{e}"),
                    // A count among the tags cut short, or its line cut before its `\n`.
                    MshError::BinarySyntax { offset, .. } => assert!(offset < n, "{e}"),
                    e => panic!("{format:?}, prefix of {n} bytes: {e:?}"),
                }
            }
            // The index reads the prefixes that the full read reads, and no other.
            match (&full, msh::data_index(prefix)) {
                (Ok(full), Ok(index)) => {
                    for (section, blocks) in
                        [(DataSection::Node, &full.node_data), (DataSection::Element, &full.element_data)]
                    {
                        let listed: Vec<_> = index.iter().filter(|i| i.section == section).cloned().collect();
                        let read: Vec<_> = blocks.iter().map(|b| b.info(section)).collect();
                        assert_eq!(listed, read, "{format:?}, prefix of {n} bytes");
                    }
                }
                (Err(_), Err(_)) => {}
                (full, index) => panic!("{format:?}, prefix of {n} bytes: full {full:?}, index {index:?}"),
            }
        }
        assert!(cuts_in_skipped > 1000, "{format:?}: {cuts_in_skipped}");
    }
}

/// `bytes` without the first `what` after the first `after`.
fn without(bytes: &[u8], after: &[u8], what: &[u8]) -> (Vec<u8>, usize) {
    let find =
        |from: usize, needle: &[u8]| from + bytes[from..].windows(needle.len()).position(|w| w == needle).unwrap();
    let at = find(find(0, after), what);
    ([&bytes[..at], &bytes[at + what.len()..]].concat(), at)
}

#[test]
fn a_skipped_block_that_is_not_closed_is_an_error_where_it_should_end() {
    // The first `stress` block loses its `$EndElementData`: the next block's header is where it
    // should be, in both formats, and the filtered read says so as the full read does (rather
    // than swallowing blocks up to a later `$EndElementData`).
    for format in [Format::Ascii, Format::Binary] {
        let (bytes, _) = state_file(format, 2);
        let (unclosed, at) = without(&bytes, b"\"stress\"", b"$EndElementData\n");
        let expected = match format {
            Format::Ascii => {
                let line = 1 + unclosed[..at].iter().filter(|&&b| b == b'\n').count();
                format!("line {line}: expected $EndElementData, found '$ElementData'")
            }
            Format::Binary => format!("$ElementData, byte {at}: expected $EndElementData, found '$ElementData'"),
        };
        for options in [ONLY, NONE, ReadOptions::default()] {
            let e = msh::read_bytes_with(&unclosed, &options).unwrap_err();
            assert_eq!(e.to_string(), expected, "{format:?}, {options:?}");
        }
        assert_eq!(msh::data_index(&unclosed).unwrap_err().to_string(), expected, "{format:?}");
    }

    // ASCII: a `$` among the entries of a skipped block is where its end line should be.
    let (bytes, _) = state_file(Format::Ascii, 1);
    let text = String::from_utf8(bytes).unwrap();
    let stress = text.find("\"stress\"").unwrap();
    let entry = stress + text[stress..].find("\n101 ").unwrap() + 1;
    let broken = format!("{}101 $x{}", &text[..entry], &text[entry + 3..]);
    let line = 1 + broken[..entry].matches('\n').count();
    let e = msh::read_bytes_with(broken.as_bytes(), &ONLY).unwrap_err().to_string();
    assert!(e.starts_with(&format!("line {line}: expected $EndElementData, found '101 $x")), "{e}");
    // The lines after a skipped block are counted: an error further on names the right line.
    let last = text.trim_end().rfind('\n').unwrap() + 1;
    let broken = format!("{}$EndNodeDatum\n", &text[..last]);
    let line = broken.lines().count();
    for options in [ONLY, NONE] {
        let e = msh::read_bytes_with(broken.as_bytes(), &options).unwrap_err().to_string();
        assert!(e.starts_with(&format!("line {line}: expected $End")), "{e}");
    }
}
