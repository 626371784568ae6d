//! The binary layout, byte for byte, and the ways into the binary reader and writer.

mod common;

use common::{BinFile, assert_bit_equal, sample_mesh, tiny_binary, tiny_mesh, to_binary, to_text};
use msh::{DataBlock, DataSection, Element, Format, Mesh, MshError};

#[test]
fn the_writer_lays_out_every_section_as_gmsh_does() {
    // `tiny_binary` writes gmsh's layout field by field; the writer uses the machine's order.
    let (expected, _) = tiny_binary(cfg!(target_endian = "big"), 8);
    let ours = to_binary(&tiny_mesh());
    assert_eq!(ours, expected.bytes, "ours:\n{}\nexpected:\n{}", hex(&ours), hex(&expected.bytes));
    assert_eq!(msh::read_bytes(&ours).unwrap(), tiny_mesh());
}

#[test]
fn big_endian_files_and_4_byte_size_t_are_read() {
    for big in [false, true] {
        for size_t in [4, 8] {
            let (f, _) = tiny_binary(big, size_t);
            let mesh = msh::read_bytes(&f.bytes).unwrap_or_else(|e| panic!("big {big}, size_t {size_t}: {e}"));
            assert_bit_equal(&mesh, &tiny_mesh());
        }
    }
}

#[test]
fn every_entry_point_reads_both_formats() {
    let mesh = sample_mesh();
    let text = to_text(&mesh);
    let bytes = to_binary(&mesh);
    assert_eq!(msh::read(&text).unwrap(), mesh);
    assert_eq!(msh::read_bytes(text.as_bytes()).unwrap(), mesh);
    assert_eq!(msh::read_from(text.as_bytes()).unwrap(), mesh);
    assert_eq!(msh::read_bytes(&bytes).unwrap(), mesh);
    assert_eq!(msh::read_from(&bytes[..]).unwrap(), mesh);

    // A binary file that happens to be valid UTF-8 reads as text too.
    let header = "$MeshFormat\n4.1 1 8\n\u{1}\0\0\0\n$EndMeshFormat\n";
    assert_eq!(msh::read(header).unwrap(), Mesh::default());
    let names = format!("{header}$PhysicalNames\n1\n2 5 \"a b\"\n$EndPhysicalNames\n");
    assert_eq!(msh::read(&names).unwrap().physical_name(2, 5), Some("a b"));
}

#[test]
fn an_ascii_file_must_be_utf8_but_a_binary_one_need_not() {
    let mut text = to_text(&sample_mesh()).into_bytes();
    let i = text.windows(6).position(|w| w == b"$Nodes").unwrap();
    text.insert(i, 0xff);
    let line = 1 + text[..i].iter().filter(|&&b| b == b'\n').count();
    let e = msh::read_bytes(&text).unwrap_err();
    assert!(matches!(e, MshError::Io(_)), "{e:?}");
    assert!(e.to_string().contains(&format!("line {line} is not UTF-8")), "{e}");

    let bytes = to_binary(&sample_mesh());
    assert!(std::str::from_utf8(&bytes).is_err());
    msh::read_bytes(&bytes).unwrap();
}

#[test]
fn other_sections_of_a_binary_file_are_skipped_even_when_they_hold_binary() {
    let mesh = sample_mesh();
    let bytes = to_binary(&mesh);
    let i = bytes.windows(7).position(|w| w == b"$Nodes\n").unwrap();
    let mut with_extra = bytes[..i].to_vec();
    with_extra.extend_from_slice(b"$Periodic\n");
    with_extra.extend_from_slice(&[0, 0xff, b'\n', b'$', 0x80, b'\n', 7, 0, 0, 0]);
    with_extra.extend_from_slice(b"\n$EndPeriodic\n$Comments\nfree text\n$EndComments\n\n");
    with_extra.extend_from_slice(&bytes[i..]);
    assert_bit_equal(&msh::read_bytes(&with_extra).unwrap(), &mesh);
}

#[test]
fn a_second_mesh_format_must_say_the_same() {
    let (mut f, _) = tiny_binary(false, 8);
    let again = BinFile::new(false, 8).bytes;
    let mut twice = f.bytes.clone();
    twice.extend_from_slice(&again);
    assert_eq!(msh::read_bytes(&twice).unwrap(), tiny_mesh());

    f.text("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    let e = msh::read_bytes(&f.bytes).unwrap_err().to_string();
    assert!(e.contains("expected 4.1 1 8, as the first $MeshFormat says, found '4.1 0 8'"), "{e}");

    let text = to_text(&tiny_mesh()) + "$MeshFormat\n4.1 1 8\n\u{1}\0\0\0\n$EndMeshFormat\n";
    let e = msh::read(&text).unwrap_err().to_string();
    assert!(e.contains("expected file type 0 (ASCII), as the first $MeshFormat says"), "{e}");

    let mut swapped = f.bytes[..f.bytes.len() - 35].to_vec();
    swapped.extend_from_slice(&BinFile::new(true, 8).bytes);
    let e = msh::read_bytes(&swapped).unwrap_err().to_string();
    assert!(e.contains("expected the byte order of the first $MeshFormat"), "{e}");
}

#[test]
fn binary_data_sizes_other_than_4_and_8_are_refused_clearly() {
    let e = msh::read_bytes(b"$MeshFormat\n4.1 1 16\n\x01\0\0\0\n$EndMeshFormat\n").unwrap_err();
    assert!(matches!(e, MshError::Unsupported { line: 2, .. }), "{e:?}");
    assert_eq!(e.to_string(), "line 2: binary MSH with data size 16 is not supported: sizeof(size_t) must be 8 (or 4)");
}

#[test]
fn the_binary_writer_refuses_what_a_binary_file_cannot_hold() {
    // An element type without a known node count: ASCII gives the count by the line, binary not.
    let mut mesh = tiny_mesh();
    mesh.elements.push(Element {
        tag: 4,
        element_type: 99,
        entity_dim: 1,
        entity_tag: 7,
        nodes: msh::NodeTags::from_slice(&[1, 2]),
    });
    let mut out = Vec::new();
    let e = msh::write_with(&mesh, &mut out, Format::Binary).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    assert!(e.to_string().contains("type 99"), "{e}");
    assert!(out.is_empty(), "nothing is written before the check");
    msh::read(&to_text(&mesh)).unwrap();

    // Binary data tags are int.
    let mut b = DataBlock::new("big", 0.0, 0, 1);
    b.push(1 << 31, &[1.0]);
    let e = msh::write_data_block_with(&mut out, DataSection::Node, &b, Format::Binary).unwrap_err();
    assert!(e.to_string().contains("above i32::MAX"), "{e}");
    assert!(out.is_empty());
    msh::write_data_block(&mut out, DataSection::Node, &b).unwrap();
    b.tags = [i32::MAX as usize].into_iter().collect();
    let mut mesh = Mesh::default();
    mesh.node_data.push(b);
    assert_eq!(msh::read_bytes(&to_binary(&mesh)).unwrap(), mesh);
}

#[test]
fn large_tags_round_trip_in_binary() {
    let mut mesh = tiny_mesh();
    // Node tags up to u32::MAX, the largest an element holds.
    mesh.nodes[1].tag = u32::MAX as usize;
    mesh.elements[0].tag = 1 << 40;
    mesh.elements[0].nodes = msh::NodeTags::from_slice(&[1, u32::MAX]);
    mesh.node_data[0].tags = vec![1, i32::MAX as usize].into();
    assert_bit_equal(&msh::read_bytes(&to_binary(&mesh)).unwrap(), &mesh);
}

/// A hex dump, 16 bytes a line, for failure messages.
fn hex(bytes: &[u8]) -> String {
    let line = |c: &[u8]| {
        let hex: Vec<String> = c.iter().map(|b| format!("{b:02x}")).collect();
        let text: String = c.iter().map(|&b| if b.is_ascii_graphic() { b as char } else { '.' }).collect();
        format!("{:<48} {text}", hex.join(" "))
    };
    bytes.chunks(16).map(line).collect::<Vec<_>>().join("\n")
}

/// `write_data_with` (entries from an iterator) writes the bytes `write_data_block_with`
/// writes for the block holding the same entries, in both formats, and refuses bad entries.
#[test]
fn data_from_an_iterator_is_the_block_bit_for_bit() {
    let mut block = msh::DataBlock::new("stress", 0.25, 3, 2);
    block.push(4, &[1.5, -2.0]);
    block.push(7, &[0.1, 3e-300]);
    for format in [msh::Format::Ascii, msh::Format::Binary] {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        msh::write_data_block_with(&mut a, msh::DataSection::Element, &block, format).unwrap();
        let head = msh::DataHead { name: "stress", time: 0.25, step: 3, components: 2 };
        let entries = [(4, [1.5, -2.0]), (7, [0.1, 3e-300])];
        msh::write_data_with(&mut b, msh::DataSection::Element, &head, 2, entries.into_iter(), format).unwrap();
        assert_eq!(a, b, "{format:?}");
        let bad = |count: usize, entries: Vec<(usize, Vec<f64>)>| {
            msh::write_data_with(Vec::new(), msh::DataSection::Element, &head, count, entries.into_iter(), format)
                .unwrap_err()
                .kind()
        };
        assert_eq!(bad(1, vec![(0, vec![1.0, 2.0])]), std::io::ErrorKind::InvalidInput, "tag 0");
        assert_eq!(bad(1, vec![(1, vec![1.0])]), std::io::ErrorKind::InvalidInput, "one value of two");
        assert_eq!(bad(2, vec![(1, vec![1.0, 2.0])]), std::io::ErrorKind::InvalidInput, "one entry of two");
    }
}
