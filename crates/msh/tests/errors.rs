//! Bad input is an error naming the line, never a panic nor a huge allocation.

mod common;

use common::{sample_mesh, small_file, to_text};
use msh::{DataFilter, MshError, ReadOptions};

#[test]
fn every_line_prefix_is_an_error_unless_it_is_itself_a_complete_file() {
    let text = small_file();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let mut complete = 0;
    for n in 0..=lines.len() {
        let prefix: String = lines[..n].concat();
        let result = msh::read(&prefix);
        // A prefix ending with a section's `$End...` line is a complete (smaller) file.
        let ends_a_section = n > 0 && lines[n - 1].starts_with("$End");
        match result {
            Ok(_) => {
                assert!(ends_a_section, "prefix of {n} lines was accepted: ends with {:?}", lines[n - 1]);
                complete += 1;
            }
            Err(MshError::UnexpectedEof { line, .. }) => {
                assert!(!ends_a_section, "prefix of {n} lines refused");
                assert_eq!(line, n + 1, "the missing line is the one after the prefix");
            }
            Err(e) => panic!("prefix of {n} lines: expected an end-of-file error, got: {e}"),
        }
    }
    // MeshFormat, PhysicalNames, Entities, Nodes, Elements, 2 node data, 3 element data, Comments.
    assert_eq!(complete, 11);
}

#[test]
fn every_byte_prefix_reads_without_panic() {
    let text = small_file();
    for n in 0..text.len() {
        let _ = msh::read(&text[..n]);
        let _ = msh::read_with(&text[..n], &ReadOptions { data: DataFilter::None });
        let _ = msh::data_index(&text.as_bytes()[..n]);
    }
}

#[test]
fn corrupted_files_read_without_panic() {
    let text = small_file();
    let lines: Vec<&str> = text.lines().collect();
    let junk = [
        "",
        "x",
        "-1",
        "0",
        "1e999",
        "18446744073709551616",
        "99999999999999999",
        "$Nodes",
        "$EndNodes",
        "\"",
        "1 2 3 4 5 6 7 8 9",
    ];
    let mut seed = 12345u64;
    for _ in 0..3000 {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let at = (seed >> 33) as usize % lines.len();
        let mut lines = lines.clone();
        match (seed >> 20) % 4 {
            0 => lines[at] = junk[(seed >> 40) as usize % junk.len()],
            1 => {
                lines.remove(at);
            }
            2 => lines.insert(at, lines[at]),
            _ => {
                let line = lines[at];
                let cut = (seed >> 45) as usize % (line.len() + 1);
                lines[at] = &line[..cut];
            }
        }
        let text = lines.join("\n");
        let _ = msh::read(&text);
        // Stepping over blocks, or over the mesh, must be as robust.
        let _ = msh::read_with(&text, &ReadOptions { data: DataFilter::Only(&["displacement", "state"]) });
        let _ = msh::data_index(text.as_bytes());
    }
}

fn error(text: &str) -> String {
    match msh::read(text) {
        Ok(mesh) => panic!("accepted: {mesh:?}"),
        Err(e) => e.to_string(),
    }
}

const HEAD: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

#[test]
fn binary_files_are_read_and_their_header_errors_name_the_line() {
    // Binary files are read (tests/binary.rs); the header is text, so its errors name the line.
    let text = "$MeshFormat\n4.1 1 8\n\u{1}\0\0\0\n$EndMeshFormat\n";
    assert_eq!(msh::read(text).unwrap(), msh::Mesh::default());
    assert_eq!(error("$MeshFormat\n4.1 2 8\n"), "line 2: expected file type 0 (ASCII) or 1 (binary), found '2'");
    assert_eq!(
        error("$MeshFormat\n4.0 1 8\n"),
        "line 2: MSH version 4.0 is not supported: this reader reads MSH 4.1 (gmsh -format msh41)"
    );
}

#[test]
fn other_versions_are_refused_clearly() {
    for version in ["2.2", "4", "4.0", "41"] {
        let e = error(&format!("$MeshFormat\n{version} 0 8\n$EndMeshFormat\n"));
        assert_eq!(
            e,
            format!("line 2: MSH version {version} is not supported: this reader reads MSH 4.1 (gmsh -format msh41)")
        );
    }
    assert_eq!(error(""), "unexpected end of file in $MeshFormat (line 1)");
    assert_eq!(error("$Nodes\n"), "line 1: expected $MeshFormat first, found '$Nodes'");
}

#[test]
fn messages_name_the_line_and_what_was_expected() {
    let nodes = format!("{HEAD}$Nodes\n1 2 1 2\n2 1 0 2\n1\n2\n0 0 0\n1 0\n$EndNodes\n");
    assert_eq!(error(&nodes), "line 10: expected 3 node coordinates, found 2");

    let nodes = format!("{HEAD}$Nodes\n1 2 1 2\n2 1 0 2\n1\n2\n0 0 0\n1 abc 0\n$EndNodes\n");
    assert_eq!(error(&nodes), "line 10: expected a node coordinate (a number), found 'abc'");

    let elements = format!("{HEAD}$Elements\n1 2 1 2\n2 1 2 2\n1 1 2 3\n2 1 2\n");
    assert_eq!(error(&elements), "line 8: expected 3 node tags after the tag of an element of type 2, found 2");
    // An element holds its node tags as u32.
    let large = format!("{HEAD}$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 4294967296\n$EndElements\n");
    assert_eq!(error(&large), "line 7: expected a node tag (an integer from 1 to 4294967295), found '4294967296'");
    let truncated = format!("{HEAD}$Elements\n1 2 1 2\n2 1 2 2\n1 1 2 3\n");
    assert_eq!(error(&truncated), "unexpected end of file in $Elements (line 8)");

    let count = format!("{HEAD}$Nodes\n1 3 1 2\n2 1 0 2\n1\n2\n0 0 0\n1 0 0\n$EndNodes\n");
    assert_eq!(error(&count), "line 5: expected 3 nodes in the blocks, as the $Nodes header says, found 2");

    let end = format!("{HEAD}$PhysicalNames\n1\n2 1 \"a b\"\n2 2 \"c\"\n$EndPhysicalNames\n");
    assert_eq!(error(&end), "line 7: expected $EndPhysicalNames, found '2 2 \"c\"'");

    let unquoted = format!("{HEAD}$PhysicalNames\n1\n2 1 body\n$EndPhysicalNames\n");
    assert_eq!(error(&unquoted), "line 6: expected a physical name in double quotes, found 'body'");

    let tag0 = format!("{HEAD}$Nodes\n1 1 0 0\n2 1 0 1\n0\n0 0 0\n$EndNodes\n");
    assert_eq!(error(&tag0), "line 7: expected a node tag alone on the line (an integer >= 1), found '0'");

    let data = format!("{HEAD}$NodeData\n1\n\"u\"\n1\n0\n3\n0\n3\n1\n1 0.5 0.25\n$EndNodeData\n");
    assert_eq!(error(&data), "line 13: expected 3 values after the tag, found 2");

    let data = format!("{HEAD}$ElementData\n1\n\"u\"\n1\n0\n2\n0\n1\n$EndElementData\n");
    assert_eq!(
        error(&data),
        "line 9: expected at least 3 integer tags (time step, number of components, number of entries), found 2"
    );

    let stray = format!("{HEAD}1 2 3\n");
    assert_eq!(error(&stray), "line 4: expected a section header such as $Nodes, found '1 2 3'");

    let unclosed = format!("{HEAD}$Periodic\n1\n");
    assert_eq!(error(&unclosed), "unexpected end of file in $Periodic (line 6)");
}

#[test]
fn huge_counts_fail_without_allocating_them() {
    let max = u64::MAX;
    let cases = [
        format!("{HEAD}$Nodes\n1 {max} 1 1\n0 1 0 {max}\n1\n"),
        format!("{HEAD}$Nodes\n{max} {max} 1 1\n"),
        format!("{HEAD}$Elements\n1 {max} 1 1\n0 1 15 {max}\n1 1\n"),
        format!("{HEAD}$NodeData\n1\n\"u\"\n1\n0\n3\n0\n{max}\n{max}\n1 2\n"),
        format!("{HEAD}$ElementData\n{max}\n\"u\"\n"),
        format!("{HEAD}$PhysicalNames\n{max}\n"),
        format!("{HEAD}$Entities\n{max} {max} {max} {max}\n1 0 0 0 {max} 1 2\n"),
    ];
    for text in cases {
        assert!(msh::read(&text).is_err(), "{text}");
    }
    let too_big = format!("{HEAD}$Nodes\n1 1 1 1\n0 1 0 18446744073709551616\n");
    assert!(error(&too_big).contains("a number of nodes in the block"));
}

#[test]
fn unknown_node_references_are_read_and_caught_by_validate() {
    // The reader checks syntax only; `validate` checks references.
    let text = format!(
        "{HEAD}$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 0 0\n$EndNodes\n$Elements\n1 1 1 1\n1 1 1 1\n1 1 7\n$EndElements\n"
    );
    let mesh = msh::read(&text).unwrap();
    let e = mesh.validate().unwrap_err();
    assert_eq!(e.to_string(), "inconsistent mesh: element 1 refers to node 7, which does not exist");
}

#[test]
fn other_sections_are_skipped_and_blank_lines_and_crlf_are_fine() {
    let mesh = sample_mesh();
    let text = to_text(&mesh);
    let extra = "$Periodic\n1\n1 2 1\n0\n0\n$EndPeriodic\n$PartitionedEntities\n2\n0\n$EndPartitionedEntities\n\
                 $GhostElements\n0\n$EndGhostElements\n$Parametrizations\n0 0\n$EndParametrizations\n\
                 $InterpolationScheme\n\"x\"\n$EndInterpolationScheme\n$ElementNodeData\n1\n\"u\"\n$EndElementNodeData\n\
                 $Whatever\n$Nodes\n$EndWhatever\n";
    let i = text.find("$Nodes").unwrap();
    let with_extra = format!("{}{extra}\n\n{}", &text[..i], &text[i..]);
    assert_eq!(msh::read(&with_extra).unwrap(), mesh);
    assert_eq!(msh::read(&with_extra.replace('\n', "\r\n")).unwrap(), mesh);
}

#[test]
fn parametric_nodes_are_read_without_their_parameters() {
    let text =
        format!("{HEAD}$Nodes\n2 3 1 3\n1 1 1 2\n1\n2\n0 0 0 0.5\n1 0 0 1\n2 1 1 1\n3\n0.5 0.5 0 0.5 0.5\n$EndNodes\n");
    let mesh = msh::read(&text).unwrap();
    assert_eq!(
        mesh.nodes.iter().map(|n| n.xyz).collect::<Vec<_>>(),
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.5, 0.0]]
    );
    let short = text.replace("0 0 0 0.5\n", "0 0 0\n");
    assert_eq!(error(&short), "line 9: expected 4 node coordinates (x y z and parametric), found 3");
}

#[test]
fn read_from_a_reader_and_invalid_utf8() {
    let text = to_text(&sample_mesh());
    assert_eq!(msh::read_from(text.as_bytes()).unwrap(), sample_mesh());
    let e = msh::read_from(&b"$MeshFormat\n\xff\n"[..]).unwrap_err();
    assert!(matches!(e, MshError::Io(_)), "{e:?}");
}
