//! From a scenario and a model to the explicit solver's laws and options: bond laws per
//! material and kind, supports, pressure loads, initial velocities (PHYSICS.md section 4).

use dvib::{BondKind, BondLaw, Model};
use scenario::Scenario;
use solve::{ExplicitOptions, FixedDof, law_slot};

/// Contact parameters (PHYSICS.md section 5): the distance from the scenario or half the
/// median initial bond length of the finest body, the penalty stiffness `stiffness_factor`
/// times the median bond stiffness, and the friction coefficient.
///
/// The finest body sets the default distance, as the scenario's start-gap check assumes
/// (half the smallest mesh size): with the median over all bonds, a fine flyer 1.5 mm above
/// a coarse target started inside the coarse bonds' contact distance, and the penalty
/// energy released at t = 0 ran away.
pub fn contact(s: &Scenario, model: &Model) -> Result<contact::ContactParams, contact::ContactError> {
    let k: Vec<f64> = model.bonds.iter().map(|b| b.stiffness).collect();
    let mut by_body: Vec<Vec<f64>> = vec![Vec::new(); s.bodies.len().max(1)];
    for b in &model.bonds {
        let body = model.body.get(b.nodes[0]).copied().unwrap_or(0).min(by_body.len() - 1);
        by_body[body].push(b.l0);
    }
    let finest = by_body.iter().filter(|l| !l.is_empty()).min_by(|a, b| median(a).total_cmp(&median(b)));
    let all: Vec<f64> = model.bonds.iter().map(|b| b.l0).collect();
    let mut p =
        contact::ContactParams::from_bonds(finest.unwrap_or(&all), &k, s.contact.stiffness_factor, s.contact.friction)?;
    if let Some(d) = s.contact.distance {
        p.distance = d;
        p.skin = 0.5 * d;
    }
    Ok(p)
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Bodies must start farther apart than the contact distance the solver uses (the scenario
/// checked half the smallest mesh size, an estimate before the mesh existed): a pair that
/// starts inside it would be pushed apart by penalty energy from nothing.
pub fn check_start_gaps(s: &Scenario, distance: f64) -> Result<(), String> {
    for (i, a) in s.bodies.iter().enumerate() {
        for b in &s.bodies[i + 1..] {
            let d = scenario::polygon::outline_distance(&a.polygon, &b.polygon);
            if d <= distance {
                return Err(format!(
                    "body '{}' starts {d:.3e} m from body '{}', within the contact distance {distance:.3e} m \
                     (half the median bond length of the finest body): move the bodies apart or set contact.distance",
                    b.name, a.name
                ));
            }
        }
    }
    Ok(())
}

/// The law of every slot `law_slot(material, kind)` (see the `loads` crate).
pub fn laws(s: &Scenario) -> Vec<BondLaw> {
    let laws = loads::laws(s);
    debug_assert_eq!(laws.len(), law_slot(s.materials.len(), BondKind::Intra));
    laws
}

/// Solver options from the scenario: gravity, damping, supports and pressure loads (the
/// `loads` crate's rules), and initial velocities per body.
pub fn options(s: &Scenario, model: &Model) -> ExplicitOptions {
    let mut o = ExplicitOptions { gravity: s.gravity, ..ExplicitOptions::default() };
    if let Some(d) = &s.dynamic {
        o.mass_damping = d.damping.mass;
        o.local_damping = d.damping.local;
    }
    // Supports and pressures by the rules the static stage uses; gravity acts through the
    // solver's `gravity` on the lumped masses.
    let l = loads::loads(s, model);
    o.fixed = l.fixed.iter().map(|d| FixedDof::fixed(d.node, d.component)).collect();
    o.nodal_forces = l.rules.iter().flat_map(|r| r.forces.iter().copied()).collect();
    if s.bodies.iter().any(|b| b.initial_velocity.is_some()) {
        o.initial_velocity = model.body.iter().map(|&b| s.bodies[b].initial_velocity.unwrap_or([0.0; 2])).collect();
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bodies_inside_the_contact_distance_are_refused_with_the_gap() {
        // tests/scenes/small-impact.json: the flyer starts 2.5 mm above the target.
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/scenes/small-impact.json"))
                .unwrap();
        let s = scenario::parse(&text).unwrap();
        assert!(check_start_gaps(&s, 0.0024).is_ok());
        let e = check_start_gaps(&s, 0.0026).unwrap_err();
        assert!(e.contains("2.500e-3 m") && e.contains("contact distance 2.600e-3 m"), "{e}");
    }
}
