//! The files are exchanged with gmsh and meshio: we read what gmsh writes, gmsh and meshio read
//! what we write, in ASCII and in binary. These tests fail (they do not skip) when gmsh or
//! Debian's meshio is missing: `make deps` installs them.

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::{gmsh, meshio, sample_mesh, scratch, to_binary, to_text};
use msh::Mesh;
use serde_json::Value;

/// A unit square with an embedded square zone: groups `body`, `body/zone` and
/// `outer boundary` (a name with a space).
const SQUARE_WITH_ZONE: &str = r#"
h = 0.1;
Point(1) = {0, 0, 0, h}; Point(2) = {1, 0, 0, h}; Point(3) = {1, 1, 0, h}; Point(4) = {0, 1, 0, h};
Point(5) = {0.3, 0.3, 0, h}; Point(6) = {0.6, 0.3, 0, h}; Point(7) = {0.6, 0.6, 0, h}; Point(8) = {0.3, 0.6, 0, h};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4}; Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(1) = {1, 2}; Plane Surface(2) = {2};
Physical Surface("body", 1) = {1};
Physical Surface("body/zone", 2) = {2};
Physical Curve("outer boundary", 3) = {1, 2, 3, 4};
"#;

/// A Python script that reads `x.msh` with meshio and prints, as JSON, the points, the cell
/// blocks (type and 0-based connectivity), point data, cell data and field data.
const MESHIO_DUMP: &str = r#"
import json, sys, meshio
m = meshio.read(sys.argv[1] if len(sys.argv) > 1 else "x.msh")
def plain(a):
    return a.tolist() if hasattr(a, "tolist") else a
print(json.dumps({
    "points": m.points.tolist(),
    "cells": [[c.type, c.data.tolist()] for c in m.cells],
    "point_data": {k: plain(v) for k, v in m.point_data.items()},
    "cell_data": {k: [plain(b) for b in v] for k, v in m.cell_data.items()},
    "field_data": {k: plain(v) for k, v in m.field_data.items()},
}))
"#;

fn meshio_dump(dir: &Path, file: &str) -> Value {
    let script = MESHIO_DUMP.replace("\"x.msh\"", &format!("{file:?}"));
    meshio(&script, dir)
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Checks that meshio sees the same points (bit for bit) and the same cells as we do.
fn assert_meshio_sees_the_same_mesh(mesh: &Mesh, dump: &Value) {
    let points = dump["points"].as_array().unwrap();
    assert_eq!(points.len(), mesh.nodes.len(), "meshio's point count");
    for (p, n) in points.iter().zip(&mesh.nodes) {
        assert_eq!(bits(&f64s(p)), bits(&n.xyz), "node {}", n.tag);
    }
    let index = mesh.node_index();
    let ours: Vec<Vec<u64>> = mesh
        .elements
        .iter()
        .map(|e| e.nodes.iter().map(|&t| index.get(t as usize).unwrap() as u64).collect())
        .collect();
    let theirs: Vec<Vec<u64>> = dump["cells"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|block| block[1].as_array().unwrap().clone())
        .map(|cell| cell.as_array().unwrap().iter().map(|i| i.as_u64().unwrap()).collect())
        .collect();
    assert_eq!(theirs, ours, "meshio's cells (0-based) against our elements in file order");
}

#[test]
fn reads_what_gmsh_writes() {
    let dir = scratch("gmsh-writes");
    std::fs::write(dir.join("x.geo"), SQUARE_WITH_ZONE).unwrap();
    let log = gmsh(&["-2", "x.geo", "-format", "msh41", "-o", "x.msh"], &dir);
    let text = std::fs::read_to_string(dir.join("x.msh")).unwrap();
    let mesh = msh::read(&text).unwrap_or_else(|e| panic!("{e}\n{log}"));
    mesh.validate().unwrap();

    assert_eq!(mesh.physical_tag(2, "body"), Some(1));
    assert_eq!(mesh.physical_tag(2, "body/zone"), Some(2));
    assert_eq!(mesh.physical_tag(1, "outer boundary"), Some(3));
    assert_eq!(mesh.entity_physical_names(2, 2), vec!["body/zone"]);
    assert_eq!(mesh.entity_physical_names(1, 3), vec!["outer boundary"]);
    assert_eq!(mesh.entities.len(), 8 + 8 + 2, "8 points, 8 curves, 2 surfaces");
    // gmsh saves only the elements of physical groups: the surfaces' triangles and the outer
    // curves' lines, and every node of the model.
    let count = |ty: i32| mesh.elements.iter().filter(|e| e.element_type == ty).count();
    assert!(count(msh::TRI3) > 100, "{} triangles", count(msh::TRI3));
    assert_eq!(count(msh::LINE2), 4 * 10, "10 lines on each outer side at h = 0.1");
    assert_eq!(count(msh::TRI3) + count(msh::LINE2), mesh.elements.len());

    let dump = meshio_dump(&dir, "x.msh");
    assert_meshio_sees_the_same_mesh(&mesh, &dump);
    for p in &mesh.physical_names {
        let field = &dump["field_data"][&p.name];
        assert_eq!(field, &serde_json::json!([p.tag, p.dim]), "meshio's field_data of {:?}", p.name);
    }
}

#[test]
fn gmsh_reads_what_we_write() {
    let dir = scratch("gmsh-reads");
    let mesh = sample_mesh();
    std::fs::write(dir.join("ours.msh"), to_text(&mesh)).unwrap();

    // gmsh re-saves the mesh (without the data: views are not part of a mesh file) and
    // regroups the nodes one block per entity; the nodes and elements are the same.
    let log = gmsh(&["ours.msh", "-0", "-o", "reread.msh", "-format", "msh41"], &dir);
    assert!(log.contains("12 nodes") && log.contains("18 elements"), "{log}");
    let back = msh::read(&std::fs::read_to_string(dir.join("reread.msh")).unwrap()).unwrap();
    assert_eq!(back.nodes.len(), mesh.nodes.len());
    assert_eq!(back.elements.len(), mesh.elements.len());
    // gmsh lists the physical names by dimension.
    let mut names = mesh.physical_names.clone();
    names.sort_by_key(|p| p.dim);
    assert_eq!(back.physical_names, names);
    let index = back.node_index();
    for n in &mesh.nodes {
        let m = &back.nodes[index.get(n.tag).expect("gmsh keeps the node tags")];
        // gmsh writes 16 significant digits, which need not give the same double back.
        for k in 0..3 {
            assert!((m.xyz[k] - n.xyz[k]).abs() <= 1e-15, "node {}: {:?} vs {:?}", n.tag, m.xyz, n.xyz);
        }
    }
    let index = back.element_index();
    for e in &mesh.elements {
        let f = &back.elements[index.get(e.tag).expect("gmsh keeps the element tags")];
        assert_eq!(
            (f.element_type, f.entity_dim, f.entity_tag, &f.nodes),
            (e.element_type, e.entity_dim, e.entity_tag, &e.nodes)
        );
    }

    // gmsh turns the data blocks into post-processing views, one per name, one time step per
    // step index.
    let script = r#"Merge "ours.msh";
For i In {0:PostProcessing.NbViews-1}
  Printf(StrCat("view ", View[i].Name, Sprintf(" steps %g", View[i].NbTimeStep)));
EndFor
"#;
    std::fs::write(dir.join("views.geo"), script).unwrap();
    let log = gmsh(&["views.geo", "-0"], &dir);
    let views: Vec<&str> = log.lines().filter(|l| l.starts_with("view ")).collect();
    assert_eq!(
        views,
        ["view mass steps 1", "view displacement steps 1", "view state steps 2", "view stress steps 2"],
        "{log}"
    );
}

#[test]
fn meshio_reads_what_we_write() {
    let dir = scratch("meshio-reads");
    let mesh = sample_mesh();
    std::fs::write(dir.join("ours.msh"), to_text(&mesh)).unwrap();
    let dump = meshio_dump(&dir, "ours.msh");
    assert_meshio_sees_the_same_mesh(&mesh, &dump);
    assert_meshio_sees_the_same_data(&mesh, &dump);
}

/// Checks meshio's point data, cell data, field data and physical tags against ours, bit for bit.
fn assert_meshio_sees_the_same_data(mesh: &Mesh, dump: &Value) {
    // meshio keeps the last block of each name and, in ASCII, ignores the tags (the sample
    // lists every node and every element in file order; in binary meshio wants tags 1..n).
    let mut last: HashMap<&str, &msh::DataBlock> = HashMap::new();
    for b in &mesh.node_data {
        last.insert(&b.name, b);
    }
    for (name, b) in &last {
        let v = &dump["point_data"][name];
        let theirs: Vec<f64> = match b.components {
            1 => f64s(v),
            _ => v.as_array().unwrap().iter().flat_map(f64s).collect(),
        };
        assert_eq!(bits(&theirs), bits(&b.values), "meshio's point data {name}");
    }
    let mut last: HashMap<&str, &msh::DataBlock> = HashMap::new();
    for b in &mesh.element_data {
        last.insert(&b.name, b);
    }
    for (name, b) in &last {
        let blocks = dump["cell_data"][name].as_array().unwrap_or_else(|| panic!("meshio has no cell data {name}"));
        let theirs: Vec<f64> = match b.components {
            1 => blocks.iter().flat_map(f64s).collect(),
            _ => blocks
                .iter()
                .flat_map(|blk| blk.as_array().unwrap().iter().flat_map(f64s).collect::<Vec<_>>())
                .collect(),
        };
        assert_eq!(bits(&theirs), bits(&b.values), "meshio's cell data {name} (step {})", b.step);
    }
    for p in &mesh.physical_names {
        assert_eq!(dump["field_data"][&p.name], serde_json::json!([p.tag, p.dim]), "field_data {:?}", p.name);
    }
    // meshio's own physical tags per cell block.
    let physical: Vec<i64> = dump["cell_data"]["gmsh:physical"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|b| b.as_array().unwrap().iter().map(|x| x.as_i64().unwrap()).collect::<Vec<_>>())
        .collect();
    let ours: Vec<i64> = mesh
        .elements
        .iter()
        .map(|e| mesh.entity(e.entity_dim, e.entity_tag).unwrap().physical_tags[0].into())
        .collect();
    assert_eq!(physical, ours);
}

#[test]
fn reads_what_gmsh_writes_in_binary() {
    let dir = scratch("gmsh-writes-binary");
    std::fs::write(dir.join("x.geo"), SQUARE_WITH_ZONE).unwrap();
    let mut counts = Vec::new();
    // gmsh saves the elements of physical groups, or every element with -save_all.
    for extra in [&[][..], &["-save_all"][..]] {
        let args = [&["-2", "x.geo", "-format", "msh41"][..], extra].concat();
        gmsh(&[&args[..], &["-o", "a.msh"]].concat(), &dir);
        let log = gmsh(&[&args[..], &["-bin", "-o", "b.msh"]].concat(), &dir);
        let bytes = std::fs::read(dir.join("b.msh")).unwrap();
        assert!(bytes.starts_with(b"$MeshFormat\n4.1 1 8\n"), "gmsh -bin wrote another format");
        let a = msh::read(&std::fs::read_to_string(dir.join("a.msh")).unwrap()).unwrap();
        let b = msh::read_bytes(&bytes).unwrap_or_else(|e| panic!("{e}\n{log}"));
        b.validate().unwrap();

        // The same mesh as gmsh's ASCII file, whose 16 significant digits need not give the
        // same doubles back.
        assert_eq!(b.physical_names, a.physical_names);
        assert_eq!(b.entities, a.entities);
        assert_eq!(b.elements, a.elements);
        assert_eq!(b.nodes.len(), a.nodes.len());
        for (m, n) in b.nodes.iter().zip(&a.nodes) {
            assert_eq!((m.tag, m.entity_dim, m.entity_tag), (n.tag, n.entity_dim, n.entity_tag));
            for k in 0..3 {
                assert!((m.xyz[k] - n.xyz[k]).abs() <= 1e-15, "node {}: {:?} vs {:?}", m.tag, m.xyz, n.xyz);
            }
        }
        counts.push(b.elements.len());
        if extra.is_empty() {
            // meshio reads gmsh's binary file as we do, every coordinate bit for bit.
            assert_meshio_sees_the_same_mesh(&b, &meshio_dump(&dir, "b.msh"));
            assert_eq!(b.physical_tag(2, "body/zone"), Some(2));
        }
    }
    assert!(counts[1] > counts[0], "-save_all saves the curves inside too: {counts:?}");
}

#[test]
fn gmsh_reads_what_we_write_in_binary() {
    let dir = scratch("gmsh-reads-binary");
    let mesh = sample_mesh();
    std::fs::write(dir.join("ours.msh"), to_binary(&mesh)).unwrap();

    // gmsh re-saves the mesh in binary: the same nodes, bit for bit, and the same elements.
    let log = gmsh(&["ours.msh", "-0", "-o", "reread.msh", "-format", "msh41", "-bin"], &dir);
    assert!(log.contains("12 nodes") && log.contains("18 elements"), "{log}");
    let bytes = std::fs::read(dir.join("reread.msh")).unwrap();
    assert!(bytes.starts_with(b"$MeshFormat\n4.1 1 8\n"));
    let back = msh::read_bytes(&bytes).unwrap();
    let mut names = mesh.physical_names.clone();
    names.sort_by_key(|p| p.dim);
    assert_eq!(back.physical_names, names);
    assert_eq!(back.nodes.len(), mesh.nodes.len());
    let index = back.node_index();
    for n in &mesh.nodes {
        let m = &back.nodes[index.get(n.tag).expect("gmsh keeps the node tags")];
        assert_eq!(m.xyz.map(f64::to_bits), n.xyz.map(f64::to_bits), "node {}", n.tag);
    }
    let index = back.element_index();
    assert_eq!(back.elements.len(), mesh.elements.len());
    for e in &mesh.elements {
        let f = &back.elements[index.get(e.tag).expect("gmsh keeps the element tags")];
        assert_eq!(
            (f.element_type, f.entity_dim, f.entity_tag, &f.nodes),
            (e.element_type, e.entity_dim, e.entity_tag, &e.nodes)
        );
    }

    // The data blocks become views, one per name, one time step per step index...
    let script = r#"Merge "ours.msh";
For i In {0:PostProcessing.NbViews-1}
  Printf(StrCat("view ", View[i].Name, Sprintf(" steps %g", View[i].NbTimeStep)));
EndFor
"#;
    std::fs::write(dir.join("views.geo"), script).unwrap();
    let log = gmsh(&["views.geo", "-0"], &dir);
    let views: Vec<&str> = log.lines().filter(|l| l.starts_with("view ")).collect();
    assert_eq!(
        views,
        ["view mass steps 1", "view displacement steps 1", "view state steps 2", "view stress steps 2"],
        "{log}"
    );

    // ... whose values are ours: gmsh saves each view in binary, and every value, tag, time
    // and step comes back bit for bit.
    let script = r#"Merge "ours.msh";
Mesh.Binary = 1;
PostProcessing.SaveMesh = 0;
For i In {0:PostProcessing.NbViews-1}
  Save View[i] Sprintf("view%g.msh", i);
EndFor
"#;
    std::fs::write(dir.join("save.geo"), script).unwrap();
    gmsh(&["save.geo", "-0"], &dir);
    let mut theirs = Mesh::default();
    for i in 0..4 {
        let bytes = std::fs::read(dir.join(format!("view{i}.msh"))).unwrap();
        assert!(bytes.starts_with(b"$MeshFormat\n4.1 1 8\n"), "view {i} is not binary MSH 4.1");
        let view = msh::read_bytes(&bytes).unwrap_or_else(|e| panic!("view {i}: {e}"));
        theirs.node_data.extend(view.node_data);
        theirs.element_data.extend(view.element_data);
    }
    for (ours, theirs) in [(&mesh.node_data, &theirs.node_data), (&mesh.element_data, &theirs.element_data)] {
        assert_eq!(theirs.len(), ours.len());
        for (a, b) in ours.iter().zip(theirs) {
            assert_eq!((&a.name, a.step, a.components, &a.tags), (&b.name, b.step, b.components, &b.tags));
            assert_eq!(a.time.to_bits(), b.time.to_bits());
            assert_eq!(bits(&a.values), bits(&b.values), "view {} step {}", a.name, a.step);
        }
    }
}

#[test]
fn meshio_reads_what_we_write_in_binary() {
    let dir = scratch("meshio-reads-binary");
    // In binary meshio reads data blocks only when their tags are 1, 2, ..., n: number the
    // elements so (the nodes already are).
    let mut mesh = sample_mesh();
    let renumber: HashMap<usize, usize> = mesh.elements.iter().enumerate().map(|(i, e)| (e.tag, i + 1)).collect();
    for e in &mut mesh.elements {
        e.tag = renumber[&e.tag];
    }
    for b in &mut mesh.element_data {
        b.tags = b.tags.iter().map(|t| renumber[&t]).collect();
    }
    assert!(mesh.nodes.iter().enumerate().all(|(i, n)| n.tag == i + 1));
    mesh.validate().unwrap();
    std::fs::write(dir.join("ours.msh"), to_binary(&mesh)).unwrap();
    let dump = meshio_dump(&dir, "ours.msh");
    assert_meshio_sees_the_same_mesh(&mesh, &dump);
    assert_meshio_sees_the_same_data(&mesh, &dump);
}
