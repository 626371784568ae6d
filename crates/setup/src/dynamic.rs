//! What only the dynamic stage adds to a scene's loads (docs/physics.md, section 8): the quiet
//! boundaries' dashpots, and the watchdog's limits.

use dvib::Model;
use math::Vector;
use scenario::{Plane, Scenario};

use crate::supports::{boundary_edges, boundary_nodes};

/// The P- and S-wave speeds (m/s) of a DVIB lattice of Young's modulus `e` (Pa) and density
/// `rho` (kg/m^3). Its Poisson's ratio is fixed by the plane condition (1/3 in plane stress,
/// 1/4 in plane strain), so that `c_p^2 = 9 E / (8 rho)`, `c_s^2 = 3 E / (8 rho)` (plane
/// stress) and `c_p^2 = 1.2 E / rho`, `c_s^2 = 0.4 E / rho` (plane strain).
pub fn wave_speeds(plane: Plane, e: f64, rho: f64) -> (f64, f64) {
    let (p, s) = match plane {
        Plane::Stress => (9.0 / 8.0, 3.0 / 8.0),
        Plane::Strain => (1.2, 0.4),
    };
    ((p * e / rho).sqrt(), (s * e / rho).sqrt())
}

/// The dashpots of the scene's quiet sides (Lysmer and Kuhlemeyer): per node of a pressure
/// side that is quiet ([`scenario::Boundary::is_quiet`], `after_static`: the dynamic stage
/// follows a static one), `rho c_p A` normal to the side and `rho c_s A` along it (N s/m),
/// `A` the node's share of the side's boundary edges times the thickness; `rho`, `c_p`, `c_s`
/// of the material of the cell each edge belongs to (a side may cross zones). A corner on two
/// quiet sides gets both.
pub fn dashpots(s: &Scenario, model: &Model, after_static: bool) -> Vec<(usize, Vector)> {
    if !s.boundary.iter().any(|bc| bc.is_quiet(after_static)) {
        return Vec::new();
    }
    let materials: Vec<&scenario::Material> = s.materials.values().collect();
    // The cell of each boundary edge (an edge of one cell only).
    let mut owner = std::collections::HashMap::new();
    for [i, j] in boundary_edges(model) {
        owner.insert([i, j], usize::MAX);
    }
    for c in &model.cells {
        let n = c.nodes.len();
        for a in 0..n {
            let (i, j) = (c.nodes[a], c.nodes[(a + 1) % n]);
            if let Some(m) = owner.get_mut(&[i.min(j), i.max(j)]) {
                *m = c.material;
            }
        }
    }
    let mut edges: Vec<([usize; 2], usize)> = owner.into_iter().collect();
    edges.sort_unstable();
    let mut out = Vec::new();
    for bc in s.boundary.iter().filter(|bc| bc.is_quiet(after_static)) {
        let (Some(b), Some(side)) = (s.bodies.iter().position(|x| x.name == bc.body), bc.side) else { continue };
        let mut on = vec![false; model.nodes.len()];
        for i in boundary_nodes(model, b, bc) {
            on[i] = true;
        }
        for &([i, j], material) in edges.iter().filter(|([i, j], _)| on[*i] && on[*j]) {
            let Some(m) = materials.get(material) else { continue };
            let (cp, cs) = wave_speeds(s.plane, m.intra.e, m.density);
            let mut coefficient = Vector::repeat(m.density * cs);
            coefficient[side.normal_axis()] = m.density * cp;
            let half = 0.5 * (model.nodes[j] - model.nodes[i]).norm() * s.thickness;
            out.push((i, half * coefficient));
            out.push((j, half * coefficient));
        }
    }
    out
}

/// The roller sides as walls (docs/physics.md, section 8.1): a side whose normal component is
/// held (`fix` with the side's axis) is also a frictionless wall at the side's coordinate for
/// every node of the model that reaches it later.
pub fn walls(s: &Scenario, model: &Model) -> Vec<explicit::Wall> {
    let mut out: Vec<explicit::Wall> = Vec::new();
    for bc in &s.boundary {
        let (Some(side), Some(fix)) = (bc.side, &bc.fix) else { continue };
        let axis = side.normal_axis();
        if !fix.iter().any(|a| (*a == scenario::Axis::X) == (axis == 0)) {
            continue;
        }
        let Some(b) = s.bodies.iter().position(|x| x.name == bc.body) else { continue };
        let nodes = crate::supports::side_nodes(model, b, side);
        let Some(&first) = nodes.first() else { continue };
        let position = model.nodes[first][axis];
        let inward = crate::supports::inward_normal(side)[axis];
        let wall = explicit::Wall { axis, position, inward };
        if !out.contains(&wall) {
            out.push(wall);
        }
    }
    out
}

/// How many times the largest speed the scene explains the watchdog's default speed limit is.
pub const SPEED_MARGIN: f64 = 3.0;

/// The largest node speed (m/s) the scene explains: its initial and prescribed velocities,
/// the free fall over the height of the model, the particle velocity `sigma / (rho c_p)` of its
/// largest boundary pressure in its softest material, and that of each material's intra-block
/// strength (`tensile_strength`, or `E (beta - 1)`: what a crack releases); `None` when all are zero.
pub fn explained_speed(s: &Scenario, model: &Model) -> Option<f64> {
    let mut v: f64 = 0.0;
    for (i, p) in model.nodes.iter().enumerate() {
        if let Some(iv) = model.body.get(i).and_then(|&b| s.bodies.get(b)).and_then(|b| b.initial_velocity.as_ref()) {
            let u = iv.at(math::point_to_array(*p));
            v = v.max(u[0].hypot(u[1]));
        }
    }
    for bc in &s.boundary {
        if let Some(u) = bc.velocity {
            v = v.max(u[0].unwrap_or(0.0).hypot(u[1].unwrap_or(0.0)));
        }
    }
    let (lo, hi) =
        model.nodes.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.y), hi.max(p.y)));
    let g = s.gravity[0].hypot(s.gravity[1]);
    if hi > lo {
        v = v.max((2.0 * g * (hi - lo)).sqrt());
    }
    let pressure = s.boundary.iter().filter_map(|bc| bc.pressure).fold(0.0f64, |a, p| a.max(p.abs()));
    let impedance = s
        .materials
        .values()
        .map(|m| m.density * wave_speeds(s.plane, m.intra.e, m.density).0)
        .fold(f64::INFINITY, f64::min);
    if pressure > 0.0 && impedance.is_finite() {
        v = v.max(pressure / impedance);
    }
    for m in s.materials.values() {
        let c = wave_speeds(s.plane, m.intra.e, m.density).0;
        let strength = match (m.intra.softening(), m.intra.beta()) {
            (Some(f), _) => f.tensile_strength,
            (None, Some(beta)) => m.intra.e * (beta - 1.0),
            (None, None) => 0.0,
        };
        v = v.max(strength / (m.density * c));
    }
    (v > 0.0).then_some(v)
}

/// The watchdog's speed limit: `dynamic.watchdog.speed`, or [`SPEED_MARGIN`] times the
/// [`explained_speed`].
pub fn speed_limit(s: &Scenario, model: &Model) -> Option<f64> {
    let given = s.dynamic.as_ref().and_then(|d| d.watchdog.speed);
    given.or_else(|| explained_speed(s, model).map(|v| SPEED_MARGIN * v))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lattice's wave speeds are the continuum's at its Poisson's ratio:
    /// `c_p^2 = E / (rho (1 - nu^2))`, `c_s^2 = E / (2 rho (1 + nu))` in plane stress (nu = 1/3),
    /// `c_p^2 = E (1 - nu) / (rho (1 + nu) (1 - 2 nu))`, same `c_s` form, in plane strain (1/4).
    #[test]
    fn the_wave_speeds_are_the_continuum_ones_at_the_lattice_poisson_ratio() {
        let (e, rho) = (30e9, 2600.0);
        let (cp, cs) = wave_speeds(Plane::Stress, e, rho);
        let nu: f64 = 1.0 / 3.0;
        assert!((cp * cp - e / (rho * (1.0 - nu * nu))).abs() < 1e-9 * cp * cp);
        assert!((cs * cs - e / (2.0 * rho * (1.0 + nu))).abs() < 1e-9 * cs * cs);
        let (cp, cs) = wave_speeds(Plane::Strain, e, rho);
        let nu: f64 = 0.25;
        assert!((cp * cp - e * (1.0 - nu) / (rho * (1.0 + nu) * (1.0 - 2.0 * nu))).abs() < 1e-9 * cp * cp);
        assert!((cs * cs - e / (2.0 * rho * (1.0 + nu))).abs() < 1e-9 * cs * cs);
    }
}
