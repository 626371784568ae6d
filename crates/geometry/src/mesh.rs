//! The background mesh of a scene as the chain stores it (mesh.msh): gmsh's triangles,
//! renumbered, made counter-clockwise, and grouped per body and per zone (`body`, `body/zone`)
//! with the zone of a cell decided by its centroid (docs/physics.md, section 2).

use crate::{GeometryError, err};
use msh::{Element, Entity, Mesh, Node, PhysicalName};
use scenario::Scenario;
use scenario::polygon::{self, Location};
use std::collections::HashMap;

/// A cell of the background mesh, as classify-bonds needs it.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshCell {
    /// Element tag.
    pub tag: usize,
    /// Node indices into [`SceneMesh::points`].
    pub nodes: Vec<usize>,
    pub body: usize,
    /// Zone index within the body, None for the body's own material.
    pub zone: Option<usize>,
}

/// The nodes and cells of a mesh.msh, indexed.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneMesh {
    pub node_tags: Vec<usize>,
    /// Node positions (m), in the chain's type: the file's `xyz` without `z`.
    pub points: Vec<math::Point>,
    pub cells: Vec<MeshCell>,
}

/// The centroid of a cell, in the scenario's point type: it is located in the scenario's zone
/// polygons.
fn cell_centroid(points: &[polygon::Point], nodes: &[usize]) -> polygon::Point {
    let n = nodes.len() as f64;
    let (x, y) = nodes.iter().fold((0.0, 0.0), |(x, y), &i| (x + points[i][0], y + points[i][1]));
    [x / n, y / n]
}

/// Physical tag of body `b` (1-based, in scenario order).
fn body_tag(b: usize) -> i32 {
    b as i32 + 1
}

/// Build mesh.msh from the mesh gmsh wrote for [`crate::geo::script`]: gmsh's physical surface
/// `b + 1` holds body `b`.
pub fn from_gmsh(s: &Scenario, raw: &Mesh) -> Result<Mesh, GeometryError> {
    let index = raw.node_index();
    let surface_body: HashMap<i32, usize> = raw
        .entities
        .iter()
        .filter(|e| e.dim == 2)
        .filter_map(|e| {
            let b = e.physical_tags.iter().find(|t| **t >= 1 && (**t as usize) <= s.bodies.len())?;
            Some((e.tag, *b as usize - 1))
        })
        .collect();
    // Cells per (body, zone), in gmsh's order within each.
    let mut groups: Vec<Vec<Vec<Vec<usize>>>> = s.bodies.iter().map(|b| vec![Vec::new(); b.zones.len() + 1]).collect();
    for e in raw.elements.iter().filter(|e| e.entity_dim == 2) {
        if e.element_type != msh::TRI3 && e.element_type != msh::QUAD4 {
            return Err(err("mesh", format!("gmsh gave an element of type {}", e.element_type)));
        }
        let Some(&b) = surface_body.get(&e.entity_tag) else { continue };
        let mut nodes = Vec::with_capacity(e.nodes.len());
        for t in &e.nodes {
            nodes.push(index.get(*t).ok_or_else(|| err("mesh", format!("element {} names node {t}", e.tag)))?);
        }
        let pts: Vec<polygon::Point> = nodes.iter().map(|&i| [raw.nodes[i].xyz[0], raw.nodes[i].xyz[1]]).collect();
        let mut area2 = 0.0;
        for a in 0..pts.len() {
            let (p, q) = (pts[a], pts[(a + 1) % pts.len()]);
            area2 += p[0] * q[1] - q[0] * p[1];
        }
        if area2 < 0.0 {
            nodes.reverse();
        }
        let g = cell_centroid(&pts, &(0..pts.len()).collect::<Vec<_>>());
        let zone = s.bodies[b].zones.iter().position(|z| polygon::locate(g, &z.polygon, 0.0) == Location::Inside);
        groups[b][zone.map_or(0, |z| z + 1)].push(nodes);
    }
    for (b, g) in groups.iter().enumerate() {
        if g.iter().all(|c| c.is_empty()) {
            return Err(err(format!("bodies[{b}]"), format!("gmsh made no cells for body '{}'", s.bodies[b].name)));
        }
    }
    // Physical groups: bodies 1..=nb, then zones.
    let mut out = Mesh::default();
    for (b, body) in s.bodies.iter().enumerate() {
        out.physical_names.push(PhysicalName { dim: 2, tag: body_tag(b), name: body.name.clone() });
    }
    let mut zone_tag = s.bodies.len() as i32;
    let mut new_node = vec![0usize; raw.nodes.len()];
    let (mut entity, mut element) = (0, 0);
    for (b, body) in s.bodies.iter().enumerate() {
        for (z, cells) in groups[b].iter().enumerate() {
            if cells.is_empty() {
                continue;
            }
            entity += 1;
            let mut physical_tags = vec![body_tag(b)];
            if z > 0 {
                zone_tag += 1;
                out.physical_names.push(PhysicalName {
                    dim: 2,
                    tag: zone_tag,
                    name: format!("{}/{}", body.name, body.zones[z - 1].name),
                });
                physical_tags.push(zone_tag);
            }
            out.entities.push(Entity { dim: 2, tag: entity, physical_tags });
            for c in cells {
                let mut tags = msh::NodeTags::with_capacity(c.len());
                for &i in c {
                    if new_node[i] == 0 {
                        out.nodes.push(Node {
                            tag: out.nodes.len() + 1,
                            entity_dim: 2,
                            entity_tag: entity,
                            xyz: [raw.nodes[i].xyz[0], raw.nodes[i].xyz[1], 0.0],
                        });
                        new_node[i] = out.nodes.len();
                    }
                    tags.push(msh::element_node_tag(new_node[i]));
                }
                element += 1;
                let element_type = if c.len() == 3 { msh::TRI3 } else { msh::QUAD4 };
                out.elements.push(Element {
                    tag: element,
                    element_type,
                    entity_dim: 2,
                    entity_tag: entity,
                    nodes: tags,
                });
            }
        }
    }
    Ok(out)
}

/// Read the cells of a mesh.msh (or model.msh) back per body and zone, from the physical
/// names. `key` prefixes error messages (the mesh file's role).
pub fn cells(s: &Scenario, mesh: &Mesh) -> Result<SceneMesh, GeometryError> {
    let index = mesh.node_index();
    let names = mesh.entity_physical_map();
    let mut used = vec![false; mesh.nodes.len()];
    let mut cells = Vec::new();
    for e in mesh.elements.iter().filter(|e| e.entity_dim == 2) {
        if e.element_type != msh::TRI3 && e.element_type != msh::QUAD4 {
            return Err(err(
                format!("element {}", e.tag),
                format!("type {} is not a triangle or a quadrangle", e.element_type),
            ));
        }
        let groups = names.get(&(2, e.entity_tag)).map(|v| v.as_slice()).unwrap_or(&[]);
        let body = groups.iter().find_map(|g| s.bodies.iter().position(|b| b.name == *g)).ok_or_else(|| {
            err(format!("element {}", e.tag), "its entity is in no physical group named as a body of the scenario")
        })?;
        let zone = groups.iter().find_map(|g| {
            let (b, z) = g.split_once('/')?;
            if b != s.bodies[body].name {
                return None;
            }
            s.bodies[body].zones.iter().position(|zz| zz.name == z)
        });
        let mut nodes = Vec::with_capacity(e.nodes.len());
        for t in &e.nodes {
            let i = index.get(*t).ok_or_else(|| {
                err(format!("element {}", e.tag), format!("names node {t}, which the file does not have"))
            })?;
            used[i] = true;
            nodes.push(i);
        }
        cells.push(MeshCell { tag: e.tag, nodes, body, zone });
    }
    if cells.is_empty() {
        return Err(err("$Elements", "the mesh has no triangles or quadrangles"));
    }
    // Keep only nodes that cells use, in file order.
    let mut new_index = vec![usize::MAX; mesh.nodes.len()];
    let (mut node_tags, mut points) = (Vec::new(), Vec::new());
    for (i, n) in mesh.nodes.iter().enumerate() {
        if used[i] {
            new_index[i] = points.len();
            node_tags.push(n.tag);
            points.push(math::Point::new(n.xyz[0], n.xyz[1]));
        }
    }
    for c in &mut cells {
        for i in &mut c.nodes {
            *i = new_index[*i];
        }
    }
    Ok(SceneMesh { node_tags, points, cells })
}
