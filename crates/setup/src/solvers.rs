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

/// Explicit solver options from the scenario: time step, gravity, damping, supports and
/// pressure loads (the rules the static stage uses; gravity acts through the solver's
/// `gravity` on the lumped masses), and the initial velocities per body. Contact, initial
/// state and run options are the caller's.
pub fn explicit_options(s: &Scenario, model: &Model) -> ExplicitOptions {
    let mut o = ExplicitOptions { gravity: math::from_array(s.gravity), ..ExplicitOptions::default() };
    if let Some(d) = &s.dynamic {
        o.dt = time_step(d.dt);
        o.mass_damping = d.damping.mass;
        o.local_damping = d.damping.local;
    }
    let l = loads(s, model);
    o.fixed = l.fixed.iter().map(|d| FixedDof::fixed(d.node, d.component)).collect();
    o.nodal_forces = l.rules.iter().flat_map(|r| r.forces.iter().copied()).collect();
    if s.bodies.iter().any(|b| b.initial_velocity.is_some()) {
        // The scenario's per-body velocity, from its file format.
        let velocity = |b: usize| s.bodies[b].initial_velocity.map_or(math::Vector::zeros(), math::from_array);
        o.initial_velocity = model.body.iter().map(|&b| velocity(b)).collect();
    }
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
