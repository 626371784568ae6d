//! Supports and loads of a scenario on a model (docs/physics.md, section 4), one set of rules
//! for the static and the dynamic stage, so that both load a model the same way:
//! - the nodes of a side are the body's nodes on that side of the body's bounding box (within
//!   1e-9 of the box size);
//! - `fix` holds the listed components of those nodes at zero (rollers);
//! - `pressure` p on a side acts on the boundary edges (edges of one cell only) with both
//!   nodes on the side: p * length * thickness / 2 to each node, along the inward normal;
//! - gravity: m_i * g on every node's lumped mass.

use dvib::{FixedDof, Model};
use math::{DIM, Point, Vector};
use scenario::{Axis, Scenario, Side};

/// Edges used by exactly one cell: the outline of every body (node index pairs).
pub fn boundary_edges(model: &Model) -> Vec<[usize; 2]> {
    let mut edges: Vec<[usize; 2]> = Vec::with_capacity(model.cells.len() * 3);
    for c in &model.cells {
        let n = c.nodes.len();
        for a in 0..n {
            let (i, j) = (c.nodes[a], c.nodes[(a + 1) % n]);
            edges.push([i.min(j), i.max(j)]);
        }
    }
    edges.sort_unstable();
    let mut out = Vec::new();
    let mut k = 0;
    while k < edges.len() {
        let mut m = k + 1;
        while m < edges.len() && edges[m] == edges[k] {
            m += 1;
        }
        if m - k == 1 {
            out.push(edges[k]);
        }
        k = m;
    }
    out
}

/// The nodes of body `b` on one side of its bounding box, within a relative tolerance.
pub fn side_nodes(model: &Model, b: usize, side: Side) -> Vec<usize> {
    let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
    for (p, _) in model.nodes.iter().zip(&model.body).filter(|(_, x)| **x == b) {
        for k in 0..DIM {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let tol = 1e-9 * (hi.x - lo.x).max(hi.y - lo.y);
    let on = |p: &Point| match side {
        Side::Xmin => (p.x - lo.x).abs() <= tol,
        Side::Xmax => (p.x - hi.x).abs() <= tol,
        Side::Ymin => (p.y - lo.y).abs() <= tol,
        Side::Ymax => (p.y - hi.y).abs() <= tol,
    };
    (0..model.nodes.len()).filter(|&i| model.body[i] == b && on(&model.nodes[i])).collect()
}

/// What one `boundary` rule does: the components it fixes or the nodal forces it applies
/// (at load factor 1).
#[derive(Clone, Debug, Default)]
pub struct Rule {
    pub fixed: Vec<FixedDof>,
    pub forces: Vec<(usize, Vector)>,
}

/// The static problem of a scene: supports, reference load per node, and each rule's part.
pub struct Loads {
    /// Every fixed component once (a corner on two sides is fixed once).
    pub fixed: Vec<FixedDof>,
    /// Reference load per node at load factor 1 (N): gravity plus pressures.
    pub load: Vec<Vector>,
    /// Gravity's share of `load`, summed (N).
    pub gravity_total: Vector,
    /// Per `boundary` rule, in scenario order.
    pub rules: Vec<Rule>,
}

/// Supports and loads from the scenario's `boundary` and `gravity`.
pub fn loads(s: &Scenario, model: &Model) -> Loads {
    let n = model.nodes.len();
    let mut load = vec![Vector::zeros(); n];
    let mut gravity_total = Vector::zeros();
    let gravity = math::from_array(s.gravity);
    for (i, m) in model.mass.iter().enumerate() {
        for k in 0..DIM {
            load[i][k] += m * gravity[k];
            gravity_total[k] += m * gravity[k];
        }
    }
    let edges = boundary_edges(model);
    let mut rules = Vec::with_capacity(s.boundary.len());
    let mut fixed = Vec::new();
    for bc in &s.boundary {
        let mut rule = Rule::default();
        let Some(b) = s.bodies.iter().position(|x| x.name == bc.body) else {
            rules.push(rule);
            continue;
        };
        let nodes = side_nodes(model, b, bc.side);
        if let Some(fix) = &bc.fix {
            for &i in &nodes {
                for axis in fix {
                    rule.fixed.push(FixedDof { node: i, component: if *axis == Axis::X { 0 } else { 1 } });
                }
            }
            fixed.extend_from_slice(&rule.fixed);
        }
        if let Some(p) = bc.pressure {
            let mut on = vec![false; n];
            for &i in &nodes {
                on[i] = true;
            }
            // Inward normal of the side: a compressive pressure pushes into the body.
            let normal = match bc.side {
                Side::Xmin => Vector::new(1.0, 0.0),
                Side::Xmax => Vector::new(-1.0, 0.0),
                Side::Ymin => Vector::new(0.0, 1.0),
                Side::Ymax => Vector::new(0.0, -1.0),
            };
            for &[i, j] in edges.iter().filter(|[i, j]| on[*i] && on[*j]) {
                let edge = model.nodes[j] - model.nodes[i];
                let half = 0.5 * p * edge.x.hypot(edge.y) * s.thickness;
                let f = half * normal;
                rule.forces.push((i, f));
                rule.forces.push((j, f));
                for node in [i, j] {
                    load[node] += f;
                }
            }
        }
        rules.push(rule);
    }
    fixed.sort();
    fixed.dedup();
    Loads { fixed, load, gravity_total, rules }
}
