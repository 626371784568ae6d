//! Times writing and reading a model-sized file: 1e6 two-node bonds on a 1000 x 1000 node grid,
//! with the bond fields of model.msh (`kind`, `l0`, `stiffness`, `cell`) and a 3-component
//! node field.
//!
//! `cargo run --release -p msh --example msh_io_bench [-- PATH]` (default: a file in the temp folder).

use std::io::BufWriter;
use std::time::Instant;

use msh::{DataBlock, Element, Entity, Mesh, Node, PhysicalName};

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
                    let nodes = vec![1 + i + side * j, 1 + i + di + side * (j + dj)];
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

    let t = Instant::now();
    msh::write(&mesh, BufWriter::new(std::fs::File::create(&path)?))?;
    let write_s = t.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&path)?.len() as f64;

    let t = Instant::now();
    let text = std::fs::read_to_string(&path)?;
    let load_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let back = msh::read(&text)?;
    let parse_s = t.elapsed().as_secs_f64();
    assert_eq!(back, mesh);

    let mb = bytes / 1e6;
    println!(
        "{} nodes, {} line elements, 1 node field (3 components), 4 element fields: {mb:.1} MB",
        mesh.nodes.len(),
        mesh.elements.len()
    );
    println!("write: {write_s:.3} s ({:.0} MB/s)", mb / write_s);
    println!(
        "read:  {:.3} s ({:.0} MB/s): load {load_s:.3} s, parse {parse_s:.3} s",
        load_s + parse_s,
        mb / (load_s + parse_s)
    );
    std::fs::remove_file(&path)?;
    Ok(())
}
