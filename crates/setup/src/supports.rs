//! Supports and loads of a scenario on a model (docs/physics.md, section 4), one set of rules
//! for the static and the dynamic stage, so that both load a model the same way:
//! - the nodes of a side are the body's nodes on that side of the body's bounding box (within
//!   1e-9 of the box size); the nodes of a region are the body's nodes inside or on its polygon
//!   (within 1e-9 of the body's size);
//! - `fix` holds the listed components of those nodes at zero (rollers);
//! - `velocity` moves the given components at a constant velocity in the dynamic stage, and
//!   holds them at zero displacement in the static stage;
//! - `pressure` p on a side acts on the boundary edges (edges of one cell only) with both
//!   nodes on the side: p * length * thickness / 2 to each node, along the inward normal;
//! - gravity: m_i * g on every node's lumped mass.

use dvib::{FixedDof, Model};
use math::{DIM, Point, Vector};
use scenario::{Axis, Boundary, Condition, Scenario, Side};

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

/// The nodes of body `b` inside or on a polygon, within a relative tolerance of the body's size.
pub fn region_nodes(model: &Model, b: usize, region: &[[f64; 2]]) -> Vec<usize> {
    let tol = 1e-9 * body_size(model, b);
    (0..model.nodes.len())
        .filter(|&i| model.body[i] == b)
        .filter(|&i| {
            scenario::polygon::locate(math::point_to_array(model.nodes[i]), region, tol)
                != scenario::polygon::Location::Outside
        })
        .collect()
}

fn body_size(model: &Model, b: usize) -> f64 {
    let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
    for (p, _) in model.nodes.iter().zip(&model.body).filter(|(_, x)| **x == b) {
        for k in 0..DIM {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (hi.x - lo.x).max(hi.y - lo.y)
}

/// The nodes a boundary entry acts on (body index `b`).
pub fn boundary_nodes(model: &Model, b: usize, bc: &Boundary) -> Vec<usize> {
    match (bc.side, &bc.region) {
        (Some(side), _) => side_nodes(model, b, side),
        (None, Some(region)) => region_nodes(model, b, region),
        (None, None) => Vec::new(),
    }
}

/// What one `boundary` rule does: the components it fixes (a prescribed velocity's are held
/// in the static stage), the nodal forces it applies (at load factor 1), and its prescribed
/// velocities (m/s, dynamic stage).
#[derive(Clone, Debug, Default)]
pub struct Rule {
    /// The nodes it acts on.
    pub nodes: Vec<usize>,
    pub fixed: Vec<FixedDof>,
    pub forces: Vec<(usize, Vector)>,
    /// Per fixed component of `fixed`, in its order: the prescribed velocity (0 for a support).
    pub velocity: Vec<f64>,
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

/// The unit inward normal of a side of a bounding box.
pub fn inward_normal(side: Side) -> Vector {
    match side {
        Side::Xmin => Vector::new(1.0, 0.0),
        Side::Xmax => Vector::new(-1.0, 0.0),
        Side::Ymin => Vector::new(0.0, 1.0),
        Side::Ymax => Vector::new(0.0, -1.0),
    }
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
    // The model's boundary edges, found only if a pressure acts on them (a sort of every
    // cell edge: a quarter of a second at 1e6 bonds).
    let edges = std::cell::OnceCell::new();
    let mut rules = Vec::with_capacity(s.boundary.len());
    let mut fixed = Vec::new();
    for bc in &s.boundary {
        let mut rule = Rule::default();
        let Some(b) = s.bodies.iter().position(|x| x.name == bc.body) else {
            rules.push(rule);
            continue;
        };
        let nodes = boundary_nodes(model, b, bc);
        match bc.condition() {
            Condition::Fix(fix) => {
                for &i in &nodes {
                    for axis in fix {
                        rule.fixed.push(FixedDof { node: i, component: if *axis == Axis::X { 0 } else { 1 } });
                        rule.velocity.push(0.0);
                    }
                }
            }
            Condition::Velocity(v) => {
                for &i in &nodes {
                    for (component, v) in v.iter().enumerate() {
                        if let Some(v) = v {
                            rule.fixed.push(FixedDof { node: i, component });
                            rule.velocity.push(*v);
                        }
                    }
                }
            }
            // Validation gives a pressure a side; without one it has no edges to act on.
            Condition::Pressure(p) => {
                if let Some(side) = bc.side {
                    let mut on = vec![false; n];
                    for &i in &nodes {
                        on[i] = true;
                    }
                    // Inward normal of the side: a compressive pressure pushes into the body.
                    let normal = inward_normal(side);
                    for &[i, j] in edges.get_or_init(|| boundary_edges(model)).iter().filter(|[i, j]| on[*i] && on[*j])
                    {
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
            }
        }
        fixed.extend_from_slice(&rule.fixed);
        rule.nodes = nodes;
        rules.push(rule);
    }
    fixed.sort();
    fixed.dedup();
    Loads { fixed, load, gravity_total, rules }
}
