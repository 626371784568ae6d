//! The mesh sections in binary: [`Out::mesh_binary`] writes `$MeshFormat` with the integer 1
//! that gives the byte order, `$PhysicalNames` (text, as in ASCII), then `$Entities`, `$Nodes`
//! and `$Elements` as numbers in the machine's byte order, each binary part followed by a
//! `\n` before its `$End` line.

use std::io::{self, Write};

use super::layout::{element_blocks, entity_rows, node_blocks};
use super::out::Out;
use crate::Mesh;

impl<W: Write> Out<W> {
    pub(super) fn mesh_binary(&mut self, mesh: &Mesh) -> io::Result<()> {
        self.str("$MeshFormat\n4.1 1 8\n");
        self.bin_int(1);
        self.str("\n$EndMeshFormat\n");
        self.physical_names(mesh)?;

        let rows = entity_rows(mesh);
        self.str("$Entities\n");
        for dim in 0..=3 {
            self.bin_size(rows.iter().filter(|r| r.dim == dim).count());
        }
        for dim in 0..=3 {
            for row in rows.iter().filter(|r| r.dim == dim) {
                self.bin_int(row.tag);
                let (coords, n) = row.coords();
                for &x in &coords[..n] {
                    self.bin_double(x);
                }
                self.bin_size(row.physical_tags.len());
                for &p in row.physical_tags {
                    self.bin_int(p);
                }
                if dim > 0 {
                    self.bin_size(0);
                }
                self.maybe_flush()?;
            }
        }
        self.str("\n$EndEntities\n");

        let nodes = &mesh.nodes;
        let blocks = node_blocks(nodes);
        self.str("$Nodes\n");
        self.bin_size(blocks.len());
        self.bin_size(nodes.len());
        self.bin_size(nodes.iter().map(|n| n.tag).min().unwrap_or(0));
        self.bin_size(nodes.iter().map(|n| n.tag).max().unwrap_or(0));
        for block in blocks {
            let nodes = &nodes[block];
            self.bin_int(nodes[0].entity_dim);
            self.bin_int(nodes[0].entity_tag);
            self.bin_int(0);
            self.bin_size(nodes.len());
            for n in nodes {
                self.bin_size(n.tag);
                self.maybe_flush()?;
            }
            for n in nodes {
                for &x in &n.xyz {
                    self.bin_double(x);
                }
                self.maybe_flush()?;
            }
        }
        self.str("\n$EndNodes\n");

        let elements = &mesh.elements;
        let blocks = element_blocks(elements);
        self.str("$Elements\n");
        self.bin_size(blocks.len());
        self.bin_size(elements.len());
        self.bin_size(elements.iter().map(|e| e.tag).min().unwrap_or(0));
        self.bin_size(elements.iter().map(|e| e.tag).max().unwrap_or(0));
        for block in blocks {
            let elements = &elements[block];
            let first = &elements[0];
            self.bin_int(first.entity_dim);
            self.bin_int(first.entity_tag);
            self.bin_int(first.element_type);
            self.bin_size(elements.len());
            for e in elements {
                self.bin_size(e.tag);
                for &n in &e.nodes {
                    self.bin_size(n as usize);
                }
                self.maybe_flush()?;
            }
        }
        self.str("\n$EndElements\n");
        Ok(())
    }
}
