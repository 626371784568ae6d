//! Shared helpers of the solver tests: calibrated plates (`explicit::fixtures`), laws, fields.
#![allow(dead_code, unused_imports)]

use dvib::{BondLaw, BondState, Model};
pub use explicit::fixtures::{Plate, PlateMesh, nodes_where};
use explicit::{ExplicitOptions, ExplicitSolver, FixedDof, TimeStep};
pub use math::{Point, Vector};

/// E = 10 GPa, rho = 2500 kg/m^3: c0 = sqrt(E / rho) = 2000 m/s.
pub const E: f64 = 10e9;
pub const RHO: f64 = 2500.0;

pub fn c0() -> f64 {
    (E / RHO).sqrt()
}

/// A plate of `nx` x `ny` squares of side `h` with E and RHO above (plane stress, lambda 3,
/// thickness 1 m).
pub fn plate(nx: usize, ny: usize, h: f64, mesh: PlateMesh) -> Plate {
    let mut p = Plate::new(nx, ny, nx as f64 * h, ny as f64 * h).with_mesh(mesh);
    p.young = E;
    p.young_inter = E;
    p.density = RHO;
    p
}

/// Laws for material 0: slot 0 intra, slot 1 inter.
pub fn laws(beta: Option<f64>, inter: BondLaw) -> Vec<BondLaw> {
    vec![BondLaw::Elastobrittle(dvib::Elastobrittle { beta }), inter]
}

pub fn capped_inter() -> BondLaw {
    BondLaw::Exponential(dvib::Exponential { dc: 0.01, cap: Some(1.0), failure: 10.0 })
}

pub fn elastic() -> Vec<BondLaw> {
    laws(None, capped_inter())
}

/// The stable bound of a model under `laws` (built with a tiny dt that is always accepted).
pub fn bound(model: &Model, laws: &[BondLaw]) -> f64 {
    let opts = ExplicitOptions { dt: TimeStep::Fixed(1e-300), ..Default::default() };
    ExplicitSolver::new(model.clone(), laws.to_vec(), opts).unwrap().stable_dt().dt().unwrap()
}

/// A smooth deformation velocity field: v = v0 (sin(pi x / W) cos(pi y / H),
/// cos(pi x / W) sin(2 pi y / H)).
pub fn smooth_velocity(model: &Model, w: f64, h: f64, v0: f64) -> Vec<Vector> {
    use std::f64::consts::PI;
    model
        .nodes
        .iter()
        .map(|p| {
            Vector::new(
                v0 * (PI * p.x / w).sin() * (PI * p.y / h).cos(),
                v0 * (PI * p.x / w).cos() * (2.0 * PI * p.y / h).sin(),
            )
        })
        .collect()
}

/// Removes the bonds that cross the line x = `x` below y = `depth` (an edge notch).
pub fn notch(model: &mut Model, x: f64, depth: f64) {
    let nodes = model.nodes.clone();
    model.bonds.retain(|b| {
        let (p, q) = (nodes[b.nodes[0]], nodes[b.nodes[1]]);
        let (a, c) = (p[0] - x, q[0] - x);
        let crosses = a * c < 0.0 || ((a.abs() < 1e-12) != (c.abs() < 1e-12));
        !(crosses && p[1].max(q[1]) <= depth + 1e-12)
    });
}

/// Both ends of a bar of length `l` pulled apart along x at `v0` (prescribed velocities).
pub fn pull_ends(model: &Model, l: f64, v0: f64) -> Vec<FixedDof> {
    let mut fixed = Vec::new();
    for n in nodes_where(model, |p| p[0] < 1e-9) {
        fixed.push(FixedDof { node: n, component: 0, velocity: -v0 });
    }
    for n in nodes_where(model, |p| p[0] > l - 1e-9) {
        fixed.push(FixedDof { node: n, component: 0, velocity: v0 });
    }
    fixed
}

/// Connected component label per node over the bonds that are still intact.
pub fn components(model: &Model, states: &[BondState]) -> Vec<usize> {
    let n = model.nodes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for (b, s) in model.bonds.iter().zip(states) {
        if *s == BondState::Intact {
            let (a, c) = (find(&mut parent, b.nodes[0]), find(&mut parent, b.nodes[1]));
            parent[a.max(c)] = a.min(c);
        }
    }
    (0..n).map(|i| find(&mut parent, i)).collect()
}
