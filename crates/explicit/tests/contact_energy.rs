//! Energy conservation of two undamped, unbroken elastic bodies colliding through contact
//! (docs/physics.md, sections 4-5): kinetic + strain + contact - external work must stay within
//! 0.5 % of its initial value over the collision at 0.9 of the stable bound (the bound with
//! the contact stiffness, which the automatic dt follows down at every rebuild).
//!
//! Regressions:
//! - A flyer whose bottom nodes lie exactly above the target's top nodes (structured meshes
//!   of equal size) gained energy in the first contact, however small dt: whether a matched
//!   pair counted as node-to-node contact, and how often, depended on the sign of a tiny
//!   curvature of each face there, so the penalty energy jumped by a whole contact while the
//!   nodes were well inside d_c (the contact force was not conservative).
//! - When a rebuild of the contact list lowered the automatic dt, the new dt was applied
//!   to the closing half kick of a step that had drifted with the old one.

mod common;
use common::*;
use dvib::Model;
use explicit::{ExplicitOptions, ExplicitSolver, TimeStep};

/// Appends `b` to `a` as body 1 (node, cell and bond indices shifted, tags renumbered).
fn merge(mut a: Model, b: Model) -> Model {
    let (n0, c0) = (a.nodes.len(), a.cells.len());
    a.nodes.extend(&b.nodes);
    a.mass.extend(&b.mass);
    a.block.extend(&b.block);
    a.body.extend(b.body.iter().map(|_| 1));
    a.node_tags = (1..=a.nodes.len()).collect();
    for mut c in b.cells {
        c.nodes.iter_mut().for_each(|i| *i += n0);
        c.tag += c0;
        c.body = 1;
        a.cells.push(c);
    }
    for mut bd in b.bonds {
        bd.nodes.iter_mut().for_each(|i| *i += n0);
        bd.cell += c0;
        a.bonds.push(bd);
    }
    a
}

struct Impact {
    /// Largest |E(t) - E0| / E0 over the run.
    error: f64,
    /// Records (one per 10 steps) with an active contact.
    in_contact: usize,
    /// Steps taken.
    steps: u64,
    /// dt at the end (s).
    dt_end: f64,
}

/// An 8 x 8 flyer of squares of side h = 1 cm, its lower left corner at (`x0`, target top +
/// `gap_factor` d_c), at `speed` (m/s) downwards onto a 24 x 12 target at rest; both linear
/// elastic (E = 10 GPa, rho = 2500 kg/m^3), right-triangle meshes, no friction, default
/// contact (d_c = h / 2, k_p = the median bond stiffness), dt automatic at `fraction` of the
/// bound. Runs until well after separation.
fn impact(x0: f64, gap_factor: f64, speed: f64, fraction: f64) -> Impact {
    let h = 0.01;
    let (tx, ty, fx, fy) = (24, 12, 8, 8);
    let target = plate(tx, ty, h, PlateMesh::RightTriangle).build();
    let mut flyer_plate = plate(fx, fy, h, PlateMesh::RightTriangle);
    let dc_guess = 0.5 * h;
    flyer_plate.origin = Point::new(x0, ty as f64 * h + gap_factor * dc_guess);
    let flyer = flyer_plate.build();
    let n_target = target.nodes.len();
    let model = merge(target, flyer);
    let l0: Vec<f64> = model.bonds.iter().map(|b| b.l0).collect();
    let k: Vec<f64> = model.bonds.iter().map(|b| b.stiffness).collect();
    let params = contact::ContactParams::from_bonds(&l0, &k, 1.0, 0.0).unwrap();
    assert!((params.distance - dc_guess).abs() < 1e-12 * h);
    let v: Vec<Vector> =
        (0..model.nodes.len()).map(|i| if i < n_target { Vector::zeros() } else { Vector::new(0.0, -speed) }).collect();
    let opts = ExplicitOptions {
        dt: TimeStep::Auto { fraction },
        initial_velocity: v,
        contact: Some(params),
        ..Default::default()
    };
    let mut s = ExplicitSolver::new(model, elastic(), opts).unwrap();
    let e0 = s.energies().total();
    // Time to close the gap to d_c, plus the contact (a few wave transits of the flyer),
    // plus as long again after separation.
    let approach = (gap_factor - 1.0) * dc_guess / speed;
    let duration = approach + 40.0 * fy as f64 * h / c0();
    let (mut error, mut in_contact) = (0.0f64, 0);
    while s.time() < duration {
        s.run(10).unwrap();
        let r = s.record().unwrap();
        let total = r.kinetic + r.strain + r.contact + r.dissipated - r.external_work;
        error = error.max((total - e0).abs() / e0);
        if r.contact > 0.0 {
            in_contact += 1;
        }
        assert_eq!((r.broken_intra, r.failed_inter), (0, 0));
    }
    let last = s.history().last().unwrap();
    assert_eq!(last.contact, 0.0, "the bodies did not separate");
    Impact { error, in_contact, steps: s.steps(), dt_end: s.dt() }
}

#[test]
fn elastic_impact_through_contact_conserves_energy() {
    // Matched meshes (flyer nodes exactly above target nodes), and offset by a third and by
    // a half of a cell; 25 m/s as in the impact pipeline; three gaps, so that the bottom
    // face reaches d_c at different phases of a step.
    //
    // What is left at 0.9 of the bound is second order in dt: mostly the kink of the penalty
    // force at g = d_c, crossed by a whole flat face within one step (0.5 k_p s (1 - s)
    // (v dt)^2 per node, s the phase), a loss that the separation only partly gives back.
    // Its share of the energy scales as (contact nodes / flyer mass) k_p dt^2, independent
    // of the speed: up to 0.4 % for this 8 x 8 flyer (up to 0.9 % for an 8 x 4 one).
    // Before the fix: up to 1.7 % (aligned), and 0.7 % at h / 2 (a dt lowered mid-step).
    let h = 0.01;
    let mut worst = 0.0f64;
    for (x0, what) in [(0.08, "aligned"), (0.08 + h / 3.0, "offset h/3"), (0.08 + h / 2.0, "offset h/2")] {
        for gap in [1.3, 1.5, 1.7] {
            let r = impact(x0, gap, 25.0, 0.9);
            println!(
                "{what}, gap {gap} d_c: max relative energy error {:.3e} over {} steps (dt {:.3e} s at the end), {} records in contact",
                r.error, r.steps, r.dt_end, r.in_contact
            );
            assert!(r.in_contact >= 3, "{what}: the collision was not resolved ({} records)", r.in_contact);
            assert!(r.error < 5e-3, "{what}, gap {gap} d_c: energy error {:.3e} over the collision", r.error);
            worst = worst.max(r.error);
        }
    }
    println!("worst {worst:.3e}");
}
