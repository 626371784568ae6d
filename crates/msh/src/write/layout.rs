//! How the mesh is laid out in the file, shared by both formats: the entity blocks of `$Nodes`
//! ([`node_blocks`]) and `$Elements` ([`element_blocks`]), runs of consecutive records on the
//! same entity ([`runs`]), and the rows of `$Entities` ([`entity_rows`]: the entities given
//! and those used but missing, each with the bounding box of its nodes, [`Row`]).

use std::collections::HashMap;

use crate::{Element, Mesh, Node};

/// The entity blocks of `$Nodes`: runs of consecutive nodes on the same entity.
pub(super) fn node_blocks(nodes: &[Node]) -> Vec<std::ops::Range<usize>> {
    runs(nodes.len(), |i, j| nodes[i].entity_dim == nodes[j].entity_dim && nodes[i].entity_tag == nodes[j].entity_tag)
}

/// The entity blocks of `$Elements`: runs of consecutive elements with the same entity and type.
pub(super) fn element_blocks(elements: &[Element]) -> Vec<std::ops::Range<usize>> {
    runs(elements.len(), |i, j| {
        let (a, b) = (&elements[i], &elements[j]);
        a.entity_dim == b.entity_dim && a.entity_tag == b.entity_tag && a.element_type == b.element_type
    })
}

/// An entity as `$Entities` lists it: with the bounding box of its nodes.
pub(super) struct Row<'a> {
    pub(super) dim: i32,
    pub(super) tag: i32,
    pub(super) physical_tags: &'a [i32],
    min: [f64; 3],
    max: [f64; 3],
}

impl Row<'_> {
    /// The point (3 numbers) or the box (6) written for the entity: zeros when it has no node.
    pub(super) fn coords(&self) -> ([f64; 6], usize) {
        let (min, max) = if self.min[0] <= self.max[0] { (self.min, self.max) } else { ([0.0; 3], [0.0; 3]) };
        ([min[0], min[1], min[2], max[0], max[1], max[2]], if self.dim == 0 { 3 } else { 6 })
    }
}

/// The entities of `$Entities`: `mesh.entities` in order, then those that nodes or elements use
/// but that are missing there, each with its bounding box.
pub(super) fn entity_rows(mesh: &Mesh) -> Vec<Row<'_>> {
    let mut rows: Vec<Row> = Vec::new();
    let mut slot: HashMap<(i32, i32), usize> = HashMap::new();
    let mut add = |rows: &mut Vec<Row<'_>>, dim: i32, tag: i32| -> usize {
        *slot.entry((dim, tag)).or_insert_with(|| {
            rows.push(Row { dim, tag, physical_tags: &[], min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] });
            rows.len() - 1
        })
    };
    for e in &mesh.entities {
        let i = add(&mut rows, e.dim, e.tag);
        if rows[i].physical_tags.is_empty() {
            rows[i].physical_tags = &e.physical_tags;
        }
    }
    let grow = |row: &mut Row, xyz: &[f64; 3]| {
        for (k, &x) in xyz.iter().enumerate() {
            row.min[k] = row.min[k].min(x);
            row.max[k] = row.max[k].max(x);
        }
    };
    let mut last = ((i32::MIN, i32::MIN), 0);
    for n in &mesh.nodes {
        let key = (n.entity_dim, n.entity_tag);
        if key != last.0 {
            last = (key, add(&mut rows, key.0, key.1));
        }
        grow(&mut rows[last.1], &n.xyz);
    }
    let index = mesh.node_index();
    for e in &mesh.elements {
        let key = (e.entity_dim, e.entity_tag);
        if key != last.0 {
            last = (key, add(&mut rows, key.0, key.1));
        }
        for &t in &e.nodes {
            if let Some(i) = index.get(t as usize) {
                grow(&mut rows[last.1], &mesh.nodes[i].xyz);
            }
        }
    }

    rows
}

/// Splits `0..len` into maximal runs of consecutive indices `i` with `same(start, i)`.
fn runs(len: usize, same: impl Fn(usize, usize) -> bool) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=len {
        if i == len || !same(start, i) {
            out.push(start..i);
            start = i;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_split_where_the_key_changes() {
        let keys = [1, 1, 2, 1, 1, 1];
        assert_eq!(runs(keys.len(), |i, j| keys[i] == keys[j]), [0..2, 2..3, 3..6]);
        assert!(runs(0, |_, _| true).is_empty());
    }
}
