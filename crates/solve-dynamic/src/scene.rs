//! From a scenario and a model to the explicit solver's laws and options: bond laws per
//! material and kind, supports, pressure loads, initial velocities (PHYSICS.md section 4).

use dvib::{BondKind, BondLaw, Model};
use scenario::Scenario;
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
