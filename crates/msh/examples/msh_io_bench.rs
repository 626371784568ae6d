//! Times writing and reading a model-sized file, in ASCII and in binary: 1e6 two-node bonds on
//! a 1000 x 1000 node grid, with the bond fields of model.msh (`kind`, `l0`, `stiffness`,
//! `cell`) and a 3-component node field, then `FRAMES` frames as the explicit solver appends
//! them (`displacement` on the nodes, `damage` on the bonds, one block each per frame, with
//! [`msh::write_data_block_with`]).
//!
//! Each file is then read whole, then with [`msh::read_bytes_with`] keeping only `displacement`
//! (the 9 element blocks stepped over), with no data block at all, and listed with
//! [`msh::data_index`]; the parse times (each the best of 2 runs) are compared with the full
//! parse.
//!
//! `cargo run --release -p msh --example msh_io_bench [-- PATH]` (default: a file in the temp folder).

use std::io::{BufWriter, Write};
use std::time::Instant;

use msh::{DataBlock, DataFilter, DataSection, Element, Entity, Format, Mesh, Node, PhysicalName, ReadOptions};

const FRAMES: usize = 5;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).map(std::path::PathBuf::from);
    let path = path.unwrap_or_else(|| std::env::temp_dir().join("msh-bench.msh"));
    let side = 1000;
    let bonds = 1_000_000;

    let mut mesh = Mesh::default();
    mesh.physical_names.push(PhysicalName { dim: 1, tag: 1, name: "intra".into() });
    mesh.entities.push(Entity { dim: 1, tag: 1, physical_tags: vec![1] });
    for j in 0..side {
        for i in 0..side {
            let xyz = [i as f64 * 1.0e-3 / 3.0, j as f64 * 1.1e-3, 0.0];
            mesh.nodes.push(Node { tag: 1 + i + side * j, entity_dim: 1, entity_tag: 1, xyz });
        }
    }
    let mut k = 0;
    'grid: for j in 0..side {
        for i in 0..side {
            for (di, dj) in [(1, 0), (0, 1)] {
                if k == bonds {
                    break 'grid;
                }
                if i + di < side && j + dj < side {
                    k += 1;
                    let nodes =
                        msh::NodeTags::from_slice(&[(1 + i + side * j) as u32, (1 + i + di + side * (j + dj)) as u32]);
                    mesh.elements.push(Element {
                        tag: k,
                        element_type: msh::LINE2,
                        entity_dim: 1,
                        entity_tag: 1,
                        nodes,
                    });
                }
            }
        }
    }
    let mut u = DataBlock::new("displacement", 0.0, 0, 3);
    for n in &mesh.nodes {
        u.push(n.tag, &[n.xyz[0] * 1e-4, -n.xyz[1] * 2e-5, 0.0]);
    }
    mesh.node_data.push(u);
    for (name, f) in [("kind", 0.0), ("l0", 1.0e-3 / 3.0), ("stiffness", 7.3e9), ("cell", 1.0)] {
        let mut b = DataBlock::new(name, 0.0, 0, 1);
        for e in &mesh.elements {
            b.push(e.tag, &[f * (1.0 + (e.tag % 7) as f64 / 7.0)]);
        }
        mesh.element_data.push(b);
    }

    let mut frames = Vec::new();
    for f in 0..FRAMES {
        let time = f as f64 * 2.5e-5;
        let mut u = DataBlock::new("displacement", time, f as i64, 3);
        for n in &mesh.nodes {
            u.push(n.tag, &[n.xyz[0] * time * 0.1, -n.xyz[1] * time / 3.0, 0.0]);
        }
        let mut d = DataBlock::new("damage", time, f as i64, 1);
        for e in &mesh.elements {
            d.push(e.tag, &[((e.tag * (f + 1)) % 11) as f64 / 11.0]);
        }
        frames.push((DataSection::Node, u));
        frames.push((DataSection::Element, d));
    }
    let mut expected = mesh.clone();
    for (section, block) in &frames {
        match section {
            DataSection::Node => expected.node_data.push(block.clone()),
            DataSection::Element => expected.element_data.push(block.clone()),
        }
    }
    println!(
        "{} nodes, {} line elements, 1 node field (3 components), 4 element fields, then {FRAMES} frames of \
         a node field (3 components) and an element field (1)",
        mesh.nodes.len(),
        mesh.elements.len()
    );

    let mut times = Vec::new();
    for format in [Format::Ascii, Format::Binary] {
        let t = Instant::now();
        let mut w = BufWriter::new(std::fs::File::create(&path)?);
        msh::write_with(&mesh, &mut w, format)?;
        let mesh_s = t.elapsed().as_secs_f64();
        for (section, block) in &frames {
            msh::write_data_block_with(&mut w, *section, block, format)?;
        }
        w.flush()?;
        drop(w);
        let write_s = t.elapsed().as_secs_f64();
        let mb = std::fs::metadata(&path)?.len() as f64 / 1e6;

        let t = Instant::now();
        let bytes = std::fs::read(&path)?;
        let load_s = t.elapsed().as_secs_f64();
        let (back, parse_s) = best_of_2(|| msh::read_bytes(&bytes))?;
        assert!(back == expected, "{format:?}: the file does not read back as written");
        drop(back);

        // The same bytes, keeping fewer blocks.
        let only = ReadOptions { data: DataFilter::Only(&["displacement"]) };
        let (back, only_s) = best_of_2(|| msh::read_bytes_with(&bytes, &only))?;
        assert!(back == filtered(&expected, only.data), "{format:?}: the filtered read differs");
        drop(back);
        let none = ReadOptions { data: DataFilter::None };
        let (back, none_s) = best_of_2(|| msh::read_bytes_with(&bytes, &none))?;
        assert!(back == filtered(&expected, none.data), "{format:?}: the read without data differs");
        drop(back);
        let (index, index_s) = best_of_2(|| msh::data_index(&bytes))?;
        assert_eq!(index.len(), 5 + 2 * FRAMES, "{format:?}: data_index");
        drop(bytes);

        let read_s = load_s + parse_s;
        println!(
            "{format:?}: {mb:.1} MB; write {write_s:.3} s ({:.0} MB/s; mesh {mesh_s:.3} s, frames {:.3} s); \
             read {read_s:.3} s ({:.0} MB/s; load {load_s:.3} s, parse {parse_s:.3} s)",
            mb / write_s,
            write_s - mesh_s,
            mb / read_s
        );
        let ms = |s: f64| s * 1e3;
        println!(
            "{format:?}: parse all {:.1} ms; only displacement {:.1} ms ({:.1}x faster); no data {:.1} ms ({:.1}x); \
             data_index {:.3} ms ({:.0}x)",
            ms(parse_s),
            ms(only_s),
            parse_s / only_s,
            ms(none_s),
            parse_s / none_s,
            ms(index_s),
            parse_s / index_s
        );
        times.push((mb, write_s, read_s, parse_s));
        std::fs::remove_file(&path)?;
    }
    let (a, b) = (times[0], times[1]);
    println!(
        "ASCII / binary: size {:.2}, write {:.1}x, read {:.1}x (parse alone {:.1}x)",
        a.0 / b.0,
        a.1 / b.1,
        a.2 / b.2,
        a.3 / b.3
    );
    Ok(())
}

/// What `parse` gives, and the shorter of the times of 2 runs (s): the machine may be busy, and
/// the first run also pays for touching fresh memory.
fn best_of_2<T>(mut parse: impl FnMut() -> Result<T, msh::MshError>) -> Result<(T, f64), msh::MshError> {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..2 {
        drop(out.take());
        let t = Instant::now();
        out = Some(parse()?);
        best = best.min(t.elapsed().as_secs_f64());
    }
    Ok((out.expect("ran twice"), best))
}

/// `mesh` with only the data blocks that `filter` keeps.
fn filtered(mesh: &Mesh, filter: DataFilter) -> Mesh {
    let mut mesh = mesh.clone();
    mesh.node_data.retain(|b| filter.keeps(&b.name));
    mesh.element_data.retain(|b| filter.keeps(&b.name));
    mesh
}
