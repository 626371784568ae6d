//! What makes a mesh or a data block unwritable, checked before anything is written:
//! [`check_mesh`] (names, dimensions, tags, node counts of elements, and in binary element
//! types of unknown node count) and [`check_block`] (name, components, value count, tags, and
//! in binary tags above `i32::MAX`), each failing with `InvalidInput`.

use std::io;

use super::Format;
use crate::model::nodes_per_element;
use crate::{DataBlock, Mesh};

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

pub(super) fn check_name(name: &str, what: &str) -> io::Result<()> {
    if name.contains(['"', '\n', '\r']) {
        return Err(invalid(format!("{what} {name:?} holds a double quote or a line break")));
    }
    Ok(())
}

pub(super) fn check_mesh(mesh: &Mesh, format: Format) -> io::Result<()> {
    for p in &mesh.physical_names {
        check_name(&p.name, "physical name")?;
        if !(0..=3).contains(&p.dim) {
            return Err(invalid(format!("physical group {:?} has dimension {}", p.name, p.dim)));
        }
    }
    let dims = mesh.entities.iter().map(|e| e.dim);
    let dims = dims.chain(mesh.nodes.iter().map(|n| n.entity_dim));
    let dims = dims.chain(mesh.elements.iter().map(|e| e.entity_dim));
    if let Some(d) = dims.into_iter().find(|d| !(0..=3).contains(d)) {
        return Err(invalid(format!("entity dimension {d} (expected 0 to 3)")));
    }
    if mesh.nodes.iter().any(|n| n.tag == 0) {
        return Err(invalid("node tag 0 (tags start at 1)".into()));
    }
    for e in &mesh.elements {
        if e.tag == 0 || e.nodes.contains(&0) {
            return Err(invalid(format!("element {} has tag 0 or node tag 0 (tags start at 1)", e.tag)));
        }
        let fits = match nodes_per_element(e.element_type) {
            Some(n) => e.nodes.len() == n,
            None if format == Format::Binary => {
                return Err(invalid(format!(
                    "element {} has type {}, whose node count a binary file does not give and this crate does not know",
                    e.tag, e.element_type
                )));
            }
            None => !e.nodes.is_empty(),
        };
        if !fits {
            return Err(invalid(format!("element {} of type {} has {} nodes", e.tag, e.element_type, e.nodes.len())));
        }
    }
    Ok(())
}

pub(super) fn check_block(block: &DataBlock, format: Format) -> io::Result<()> {
    check_name(&block.name, "data block name")?;
    if block.components == 0 || Some(block.values.len()) != block.tags.len().checked_mul(block.components) {
        return Err(invalid(format!(
            "data block {:?} has {} tags, {} components and {} values",
            block.name,
            block.tags.len(),
            block.components,
            block.values.len()
        )));
    }
    if block.tags.contains(0) {
        return Err(invalid(format!("data block {:?} has tag 0 (tags start at 1)", block.name)));
    }
    if format == Format::Binary
        && let Some(t) = block.tags.iter().find(|&t| i32::try_from(t).is_err())
    {
        return Err(invalid(format!(
            "data block {:?} has tag {t}, above i32::MAX (binary data tags are int)",
            block.name
        )));
    }
    Ok(())
}
