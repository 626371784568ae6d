//! The options of both solvers from a scenario (docs/physics.md, section 4).

use dvib::Model;
use explicit::{DEFAULT_DT_FRACTION, ExplicitOptions, FixedDof};
use scenario::Scenario;

use crate::supports::loads;

/// The explicit time step of the scenario's `dynamic.dt`.
pub fn time_step(dt: scenario::TimeStep) -> explicit::TimeStep {
    match dt {
        scenario::TimeStep::Auto => explicit::TimeStep::Auto { fraction: DEFAULT_DT_FRACTION },
        scenario::TimeStep::Fixed(dt) => explicit::TimeStep::Fixed(dt),
    }
}

/// Explicit solver options from the scenario (the roller sides' walls need contact, which is
/// the caller's to set): time step, gravity, damping, supports and
/// pressure loads (the rules the static stage uses; gravity acts through the solver's
/// `gravity` on the lumped masses), and the initial velocities per body. Contact, initial
/// state and run options are the caller's. `after_static`: the run starts from a static state,
/// so that the pressure sides are quiet by default.
pub fn explicit_options(s: &Scenario, model: &Model, after_static: bool) -> ExplicitOptions {
    let mut o = ExplicitOptions { gravity: math::from_array(s.gravity), ..ExplicitOptions::default() };
    if let Some(d) = &s.dynamic {
        o.dt = time_step(d.dt);
        o.mass_damping = d.damping.mass;
        o.local_damping = d.damping.local;
    }
    let l = loads(s, model);
    // Every fixed component once, moving at its rule's velocity (a prescribed one wins over
    // a support of the same component).
    let mut velocity = std::collections::BTreeMap::new();
    for r in &l.rules {
        for (d, &v) in r.fixed.iter().zip(&r.velocity) {
            let e = velocity.entry((d.node, d.component)).or_insert(0.0);
            if v != 0.0 {
                *e = v;
            }
        }
    }
    o.fixed = l
        .fixed
        .iter()
        .map(|d| FixedDof {
            velocity: velocity.get(&(d.node, d.component)).copied().unwrap_or(0.0),
            ..FixedDof::fixed(d.node, d.component)
        })
        .collect();
    o.nodal_forces = l.rules.iter().flat_map(|r| r.forces.iter().copied()).collect();
    if s.bodies.iter().any(|b| b.initial_velocity.is_some()) {
        // The scenario's per-body velocity (a field is evaluated at each node's position).
        o.initial_velocity = model
            .nodes
            .iter()
            .zip(&model.body)
            .map(|(p, &b)| {
                s.bodies[b]
                    .initial_velocity
                    .as_ref()
                    .map_or(math::Vector::zeros(), |v| math::from_array(v.at(math::point_to_array(*p))))
            })
            .collect();
    }
    o.dashpots = crate::dynamic::dashpots(s, model, after_static);
    o.bond_friction = s.contact.friction;
    o.rolling_resistance = s.contact.rolling_resistance;
    if let Some(d) = &s.dynamic {
        o.balance_limit = Some(d.watchdog.energy_balance);
        o.runaway_factor = d.watchdog.runaway_factor;
    }
    o.speed_limit = crate::dynamic::speed_limit(s, model);
    o.walls = crate::dynamic::walls(s, model);
    o
}

/// Static solver options from the scenario's `static` section, `None` without one.
pub fn static_options(s: &Scenario) -> Option<statics::StaticOptions> {
    s.statics.as_ref().map(|st| statics::StaticOptions {
        load_steps: st.load_steps,
        tolerance: st.tolerance,
        max_iterations: st.max_iterations,
        line_search: Default::default(),
    })
}
