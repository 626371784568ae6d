//! The mesh sections in ASCII: [`Out::mesh`] writes `$MeshFormat`, `$PhysicalNames`,
//! `$Entities`, `$Nodes` and `$Elements` as text; `$PhysicalNames`
//! ([`Out::physical_names`]) is text in both formats, so the binary writer uses it too.

use std::io::{self, Write};

use super::layout::{element_blocks, entity_rows, node_blocks};
use super::out::Out;
use crate::Mesh;

impl<W: Write> Out<W> {
    pub(super) fn mesh(&mut self, mesh: &Mesh) -> io::Result<()> {
        self.str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
        self.physical_names(mesh)?;
        self.entities(mesh)?;
        self.nodes(mesh)?;
        self.elements(mesh)
    }

    /// `$PhysicalNames` (text in both formats), when there are names.
    pub(super) fn physical_names(&mut self, mesh: &Mesh) -> io::Result<()> {
        if !mesh.physical_names.is_empty() {
            self.str("$PhysicalNames\n");
            self.uint(mesh.physical_names.len() as u64);
            self.newline()?;
            for p in &mesh.physical_names {
                self.int(p.dim.into());
                self.space();
                self.int(p.tag.into());
                self.str(" \"");
                self.str(&p.name);
                self.str("\"");
                self.newline()?;
            }
            self.str("$EndPhysicalNames\n");
        }
        Ok(())
    }

    fn entities(&mut self, mesh: &Mesh) -> io::Result<()> {
        let rows = entity_rows(mesh);
        self.str("$Entities\n");
        let count = |d: i32| rows.iter().filter(|r| r.dim == d).count() as i64;
        self.ints(&[count(0), count(1), count(2), count(3)])?;
        for dim in 0..=3 {
            for row in rows.iter().filter(|r| r.dim == dim) {
                self.int(row.tag.into());
                let (coords, n) = row.coords();
                for &x in &coords[..n] {
                    self.space();
                    self.float(x);
                }
                self.space();
                self.uint(row.physical_tags.len() as u64);
                for &p in row.physical_tags {
                    self.space();
                    self.int(p.into());
                }
                if dim > 0 {
                    self.str(" 0");
                }
                self.newline()?;
            }
        }
        self.str("$EndEntities\n");
        Ok(())
    }

    fn nodes(&mut self, mesh: &Mesh) -> io::Result<()> {
        let nodes = &mesh.nodes;
        let blocks = node_blocks(nodes);
        let min = nodes.iter().map(|n| n.tag).min().unwrap_or(0);
        let max = nodes.iter().map(|n| n.tag).max().unwrap_or(0);
        self.str("$Nodes\n");
        self.uints(&[blocks.len() as u64, nodes.len() as u64, min as u64, max as u64])?;
        for block in blocks {
            let nodes = &nodes[block];
            let first = &nodes[0];
            self.ints(&[first.entity_dim.into(), first.entity_tag.into(), 0, nodes.len() as i64])?;
            for n in nodes {
                self.uint(n.tag as u64);
                self.newline()?;
            }
            for n in nodes {
                self.float(n.xyz[0]);
                self.space();
                self.float(n.xyz[1]);
                self.space();
                self.float(n.xyz[2]);
                self.newline()?;
            }
        }
        self.str("$EndNodes\n");
        Ok(())
    }

    fn elements(&mut self, mesh: &Mesh) -> io::Result<()> {
        let elements = &mesh.elements;
        let blocks = element_blocks(elements);
        let min = elements.iter().map(|e| e.tag).min().unwrap_or(0);
        let max = elements.iter().map(|e| e.tag).max().unwrap_or(0);
        self.str("$Elements\n");
        self.uints(&[blocks.len() as u64, elements.len() as u64, min as u64, max as u64])?;
        for block in blocks {
            let elements = &elements[block];
            let first = &elements[0];
            self.ints(&[
                first.entity_dim.into(),
                first.entity_tag.into(),
                first.element_type.into(),
                elements.len() as i64,
            ])?;
            for e in elements {
                self.uint(e.tag as u64);
                for &n in &e.nodes {
                    self.space();
                    self.uint(n as u64);
                }
                self.newline()?;
            }
        }
        self.str("$EndElements\n");
        Ok(())
    }
}
