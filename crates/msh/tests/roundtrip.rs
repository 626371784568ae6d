//! Write -> read gives back the same mesh, every float bit for bit, in ASCII and in binary;
//! writing is deterministic.

mod common;

use common::{AWKWARD, assert_binary_round_trip, assert_bit_equal, sample_mesh, to_binary, to_text};
use msh::{DataBlock, DataSection, Element, Entity, Mesh, Node};

#[test]
fn sample_mesh_round_trips_bit_exact() {
    let mesh = sample_mesh();
    mesh.validate().expect("the sample is consistent");
    let text = to_text(&mesh);
    let back = msh::read(&text).expect("read back");
    assert_bit_equal(&mesh, &back);
    assert_eq!(back.physical_name(2, 2), Some("body/zone"));
    assert_eq!(back.entity_physical_names(1, 10), vec!["intra"]);
    assert_eq!(back.element_data.iter().filter(|b| b.name == "state").count(), 2);
    assert_binary_round_trip(&mesh);
}

#[test]
fn ascii_to_binary_to_read_gives_the_original_mesh() {
    // The sample has node data at one step and element data at two steps; add more frames.
    let mut mesh = sample_mesh();
    for step in 2..6 {
        let mut state = DataBlock::new("state", step as f64 * 0.25, step, 1);
        let mut u = DataBlock::new("displacement", step as f64 * 0.25, step, 3);
        for (k, e) in mesh.elements.iter().enumerate() {
            state.push(e.tag, &[(k as f64 + 0.1) / step as f64]);
        }
        for n in &mesh.nodes {
            u.push(n.tag, &[n.xyz[0] / step as f64, -n.xyz[1] * 1e-7, AWKWARD[step as usize]]);
        }
        mesh.element_data.push(state);
        mesh.node_data.push(u);
    }
    let from_ascii = msh::read(&to_text(&mesh)).unwrap();
    let bytes = to_binary(&from_ascii);
    assert!(std::str::from_utf8(&bytes).is_err(), "a binary file is not text");
    let back = msh::read_bytes(&bytes).unwrap();
    assert_bit_equal(&mesh, &back);
    assert_eq!(back, from_ascii);
    assert_eq!(msh::read_from(&bytes[..]).unwrap(), mesh);
    // And back to ASCII: the same text.
    assert_eq!(to_text(&back), to_text(&mesh));
}

#[test]
fn writing_is_deterministic_and_a_fixed_point() {
    let mesh = sample_mesh();
    let a = to_text(&mesh);
    assert_eq!(a, to_text(&mesh.clone()));
    assert_eq!(a, to_text(&msh::read(&a).unwrap()));
    let b = to_binary(&mesh);
    assert_eq!(b, to_binary(&mesh.clone()));
    assert_eq!(b, to_binary(&msh::read_bytes(&b).unwrap()));
}

#[test]
fn awkward_floats_round_trip_in_coordinates_time_and_values() {
    let mut mesh = Mesh::default();
    for (k, &x) in AWKWARD.iter().enumerate() {
        let y = AWKWARD[(k + 1) % AWKWARD.len()];
        mesh.nodes.push(Node { tag: k + 1, entity_dim: 0, entity_tag: k as i32 + 1, xyz: [x, y, -x] });
    }
    mesh.entities = (1..=AWKWARD.len() as i32).map(|tag| Entity { dim: 0, tag, physical_tags: vec![] }).collect();
    for &t in &AWKWARD {
        let mut b = DataBlock::new("v", t, -3, 2);
        for (k, &x) in AWKWARD.iter().enumerate() {
            b.push(k + 1, &[x, -x]);
        }
        mesh.node_data.push(b);
    }
    let back = msh::read(&to_text(&mesh)).unwrap();
    assert_bit_equal(&mesh, &back);
    assert_binary_round_trip(&mesh);
}

#[test]
fn non_finite_values_are_written_and_read() {
    let mut mesh = Mesh::default();
    let mut b = DataBlock::new("blown up", 0.0, 0, 3);
    b.push(1, &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
    mesh.element_data.push(b);
    let text = to_text(&mesh);
    assert!(text.contains("1 NaN inf -inf\n"), "{text}");
    let v = msh::read(&text).unwrap().element_data[0].values.clone();
    assert!(v[0].is_nan() && v[1] == f64::INFINITY && v[2] == f64::NEG_INFINITY);

    // Binary keeps every bit, a NaN's payload and sign included.
    let payload = f64::from_bits(0xfff8_0000_dead_beef);
    mesh.element_data[0].values[0] = payload;
    mesh.element_data[0].time = f64::NAN;
    let back = msh::read_bytes(&to_binary(&mesh)).unwrap();
    assert_eq!(back.element_data[0].values[0].to_bits(), payload.to_bits());
    assert!(back.element_data[0].time.is_nan(), "the time is text, NaN stays NaN");
}

/// A small random generator, so that the property test needs no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    /// Any finite f64, from random bits (subnormals and extremes included).
    fn float(&mut self) -> f64 {
        loop {
            let x = f64::from_bits(self.next());
            if x.is_finite() {
                return x;
            }
        }
    }
}

#[test]
fn random_meshes_with_random_bit_patterns_round_trip() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for case in 0..200 {
        let mut mesh = Mesh::default();
        let entities = 1 + rng.below(4) as i32;
        for tag in 1..=entities {
            let dim = tag % 4;
            let physical_tags = (0..rng.below(3)).map(|_| 1 + rng.below(5) as i32).collect();
            mesh.entities.push(Entity { dim, tag, physical_tags });
        }
        let nodes = 1 + rng.below(30) as usize;
        let mut tag = 0;
        for _ in 0..nodes {
            tag += 1 + rng.below(3) as usize;
            let e = &mesh.entities[rng.below(entities as u64) as usize];
            let xyz = [rng.float(), rng.float(), rng.float()];
            mesh.nodes.push(Node { tag, entity_dim: e.dim, entity_tag: e.tag, xyz });
        }
        for k in 0..rng.below(40) as usize {
            let element_type = [msh::LINE2, msh::TRI3, msh::QUAD4, msh::POINT][rng.below(4) as usize];
            let count = msh::nodes_per_element(element_type).unwrap();
            let nodes = (0..count).map(|_| mesh.nodes[rng.below(nodes as u64) as usize].tag as u32).collect();
            let e = &mesh.entities[rng.below(entities as u64) as usize];
            mesh.elements.push(Element { tag: 1 + 2 * k, element_type, entity_dim: e.dim, entity_tag: e.tag, nodes });
        }
        for section in [DataSection::Node, DataSection::Element] {
            for step in 0..rng.below(3) as i64 {
                let mut b =
                    DataBlock::new(format!("field {case}/{step}"), rng.float(), step, 1 + rng.below(9) as usize);
                let tags: Vec<usize> = match section {
                    DataSection::Node => mesh.nodes.iter().map(|n| n.tag).collect(),
                    DataSection::Element => mesh.elements.iter().map(|e| e.tag).collect(),
                };
                for t in tags {
                    let v: Vec<f64> = (0..b.components).map(|_| rng.float()).collect();
                    b.push(t, &v);
                }
                match section {
                    DataSection::Node => mesh.node_data.push(b),
                    DataSection::Element => mesh.element_data.push(b),
                }
            }
        }
        mesh.validate().unwrap();
        // A file lists entities by dimension.
        mesh.entities.sort_by_key(|e| e.dim);
        let text = to_text(&mesh);
        let back = msh::read(&text).unwrap_or_else(|e| panic!("case {case}: {e}\n{text}"));
        assert_bit_equal(&mesh, &back);
        assert_binary_round_trip(&mesh);
    }
}

#[test]
fn streamed_data_blocks_read_like_a_whole_write() {
    let mesh = sample_mesh();
    let mut geometry = mesh.clone();
    geometry.node_data.clear();
    geometry.element_data.clear();
    let mut bytes = Vec::new();
    msh::write(&geometry, &mut bytes).unwrap();
    for b in &mesh.node_data {
        msh::write_data_block(&mut bytes, DataSection::Node, b).unwrap();
    }
    for b in &mesh.element_data {
        msh::write_data_block(&mut bytes, DataSection::Element, b).unwrap();
    }
    assert_eq!(String::from_utf8(bytes).unwrap(), to_text(&mesh));

    let mut bytes = Vec::new();
    msh::write_with(&geometry, &mut bytes, msh::Format::Binary).unwrap();
    for b in &mesh.node_data {
        msh::write_data_block_with(&mut bytes, DataSection::Node, b, msh::Format::Binary).unwrap();
    }
    for b in &mesh.element_data {
        msh::write_data_block_with(&mut bytes, DataSection::Element, b, msh::Format::Binary).unwrap();
    }
    assert_eq!(bytes, to_binary(&mesh));
}

#[test]
fn entities_get_bounding_boxes_and_missing_entities_are_added() {
    let mut mesh = sample_mesh();
    mesh.entities.retain(|e| e.dim == 2); // curve 10 is used by the bonds but not listed
    let text = to_text(&mesh);
    let entities: Vec<&str> = text.lines().skip_while(|l| *l != "$Entities").take(5).collect();
    // Surface 1 holds the nodes with x in [0, 2/3] and its elements reach no further;
    // surface 2 holds the nodes at x = 1 and its elements reach back to x = 2/3.
    assert_eq!(
        entities,
        [
            "$Entities",
            "0 1 2 0",
            "10 0.0 0.0 0.0 1.0 0.2 0.0 0 0",
            "1 0.0 0.0 0.0 0.6666666666666666 0.2 0.0 1 1 0",
            "2 0.6666666666666666 0.0 0.0 1.0 0.2 0.0 1 2 0",
        ]
    );
    let back = msh::read(&text).unwrap();
    assert_eq!(back.entity(1, 10), Some(&Entity { dim: 1, tag: 10, physical_tags: vec![] }));
}

#[test]
fn writer_refuses_what_cannot_be_read_back() {
    let mut mesh = sample_mesh();
    mesh.physical_names[0].name = "say \"rock\"".into();
    assert_eq!(msh::write(&mesh, Vec::new()).unwrap_err().kind(), std::io::ErrorKind::InvalidInput);

    let mut mesh = sample_mesh();
    mesh.element_data[0].values.pop();
    let err = msh::write(&mesh, Vec::new()).unwrap_err();
    assert!(err.to_string().contains("\"state\""), "{err}");

    let mut mesh = sample_mesh();
    mesh.elements[0].nodes.pop();
    assert!(msh::write(&mesh, Vec::new()).is_err());

    let mut empty = Vec::new();
    let mut b = DataBlock::new("x", 0.0, 0, 0);
    b.tags.push(1);
    assert!(msh::write_data_block(&mut empty, DataSection::Node, &b).is_err());
    assert!(empty.is_empty(), "nothing is written before the check");
}

#[test]
fn empty_mesh_round_trips() {
    let text = to_text(&Mesh::default());
    assert_eq!(msh::read(&text).unwrap(), Mesh::default());
    assert_binary_round_trip(&Mesh::default());
}

#[test]
fn tags_above_i64_max_round_trip() {
    // The $Nodes and $Elements headers once wrote tags as i64, so a node or element tag of
    // 2^64 - 1 (which the reader accepts) came out as a minimum or maximum tag of -1, which
    // it refuses. Found by tests/tests/proptest_readers.rs.
    // (An element's node tags are u32, so the point element names the other node.)
    let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 18446744073709551615\n2 1 0 2\n1\n\
                18446744073709551615\n0 0 0\n1 0 0\n$EndNodes\n\
                $Elements\n1 1 1 1\n2 1 15 1\n18446744073709551615 1\n$EndElements\n";
    let mesh = msh::read(text).unwrap();
    assert_eq!(mesh.nodes[1].tag, usize::MAX);
    let written = to_text(&mesh);
    assert!(written.contains("\n1 2 1 18446744073709551615\n"), "{written}");
    assert!(written.contains("\n1 1 18446744073709551615 18446744073709551615\n"), "{written}");
    let back = msh::read(&written).unwrap();
    assert_eq!((&back.nodes, &back.elements), (&mesh.nodes, &mesh.elements));
    assert_binary_round_trip(&back);
}
