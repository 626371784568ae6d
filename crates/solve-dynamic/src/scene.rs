//! From a scenario and a model to the explicit solver's laws and options: bond laws per
//! material and kind, supports, pressure loads, initial velocities (PHYSICS.md section 4).

use dvib::{BondKind, BondLaw, Model};
use scenario::{Axis, Scenario, Side};
use solve::{law_slot, ExplicitOptions, FixedDof};

/// Contact parameters (PHYSICS.md section 5): the distance from the scenario or half the
/// median initial bond length, the penalty stiffness `stiffness_factor` times the median
/// bond stiffness, and the friction coefficient.
pub fn contact(s: &Scenario, model: &Model) -> Result<contact::ContactParams, contact::ContactError> {
    let l0: Vec<f64> = model.bonds.iter().map(|b| b.l0).collect();
    let k: Vec<f64> = model.bonds.iter().map(|b| b.stiffness).collect();
    let mut p = contact::ContactParams::from_bonds(&l0, &k, s.contact.stiffness_factor, s.contact.friction)?;
    if let Some(d) = s.contact.distance {
        p.distance = d;
        p.skin = 0.5 * d;
    }
    Ok(p)
}

/// The law of every slot `law_slot(material, kind)`, materials in sorted-name order. A
/// material without an inter-block law gets its intra law in the inter slot (no bond uses it).
pub fn laws(s: &Scenario) -> Vec<BondLaw> {
    let mut laws = Vec::with_capacity(2 * s.materials.len());
    for m in s.materials.values() {
        let intra = BondLaw::Elastobrittle { beta: m.intra.beta };
        laws.push(intra);
        laws.push(match &m.inter {
            Some(i) => BondLaw::Exponential { dc: i.b - 1.0, cap: i.compression_cap, failure: i.failure_factor },
            None => intra,
        });
    }
    debug_assert_eq!(laws.len(), law_slot(s.materials.len(), BondKind::Intra));
    laws
}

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
fn side_nodes(model: &Model, b: usize, side: Side) -> Vec<usize> {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (p, _) in model.nodes.iter().zip(&model.body).filter(|(_, x)| **x == b) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let tol = 1e-9 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let on = |p: &[f64; 2]| match side {
        Side::Xmin => (p[0] - lo[0]).abs() <= tol,
        Side::Xmax => (p[0] - hi[0]).abs() <= tol,
        Side::Ymin => (p[1] - lo[1]).abs() <= tol,
        Side::Ymax => (p[1] - hi[1]).abs() <= tol,
    };
    (0..model.nodes.len()).filter(|&i| model.body[i] == b && on(&model.nodes[i])).collect()
}

/// Solver options from the scenario: gravity, damping, supports, pressure loads (normal
/// traction times edge length times thickness, half to each node of a boundary edge on the
/// side), and initial velocities per body.
pub fn options(s: &Scenario, model: &Model) -> ExplicitOptions {
    let mut o = ExplicitOptions { gravity: s.gravity, ..ExplicitOptions::default() };
    if let Some(d) = &s.dynamic {
        o.mass_damping = d.damping.mass;
        o.local_damping = d.damping.local;
    }
    let edges = boundary_edges(model);
    for bc in &s.boundary {
        let Some(b) = s.bodies.iter().position(|x| x.name == bc.body) else { continue };
        let nodes = side_nodes(model, b, bc.side);
        if let Some(fix) = &bc.fix {
            for &i in &nodes {
                for axis in fix {
                    o.fixed.push(FixedDof::fixed(i, if *axis == Axis::X { 0 } else { 1 }));
                }
            }
        }
        if let Some(p) = bc.pressure {
            let mut on = vec![false; model.nodes.len()];
            for &i in &nodes {
                on[i] = true;
            }
            // Inward normal of the side: a compressive pressure pushes into the body.
            let n = match bc.side {
                Side::Xmin => [1.0, 0.0],
                Side::Xmax => [-1.0, 0.0],
                Side::Ymin => [0.0, 1.0],
                Side::Ymax => [0.0, -1.0],
            };
            for &[i, j] in edges.iter().filter(|[i, j]| on[*i] && on[*j]) {
                let (a, c) = (model.nodes[i], model.nodes[j]);
                let half = 0.5 * p * (c[0] - a[0]).hypot(c[1] - a[1]) * s.thickness;
                o.nodal_forces.push((i, [half * n[0], half * n[1]]));
                o.nodal_forces.push((j, [half * n[0], half * n[1]]));
            }
        }
    }
    // Several rules may fix the same component (a corner on two sides): keep one entry.
    o.fixed.sort_by_key(|d| (d.node, d.component));
    o.fixed.dedup_by_key(|d| (d.node, d.component));
    if s.bodies.iter().any(|b| b.initial_velocity.is_some()) {
        o.initial_velocity = model.body.iter().map(|&b| s.bodies[b].initial_velocity.unwrap_or([0.0; 2])).collect();
    }
    o
}
