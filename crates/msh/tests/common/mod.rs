//! Helpers shared by the integration tests: a sample mesh, bit-exact comparison, scratch
//! folders, and the external tools (gmsh, Debian's meshio) that must be installed.

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

use msh::{DataBlock, Element, Entity, Mesh, Node, PhysicalName};

/// Floats that a text format gets wrong if it does not print shortest round-trip digits.
pub const AWKWARD: [f64; 12] = [
    0.1,
    1e-300,
    5e-324,
    -0.0,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    2.2250738585072014e-308,
    1.0 / 3.0,
    0.30000000000000004,
    123456789012345680.0,
    -2.5e-7,
    2.0,
];

/// A small 2D mesh, entities listed by dimension as a file holds them: surface 1 (group `body`) of quads and triangles, surface 2 (group
/// `body/zone`) of a quad and triangles, curve 10 (group `intra`) of 2-node bonds; node data
/// `mass` (1 component) and `displacement` (3), element data `state` at two time steps and
/// `stress` (9), each covering every node / element in file order (as meshio needs).
pub fn sample_mesh() -> Mesh {
    let name = |dim, tag, name: &str| PhysicalName { dim, tag, name: name.into() };
    let entity = |dim, tag, physical: i32| Entity { dim, tag, physical_tags: vec![physical] };
    let mut mesh = Mesh {
        physical_names: vec![name(2, 1, "body"), name(2, 2, "body/zone"), name(1, 3, "intra")],
        entities: vec![entity(1, 10, 3), entity(2, 1, 1), entity(2, 2, 2)],
        ..Mesh::default()
    };
    // A 4 x 3 grid of nodes, tags 1..=12; x = i / 3 so that the digits do not terminate.
    for j in 0..3 {
        for i in 0..4 {
            let tag = 1 + i + 4 * j;
            let entity_tag = if i < 3 { 1 } else { 2 };
            let xyz = [i as f64 / 3.0, j as f64 * 0.1, 0.0];
            mesh.nodes.push(Node { tag, entity_dim: 2, entity_tag, xyz });
        }
    }
    let n = |i: usize, j: usize| 1 + i + 4 * j;
    let mut tag = 100;
    let mut push = |mesh: &mut Mesh, element_type, entity_dim, entity_tag, nodes: Vec<usize>| {
        tag += 1;
        let nodes = nodes.iter().map(|&t| t as u32).collect();
        mesh.elements.push(Element { tag, element_type, entity_dim, entity_tag, nodes });
    };
    // Surface 1: quads in row 0, triangles in row 1.
    for i in 0..2 {
        push(&mut mesh, msh::QUAD4, 2, 1, vec![n(i, 0), n(i + 1, 0), n(i + 1, 1), n(i, 1)]);
    }
    for i in 0..2 {
        push(&mut mesh, msh::TRI3, 2, 1, vec![n(i, 1), n(i + 1, 1), n(i + 1, 2)]);
        push(&mut mesh, msh::TRI3, 2, 1, vec![n(i, 1), n(i + 1, 2), n(i, 2)]);
    }
    // Surface 2: one quad, two triangles.
    push(&mut mesh, msh::QUAD4, 2, 2, vec![n(2, 0), n(3, 0), n(3, 1), n(2, 1)]);
    push(&mut mesh, msh::TRI3, 2, 2, vec![n(2, 1), n(3, 1), n(3, 2)]);
    push(&mut mesh, msh::TRI3, 2, 2, vec![n(2, 1), n(3, 2), n(2, 2)]);
    // Bonds: every horizontal pair.
    for j in 0..3 {
        for i in 0..3 {
            push(&mut mesh, msh::LINE2, 1, 10, vec![n(i, j), n(i + 1, j)]);
        }
    }

    let mut mass = DataBlock::new("mass", 0.0, 0, 1);
    let mut displacement = DataBlock::new("displacement", 0.0, 0, 3);
    for (k, node) in mesh.nodes.iter().enumerate() {
        mass.push(node.tag, &[AWKWARD[k % AWKWARD.len()].abs()]);
        displacement.push(node.tag, &[AWKWARD[k % 12], AWKWARD[(k + 5) % 12], 0.0]);
    }
    mesh.node_data = vec![mass, displacement];
    let mut state0 = DataBlock::new("state", 0.0, 0, 1);
    let mut state1 = DataBlock::new("state", 0.5, 1, 1);
    let mut stress = DataBlock::new("stress", 0.5, 1, 9);
    for (k, e) in mesh.elements.iter().enumerate() {
        state0.push(e.tag, &[0.0]);
        state1.push(e.tag, &[(k % 3) as f64]);
        let s: Vec<f64> = (0..9).map(|c| AWKWARD[(k + c) % 12] * 1e-3).collect();
        stress.push(e.tag, &s);
    }
    mesh.element_data = vec![state0, state1, stress];
    mesh
}

/// Panics with the first difference unless `a` and `b` are equal with every float equal bit
/// for bit (so that 0.0 and -0.0 differ).
pub fn assert_bit_equal(a: &Mesh, b: &Mesh) {
    assert_eq!(a.physical_names, b.physical_names);
    assert_eq!(a.entities, b.entities);
    assert_eq!(a.elements, b.elements);
    assert_eq!(a.nodes.len(), b.nodes.len(), "node count");
    for (x, y) in a.nodes.iter().zip(&b.nodes) {
        assert_eq!((x.tag, x.entity_dim, x.entity_tag), (y.tag, y.entity_dim, y.entity_tag));
        assert_eq!(x.xyz.map(f64::to_bits), y.xyz.map(f64::to_bits), "node {}: {:?} vs {:?}", x.tag, x.xyz, y.xyz);
    }
    for (blocks_a, blocks_b) in [(&a.node_data, &b.node_data), (&a.element_data, &b.element_data)] {
        assert_eq!(blocks_a.len(), blocks_b.len(), "number of data blocks");
        for (x, y) in blocks_a.iter().zip(blocks_b) {
            assert_eq!((&x.name, x.step, x.components), (&y.name, y.step, y.components));
            assert_eq!(x.time.to_bits(), y.time.to_bits(), "time of {}", x.name);
            assert_eq!(x.tags, y.tags, "tags of {}", x.name);
            let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x.values), bits(&y.values), "values of {} step {}", x.name, x.step);
        }
    }
}

/// A small, complete ASCII file with a section of every kind the reader handles: the
/// [`sample_mesh`], then a section it skips.
pub fn small_file() -> String {
    let mut text = to_text(&sample_mesh());
    text.push_str("$Comments\nskipped, with $Nodes inside\n$EndComments\n");
    text
}

/// `mesh` as MSH text.
pub fn to_text(mesh: &Mesh) -> String {
    let mut bytes = Vec::new();
    msh::write(mesh, &mut bytes).expect("write to memory");
    String::from_utf8(bytes).expect("UTF-8")
}

/// `mesh` as a binary MSH file.
pub fn to_binary(mesh: &Mesh) -> Vec<u8> {
    let mut bytes = Vec::new();
    msh::write_with(mesh, &mut bytes, msh::Format::Binary).expect("write to memory");
    bytes
}

/// Writes `mesh` in binary and reads it back, checking that it comes back bit for bit.
pub fn assert_binary_round_trip(mesh: &Mesh) {
    let bytes = to_binary(mesh);
    let back = msh::read_bytes(&bytes).unwrap_or_else(|e| panic!("binary file refused: {e}"));
    assert_bit_equal(mesh, &back);
}

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("msh-tests").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

/// Runs a command, failing the test (not skipping it) when the tool is missing.
pub fn run(command: &mut Command, tool: &str) -> Output {
    match command.output() {
        Ok(out) => out,
        Err(e) => panic!("cannot run {tool} ({e}): it is required; run `make deps` to install it"),
    }
}

/// `gmsh` with `args`; panics unless it exits 0 without an error line. Returns its output.
pub fn gmsh(args: &[&str], dir: &std::path::Path) -> String {
    let out = run(Command::new("gmsh").args(args).current_dir(dir), "gmsh (Debian package gmsh)");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "gmsh {args:?} failed: {}\n{text}", out.status);
    assert!(!text.contains("Error"), "gmsh {args:?} reported an error:\n{text}");
    text
}

/// Runs a Python script under Debian's `/usr/bin/python3` (which sees Debian's meshio) and
/// parses the JSON it prints.
pub fn meshio(script: &str, dir: &std::path::Path) -> serde_json::Value {
    let out = run(
        Command::new("/usr/bin/python3").arg("-c").arg(script).current_dir(dir),
        "/usr/bin/python3 with meshio (Debian package python3-meshio)",
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("No module named 'meshio'"),
        "Debian's meshio is missing: run `make deps` to install python3-meshio\n{stderr}"
    );
    assert!(out.status.success(), "python failed: {}\n{stderr}", out.status);
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("python printed no JSON ({e}):\n{}\n{stderr}", String::from_utf8_lossy(&out.stdout)))
}

/// Builds a binary MSH file by hand, field by field, in either byte order and with a 4- or
/// 8-byte `size_t`, so that tests pin the layout independently of the writer.
pub struct BinFile {
    pub bytes: Vec<u8>,
    pub big: bool,
    pub size_t: usize,
}

impl BinFile {
    /// A file holding `$MeshFormat` (with the integer 1 in the chosen byte order).
    pub fn new(big: bool, size_t: usize) -> Self {
        let mut f = BinFile { bytes: Vec::new(), big, size_t };
        f.text(&format!("$MeshFormat\n4.1 1 {size_t}\n")).int(1).text("\n$EndMeshFormat\n");
        f
    }
    pub fn text(&mut self, t: &str) -> &mut Self {
        self.bytes.extend_from_slice(t.as_bytes());
        self
    }
    pub fn int(&mut self, x: i32) -> &mut Self {
        let b = if self.big { x.to_be_bytes() } else { x.to_le_bytes() };
        self.bytes.extend_from_slice(&b);
        self
    }
    pub fn size(&mut self, x: u64) -> &mut Self {
        if self.size_t == 4 {
            let x = u32::try_from(x).expect("fits a 4-byte size_t");
            self.bytes.extend_from_slice(&if self.big { x.to_be_bytes() } else { x.to_le_bytes() });
        } else {
            self.bytes.extend_from_slice(&if self.big { x.to_be_bytes() } else { x.to_le_bytes() });
        }
        self
    }
    pub fn double(&mut self, x: f64) -> &mut Self {
        let b = if self.big { x.to_bits().to_be_bytes() } else { x.to_bits().to_le_bytes() };
        self.bytes.extend_from_slice(&b);
        self
    }
    /// The offset of the next byte.
    pub fn at(&self) -> usize {
        self.bytes.len()
    }
}

/// The mesh that [`tiny_binary`] holds: group `bond` on curve 7, two nodes, one line, a
/// node field at step 2.
pub fn tiny_mesh() -> Mesh {
    let mut mesh = Mesh {
        physical_names: vec![PhysicalName { dim: 1, tag: 1, name: "bond".into() }],
        entities: vec![Entity { dim: 1, tag: 7, physical_tags: vec![1] }],
        ..Mesh::default()
    };
    mesh.nodes.push(Node { tag: 1, entity_dim: 1, entity_tag: 7, xyz: [0.0, 0.0, 0.0] });
    mesh.nodes.push(Node { tag: 2, entity_dim: 1, entity_tag: 7, xyz: [0.5, 0.0, 0.0] });
    mesh.elements.push(Element {
        tag: 3,
        element_type: msh::LINE2,
        entity_dim: 1,
        entity_tag: 7,
        nodes: msh::NodeTags::from_slice(&[1, 2]),
    });
    let mut u = DataBlock::new("u", 0.25, 2, 1);
    u.push(1, &[1.5]);
    u.push(2, &[-2.0]);
    mesh.node_data.push(u);
    mesh
}

/// Offsets of some fields of [`tiny_binary`], for tests that corrupt them.
#[derive(Debug, Clone, Copy)]
pub struct TinyOffsets {
    pub one: usize,
    pub entity_count: usize,
    pub physical_tag_count: usize,
    pub node_header: usize,
    pub node_dim: usize,
    pub node_parametric: usize,
    pub node_count: usize,
    pub node_tag: usize,
    pub element_header: usize,
    pub element_type: usize,
    pub element_count: usize,
    pub element_node: usize,
    pub data_tag: usize,
}

/// [`tiny_mesh`] as gmsh lays it out in binary, written field by field.
pub fn tiny_binary(big: bool, size_t: usize) -> (BinFile, TinyOffsets) {
    let mut f = BinFile::new(big, size_t);
    let one = f.at() - "\n$EndMeshFormat\n".len() - 4;
    f.text("$PhysicalNames\n1\n1 1 \"bond\"\n$EndPhysicalNames\n");
    f.text("$Entities\n");
    let entity_count = f.at();
    f.size(0).size(1).size(0).size(0);
    // Curve 7: the bounding box of its nodes, 1 physical tag, no bounding entities.
    f.int(7).double(0.0).double(0.0).double(0.0).double(0.5).double(0.0).double(0.0);
    let physical_tag_count = f.at();
    f.size(1).int(1).size(0);
    f.text("\n$EndEntities\n$Nodes\n");
    let node_header = f.at();
    f.size(1).size(2).size(1).size(2);
    let node_dim = f.at();
    f.int(1).int(7);
    let node_parametric = f.at();
    f.int(0);
    let node_count = f.at();
    f.size(2);
    let node_tag = f.at();
    f.size(1).size(2);
    f.double(0.0).double(0.0).double(0.0).double(0.5).double(0.0).double(0.0);
    f.text("\n$EndNodes\n$Elements\n");
    let element_header = f.at();
    f.size(1).size(1).size(3).size(3);
    f.int(1).int(7);
    let element_type = f.at();
    f.int(msh::LINE2);
    let element_count = f.at();
    f.size(1);
    f.size(3);
    let element_node = f.at();
    f.size(1).size(2);
    f.text("\n$EndElements\n$NodeData\n1\n\"u\"\n1\n0.25\n3\n2\n1\n2\n");
    let data_tag = f.at();
    f.int(1).double(1.5).int(2).double(-2.0);
    f.text("\n$EndNodeData\n");
    let offsets = TinyOffsets {
        one,
        entity_count,
        physical_tag_count,
        node_header,
        node_dim,
        node_parametric,
        node_count,
        node_tag,
        element_header,
        element_type,
        element_count,
        element_node,
        data_tag,
    };
    (f, offsets)
}
