//! The in-memory mesh: what an MSH 4.1 file holds, in file order.

use std::collections::HashMap;

use crate::{DataTags, MshError};

/// gmsh element type of a 2-node line.
pub const LINE2: i32 = 1;
/// gmsh element type of a 3-node triangle.
pub const TRI3: i32 = 2;
/// gmsh element type of a 4-node quadrangle.
pub const QUAD4: i32 = 3;
/// gmsh element type of a 4-node tetrahedron.
pub const TET4: i32 = 4;
/// gmsh element type of an 8-node hexahedron.
pub const HEX8: i32 = 5;
/// gmsh element type of a 1-node point.
pub const POINT: i32 = 15;

/// The number of nodes of a gmsh element type, `None` for a type this crate does not know
/// (such elements are read with whatever number of nodes their line holds).
pub fn nodes_per_element(element_type: i32) -> Option<usize> {
    let n = match element_type {
        1 => 2,   // line
        2 => 3,   // triangle
        3 => 4,   // quadrangle
        4 => 4,   // tetrahedron
        5 => 8,   // hexahedron
        6 => 6,   // prism
        7 => 5,   // pyramid
        8 => 3,   // 3-node line
        9 => 6,   // 6-node triangle
        10 => 9,  // 9-node quadrangle
        11 => 10, // 10-node tetrahedron
        12 => 27, // 27-node hexahedron
        13 => 18, // 18-node prism
        14 => 14, // 14-node pyramid
        15 => 1,  // point
        16 => 8,  // 8-node quadrangle
        17 => 20, // 20-node hexahedron
        18 => 15, // 15-node prism
        19 => 13, // 13-node pyramid
        20 => 9,  // 9-node incomplete triangle
        21 => 10, // 10-node triangle
        26 => 4,  // 4-node line
        27 => 5,  // 5-node line
        28 => 6,  // 6-node line
        29 => 20, // 20-node tetrahedron
        _ => return None,
    };
    Some(n)
}

/// A named physical group (`$PhysicalNames`): gmsh shows the name, meshio puts it in
/// `field_data`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PhysicalName {
    /// Dimension of the group: 0 points, 1 curves, 2 surfaces, 3 volumes.
    pub dim: i32,
    /// Physical tag, unique within `dim`.
    pub tag: i32,
    /// The name, e.g. `rockmass/coal`; it may hold spaces and slashes but no `"` nor newline.
    pub name: String,
}

/// A geometric entity (`$Entities`): a point, curve, surface or volume that nodes and elements
/// are classified on, with the physical groups it belongs to.
///
/// Bounding boxes and bounding entities are not kept: [`write()`](crate::write) computes the
/// boxes from the nodes and writes no bounding entities.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entity {
    /// Dimension: 0 point, 1 curve, 2 surface, 3 volume.
    pub dim: i32,
    /// Entity tag, unique within `dim`.
    pub tag: i32,
    /// Physical tags of the groups this entity belongs to (of the same `dim`).
    pub physical_tags: Vec<i32>,
}

/// A mesh node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Node tag (>= 1); elements and node data refer to nodes by it.
    pub tag: usize,
    /// Dimension of the entity the node is classified on.
    pub entity_dim: i32,
    /// Tag of the entity the node is classified on.
    pub entity_tag: i32,
    /// Coordinates (m); z = 0 in 2D.
    pub xyz: [f64; 3],
}

/// An element's node tags: inline up to 4 (points, lines, triangles, quadrangles,
/// tetrahedra), on the heap beyond. A slice like a `Vec` (`smallvec::SmallVec`); build one
/// with `vec.into()`, `NodeTags::from_slice` or [`smallvec::smallvec!`].
pub type NodeTags = smallvec::SmallVec<[u32; 4]>;

/// A node tag held as `usize` as an element's node tag; a tag above `u32::MAX` (which no
/// element read from a file can name) becomes 0, which every writer refuses with an error.
pub fn element_node_tag(tag: usize) -> u32 {
    u32::try_from(tag).unwrap_or(0)
}

/// A mesh element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// Element tag (>= 1); element data refers to elements by it.
    pub tag: usize,
    /// gmsh element type: [`LINE2`] 1, [`TRI3`] 2, [`QUAD4`] 3, [`TET4`] 4, [`HEX8`] 5,
    /// [`POINT`] 15, ...
    pub element_type: i32,
    /// Dimension of the entity the element belongs to.
    pub entity_dim: i32,
    /// Tag of the entity the element belongs to (its physical groups are the entity's).
    pub entity_tag: i32,
    /// Node tags, in gmsh's node order for the type (inline up to 4: [`NodeTags`]).
    pub nodes: NodeTags,
}

/// Where a data block lives: on nodes (`$NodeData`) or on elements (`$ElementData`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DataSection {
    /// `$NodeData`: values per node tag.
    Node,
    /// `$ElementData`: values per element tag.
    Element,
}

impl DataSection {
    /// The section name without `$`, e.g. `NodeData`.
    pub fn name(self) -> &'static str {
        match self {
            DataSection::Node => "NodeData",
            DataSection::Element => "ElementData",
        }
    }
}

/// One `$NodeData` or `$ElementData` block: one field at one time step.
///
/// Values are stored flat: entry `i` has tag `tags[i]` and values
/// `values[i * components..(i + 1) * components]`. A solver writing frames can keep one
/// block per field and [`clear`](Self::clear) it between frames, so that no frame allocates.
#[derive(Debug, Clone, PartialEq)]
pub struct DataBlock {
    /// Field name (the first string tag), e.g. `displacement`; no `"` nor newline.
    pub name: String,
    /// Time (the first real tag; s); 0 when the file gives none.
    pub time: f64,
    /// Time step index (the first integer tag). gmsh makes one view per name with one time
    /// step slot per index up to the largest, so number the steps of a field 0, 1, 2, ...
    pub step: i64,
    /// Number of values per entry (>= 1): 1 scalar, 3 vector, 9 tensor.
    pub components: usize,
    /// Node or element tag of each entry (a run of tags is held as its first and length).
    pub tags: DataTags,
    /// `tags.len() * components` values, entry after entry.
    pub values: Vec<f64>,
}

impl DataBlock {
    /// An empty block.
    pub fn new(name: impl Into<String>, time: f64, step: i64, components: usize) -> Self {
        DataBlock { name: name.into(), time, step, components, tags: DataTags::new(), values: Vec::new() }
    }

    /// Appends the entry of `tag`.
    ///
    /// # Panics
    /// If `values.len() != self.components` (a programming error, not an input error).
    pub fn push(&mut self, tag: usize, values: &[f64]) {
        assert_eq!(values.len(), self.components, "data block {:?} has {} components", self.name, self.components);
        self.tags.push(tag);
        self.values.extend_from_slice(values);
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.tags.len()
    }

    /// Whether the block has no entry.
    pub fn is_empty(&self) -> bool {
        self.tags.is_empty()
    }

    /// The values of entry `i` (not of tag `i`).
    ///
    /// # Panics
    /// If `i >= self.len()` or the block is inconsistent.
    pub fn value(&self, i: usize) -> &[f64] {
        &self.values[i * self.components..(i + 1) * self.components]
    }

    /// The entries as `(tag, values)`.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &[f64])> + '_ {
        self.tags.iter().enumerate().map(|(i, t)| (t, self.value(i)))
    }

    /// What the tags of this block say, as [`data_index`](crate::data_index) lists it: the
    /// block does not know its section, so the caller gives it.
    pub fn info(&self, section: DataSection) -> DataInfo {
        let DataBlock { name, time, step, components, .. } = self;
        DataInfo { section, name: name.clone(), time: *time, step: *step, components: *components, len: self.len() }
    }

    /// Removes every entry, keeping the name, the allocation and the rest.
    pub fn clear(&mut self) {
        self.tags.clear();
        self.values.clear();
    }
}

/// What the tags of a `$NodeData` / `$ElementData` block say, without its values: one entry of
/// [`data_index`](crate::data_index), or [`DataBlock::info`] of a block read.
#[derive(Debug, Clone, PartialEq)]
pub struct DataInfo {
    /// `$NodeData` or `$ElementData`.
    pub section: DataSection,
    /// Field name (the first string tag), e.g. `displacement`.
    pub name: String,
    /// Time (the first real tag; s); 0 when the file gives none.
    pub time: f64,
    /// Time step index (the first integer tag).
    pub step: i64,
    /// Number of values per entry (>= 1).
    pub components: usize,
    /// Number of entries, as the block's third integer tag declares it.
    pub len: usize,
}

/// A mesh as an MSH 4.1 file holds it, every list in file order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// `$PhysicalNames`.
    pub physical_names: Vec<PhysicalName>,
    /// `$Entities`: points, curves, surfaces, volumes. A file lists them by dimension, so
    /// [`write()`](crate::write) writes them by dimension, each dimension in the order given
    /// here; an entity that nodes or elements use but that is missing here is added (last in
    /// its dimension) without physical tags.
    pub entities: Vec<Entity>,
    /// `$Nodes`; consecutive nodes on the same entity form one entity block.
    pub nodes: Vec<Node>,
    /// `$Elements`; consecutive elements with the same entity and type form one block.
    pub elements: Vec<Element>,
    /// `$NodeData` blocks, in file order (several steps of a field are several blocks).
    pub node_data: Vec<DataBlock>,
    /// `$ElementData` blocks, in file order.
    pub element_data: Vec<DataBlock>,
}

impl Mesh {
    /// The name of physical group `(dim, tag)`, if it has one.
    pub fn physical_name(&self, dim: i32, tag: i32) -> Option<&str> {
        self.physical_names.iter().find(|p| p.dim == dim && p.tag == tag).map(|p| p.name.as_str())
    }

    /// The tag of the physical group of dimension `dim` named `name`.
    pub fn physical_tag(&self, dim: i32, name: &str) -> Option<i32> {
        self.physical_names.iter().find(|p| p.dim == dim && p.name == name).map(|p| p.tag)
    }

    /// The entity `(dim, tag)`, if `$Entities` has it.
    pub fn entity(&self, dim: i32, tag: i32) -> Option<&Entity> {
        self.entities.iter().find(|e| e.dim == dim && e.tag == tag)
    }

    /// The names of the physical groups entity `(dim, tag)` belongs to, in the order of its
    /// physical tags (groups without a name are left out).
    pub fn entity_physical_names(&self, dim: i32, tag: i32) -> Vec<&str> {
        self.entity(dim, tag)
            .map(|e| e.physical_tags.iter().filter_map(|&p| self.physical_name(dim, p)).collect())
            .unwrap_or_default()
    }

    /// A map from entity `(dim, tag)` to the names of its physical groups, for lookups per
    /// element ([`entity_physical_names`](Self::entity_physical_names) scans the lists).
    pub fn entity_physical_map(&self) -> HashMap<(i32, i32), Vec<&str>> {
        self.entities.iter().map(|e| ((e.dim, e.tag), self.entity_physical_names(e.dim, e.tag))).collect()
    }

    /// Node tag -> index into [`nodes`](Self::nodes).
    pub fn node_index(&self) -> TagIndex {
        TagIndex::new(self.nodes.iter().map(|n| n.tag))
    }

    /// Element tag -> index into [`elements`](Self::elements).
    pub fn element_index(&self) -> TagIndex {
        TagIndex::new(self.elements.iter().map(|e| e.tag))
    }

    /// Checks what [`read()`](crate::read()) does not: tags are unique and >= 1, every element has
    /// the node count of its type and names existing nodes, every data block has
    /// `components >= 1`, `tags.len() * components` values and tags that exist.
    pub fn validate(&self) -> Result<(), MshError> {
        let bad = |m: String| Err(MshError::Inconsistent(m));
        let nodes = self.node_index();
        if nodes.len() != self.nodes.len() {
            return bad("two nodes share a tag".into());
        }
        let elements = self.element_index();
        if elements.len() != self.elements.len() {
            return bad("two elements share a tag".into());
        }
        if let Some(n) = self.nodes.iter().find(|n| n.tag == 0) {
            return bad(format!("node tag {} (tags start at 1)", n.tag));
        }
        for e in &self.elements {
            if e.tag == 0 {
                return bad("element tag 0 (tags start at 1)".into());
            }
            if let Some(n) = nodes_per_element(e.element_type)
                && n != e.nodes.len()
            {
                return bad(format!(
                    "element {} of type {} has {} nodes, expected {n}",
                    e.tag,
                    e.element_type,
                    e.nodes.len()
                ));
            }
            if let Some(&n) = e.nodes.iter().find(|&&n| nodes.get(n).is_none()) {
                return bad(format!("element {} refers to node {n}, which does not exist", e.tag));
            }
        }
        let blocks = self.node_data.iter().map(|b| (b, &nodes, "node"));
        let blocks = blocks.chain(self.element_data.iter().map(|b| (b, &elements, "element")));
        for (b, index, what) in blocks {
            if b.components == 0 || b.values.len() != b.tags.len() * b.components {
                return bad(format!(
                    "data block {:?} has {} tags, {} components and {} values",
                    b.name,
                    b.tags.len(),
                    b.components,
                    b.values.len()
                ));
            }
            if let Some(t) = b.tags.iter().find(|&t| index.get(t).is_none()) {
                return bad(format!("data block {:?} refers to {what} {t}, which does not exist", b.name));
            }
        }
        Ok(())
    }
}

/// A tag as [`TagIndex::get`] takes it: a `usize`, or an element's node tag (`u32`).
pub trait AsTag: Copy {
    fn as_tag(self) -> usize;
}
impl AsTag for usize {
    fn as_tag(self) -> usize {
        self
    }
}
impl AsTag for u32 {
    fn as_tag(self) -> usize {
        self as usize
    }
}

/// A map from tag to index, built once for many lookups: nothing but the first tag when the
/// tags run `first, first + 1, ...` (as the stages write them), a plain vector when they are
/// dense (as gmsh writes them), a hash map otherwise. When a tag appears twice, the first
/// index is kept.
#[derive(Debug, Clone)]
pub struct TagIndex {
    repr: Repr,
    len: usize,
}

#[derive(Debug, Clone)]
enum Repr {
    /// Entry `i` has tag `first + i`: no table (8 bytes an entry saved on a large mesh).
    Run {
        first: usize,
    },
    /// `slots[tag]` is the index, `usize::MAX` where no entry has that tag.
    Dense(Vec<usize>),
    Sparse(HashMap<usize, usize>),
}

impl TagIndex {
    /// Indexes `tags` by their position.
    pub fn new(tags: impl Iterator<Item = usize> + Clone) -> Self {
        let first = tags.clone().next().unwrap_or(0);
        let (count, max, run) = tags
            .clone()
            .fold((0usize, 0usize, true), |(c, m, run), t| (c + 1, m.max(t), run && first.checked_add(c) == Some(t)));
        let mut len = 0;
        let repr = if run {
            len = count;
            Repr::Run { first }
        } else if max <= count.saturating_mul(4).saturating_add(1024) {
            let mut slots = vec![usize::MAX; max + 1];
            for (i, t) in tags.enumerate() {
                if slots[t] == usize::MAX {
                    slots[t] = i;
                    len += 1;
                }
            }
            Repr::Dense(slots)
        } else {
            let mut map = HashMap::with_capacity(count);
            for (i, t) in tags.enumerate() {
                map.entry(t).or_insert_with(|| {
                    len += 1;
                    i
                });
            }
            Repr::Sparse(map)
        };
        TagIndex { repr, len }
    }

    /// The index of the first entry with tag `tag` (a `usize`, or an element's `u32` node tag).
    pub fn get(&self, tag: impl AsTag) -> Option<usize> {
        let tag = tag.as_tag();
        match &self.repr {
            Repr::Run { first } => tag.checked_sub(*first).filter(|&i| i < self.len),
            Repr::Dense(slots) => slots.get(tag).copied().filter(|&i| i != usize::MAX),
            Repr::Sparse(map) => map.get(&tag).copied(),
        }
    }

    /// Number of distinct tags.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no tag is indexed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stage holds every element of a model file at its peak: 48 bytes each with `u32`
    /// node tags in smallvec's `union` layout (64 with `usize` tags, 72 without the union).
    #[test]
    fn an_element_with_up_to_four_nodes_takes_48_bytes() {
        assert_eq!(std::mem::size_of::<Element>(), 48);
        let e = Element {
            tag: 1,
            element_type: QUAD4,
            entity_dim: 2,
            entity_tag: 1,
            nodes: smallvec::smallvec![1, 2, 3, 4],
        };
        assert!(!e.nodes.spilled());
    }

    #[test]
    fn tag_index_dense_sparse_and_duplicates() {
        let run = TagIndex::new(5..9);
        assert!(matches!(run.repr, Repr::Run { first: 5 }));
        assert_eq!(
            (run.get(5usize), run.get(8usize), run.get(4usize), run.get(9usize), run.get(0usize)),
            (Some(0), Some(3), None, None, None)
        );
        assert_eq!(run.len(), 4);
        let top = TagIndex::new([usize::MAX].into_iter());
        assert_eq!((top.get(usize::MAX), top.get(0usize), top.len()), (Some(0), None, 1));

        let dense = TagIndex::new([3, 1, 2, 3].into_iter());
        assert!(matches!(dense.repr, Repr::Dense(_)));
        assert_eq!((dense.get(3usize), dense.get(1usize), dense.get(2usize)), (Some(0), Some(1), Some(2)));
        assert_eq!((dense.get(0usize), dense.get(4usize), dense.get(usize::MAX)), (None, None, None));
        assert_eq!(dense.len(), 3, "the duplicate 3 keeps its first index");

        let sparse = TagIndex::new([usize::MAX, 7, 1 << 40, 7].into_iter());
        assert!(matches!(sparse.repr, Repr::Sparse(_)));
        assert_eq!((sparse.get(usize::MAX), sparse.get(7usize), sparse.get(1usize << 40)), (Some(0), Some(1), Some(2)));
        assert_eq!((sparse.get(8usize), sparse.len()), (None, 3));

        assert!(TagIndex::new(std::iter::empty()).is_empty());
    }

    #[test]
    fn lookups_by_name_and_entity() {
        let mesh = Mesh {
            physical_names: vec![
                PhysicalName { dim: 2, tag: 1, name: "rockmass".into() },
                PhysicalName { dim: 2, tag: 2, name: "rockmass/coal".into() },
                PhysicalName { dim: 1, tag: 1, name: "edge".into() },
            ],
            entities: vec![Entity { dim: 2, tag: 5, physical_tags: vec![2, 1, 9] }],
            ..Mesh::default()
        };
        assert_eq!(mesh.physical_name(1, 1), Some("edge"));
        assert_eq!(mesh.physical_name(2, 3), None);
        assert_eq!(mesh.physical_tag(2, "rockmass/coal"), Some(2));
        assert_eq!(mesh.entity_physical_names(2, 5), ["rockmass/coal", "rockmass"]);
        assert!(mesh.entity_physical_names(1, 5).is_empty());
        assert_eq!(mesh.entity_physical_map()[&(2, 5)], ["rockmass/coal", "rockmass"]);
    }

    #[test]
    fn data_block_entries() {
        let mut b = DataBlock::new("u", 0.0, 0, 2);
        b.push(4, &[1.0, 2.0]);
        b.push(9, &[3.0, 4.0]);
        assert_eq!(b.iter().collect::<Vec<_>>(), [(4, &[1.0, 2.0][..]), (9, &[3.0, 4.0][..])]);
        b.clear();
        assert!(b.is_empty() && b.values.capacity() >= 4);
    }

    #[test]
    fn validate_catches_bad_blocks_and_duplicates() {
        let mut mesh = Mesh::default();
        mesh.nodes.push(Node { tag: 1, entity_dim: 0, entity_tag: 1, xyz: [0.0; 3] });
        mesh.node_data.push(DataBlock { values: vec![1.0], ..DataBlock::new("m", 0.0, 0, 1) });
        assert!(mesh.validate().unwrap_err().to_string().contains("has 0 tags, 1 components and 1 values"));
        mesh.node_data[0].tags.push(2);
        assert!(mesh.validate().unwrap_err().to_string().contains("refers to node 2"));
        mesh.node_data[0].tags = [1].into_iter().collect();
        mesh.validate().unwrap();
        mesh.nodes.push(mesh.nodes[0].clone());
        assert!(mesh.validate().unwrap_err().to_string().contains("two nodes share a tag"));
    }
}
