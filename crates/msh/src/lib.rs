//! MSH 4.1 ASCII reading and writing: gmsh's mesh format, with node and element data.
//!
//! Every MSH file of the chain goes through this crate: `dvib-mesh` reads what gmsh wrote,
//! `classify-bonds` and the solvers write meshes and fields that gmsh opens and meshio reads.
//!
//! - [`read()`] parses a whole file held in memory into a [`Mesh`] ([`read_from`] reads it from a
//!   reader first). Errors name the 1-based line and what was expected; no input makes it
//!   panic.
//! - [`write()`] writes a [`Mesh`] with its data blocks, deterministically (same mesh, same bytes),
//!   every `f64` in its shortest form that reads back to the same bits.
//! - [`write_data_block`] appends one more `$NodeData` / `$ElementData` block to a file already
//!   written, so that a solver writes the mesh once and then one block per field and frame.
//!
//! ```
//! let mut mesh = msh::Mesh::default();
//! mesh.physical_names.push(msh::PhysicalName { dim: 1, tag: 1, name: "intra".into() });
//! mesh.entities.push(msh::Entity { dim: 1, tag: 1, physical_tags: vec![1] });
//! for (tag, x) in [(1, 0.0), (2, 0.1)] {
//!     mesh.nodes.push(msh::Node { tag, entity_dim: 1, entity_tag: 1, xyz: [x, 0.0, 0.0] });
//! }
//! mesh.elements.push(msh::Element {
//!     tag: 1, element_type: msh::LINE2, entity_dim: 1, entity_tag: 1, nodes: vec![1, 2],
//! });
//! let mut l0 = msh::DataBlock::new("l0", 0.0, 0, 1);
//! l0.push(1, &[0.1]);
//! mesh.element_data.push(l0);
//!
//! let mut bytes = Vec::new();
//! msh::write(&mesh, &mut bytes).unwrap();
//! let back = msh::read(std::str::from_utf8(&bytes).unwrap()).unwrap();
//! assert_eq!(back.physical_name(1, 1), Some("intra"));
//! assert_eq!(back.element_data[0].value(0), &[0.1]);
//! ```
//!
//! What is read and what is not:
//! - `$MeshFormat` must come first and say `4.1 0 8` (ASCII); binary files and other versions
//!   are refused with [`MshError::Unsupported`].
//! - `$PhysicalNames`, `$Entities` (the physical tags of each entity; bounding boxes and
//!   bounding entities are checked for syntax and dropped), `$Nodes` (parametric coordinates
//!   are dropped), `$Elements`, `$NodeData` and `$ElementData` are read; any other section
//!   (`$PartitionedEntities`, `$Periodic`, `$GhostElements`, `$Parametrizations`,
//!   `$InterpolationScheme`, `$ElementNodeData`, `$Comments`, unknown ones) is skipped up to its
//!   `$End` line. A section that appears twice adds to what the first one read.
//! - Each record must sit on its own line, as gmsh writes it (one node tag per line, one
//!   element per line); blank lines are ignored.
//! - [`read()`] checks syntax and counts, not cross references: an element may name a node that
//!   is not in `$Nodes`, a data block a tag that does not exist. [`Mesh::validate`] checks those.

mod error;
mod model;
mod read;
mod read_binary;
mod write;

pub use error::MshError;
pub use model::{
    DataBlock, DataSection, Element, Entity, HEX8, LINE2, Mesh, Node, POINT, PhysicalName, QUAD4, TET4, TRI3, TagIndex,
    nodes_per_element,
};
pub use read::{read, read_bytes, read_from};
pub use write::{Format, write, write_data_block, write_data_block_with, write_with};
