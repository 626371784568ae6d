//! Required test (5): an elastic frictionless bounce conserves kinetic + penalty (+ strain)
//! energy within 1 % at a dt well inside the stable bound.

mod common;
use common::*;

/// Two free elastic blocks (no gravity, nothing fixed) collide and separate; returns the
/// largest |E(t) - E0| / E0 over the run, E = kinetic + strain + penalty, and the number of
/// steps in contact.
fn bounce(angle: f64, v: Vector, factor: f64) -> (f64, usize, f64) {
    bounce_with(angle, v, Dt::Margin(factor), 1.0)
}

/// How dt is chosen: a factor of the bound with 6 k_p of contact at every node (fixed), of
/// the bound with the contact's own node stiffness (re-read at every rebuild), or of the
/// bound of the bonds alone (contact ignored).
#[derive(Clone, Copy, Debug)]
enum Dt {
    Margin(f64),
    Auto(f64),
    BondsOnly(f64),
}

/// `kfactor`: the penalty stiffness in units of the median bond stiffness (default 1).
fn bounce_with(angle: f64, v: Vector, dt: Dt, kfactor: f64) -> (f64, usize, f64) {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 16, 6, H, 0.0, Vector::new(0.0, 0.0));
    let dc = s.default_params(0.0).distance;
    let half_diag = 0.5 * 0.06 * 2f64.sqrt();
    let centre_y = 0.06 + 2.0 * dc + if angle != 0.0 { half_diag } else { 0.03 };
    s.add_block(Point::new(0.04, centre_y - 0.03), 6, 6, H, angle, v);
    let mut params = s.default_params(0.0);
    params.stiffness *= kfactor;
    let bonds_only = s.dt_bound(&[]);
    let mut sim = Sim::new(s, params, Vector::new(0.0, 0.0), if let Dt::Margin(f) = dt { f } else { 0.2 });
    match dt {
        Dt::Margin(_) => {}
        Dt::Auto(f) => sim.auto_dt = Some(f),
        Dt::BondsOnly(f) => {
            sim.dt = f * bonds_only;
            sim.auto_dt = Some(f64::NAN); // no bound check at rebuilds
        }
    }
    let e0 = sim.mechanical_energy();
    let (mut worst, mut in_contact, mut peak_penalty) = (0.0f64, 0, 0.0f64);
    // Approach (2 d_c at |v_y|), contact, and separation by another 2 d_c at least.
    let duration = 6.0 * dc / v[1].abs() + 2e-4;
    while sim.time < duration {
        if let Dt::BondsOnly(f) = dt {
            sim.dt = f * bonds_only;
        }
        sim.step();
        if sim.last.active > 0 {
            in_contact += 1;
        }
        peak_penalty = peak_penalty.max(sim.last.energy);
        worst = worst.max((sim.mechanical_energy() - e0).abs() / e0);
    }
    assert_eq!(sim.last.active, 0, "the blocks did not separate");
    println!(
        "bounce tilt {angle} v {v:?} dt {dt:?} ({:.3e} s at the end): max energy error {:.3e}, {in_contact} steps in contact, peak penalty energy {:.3e} J of {:.3e} J",
        sim.dt, worst, peak_penalty, e0
    );
    (worst, in_contact, peak_penalty)
}

#[test]
fn flat_elastic_bounce_conserves_energy() {
    let (err, steps, peak) = bounce(0.0, Vector::new(0.5, -5.0), 0.2);
    assert!(steps > 50 && peak > 0.0);
    // Tolerance 1 % (the brief); velocity Verlet on a conservative penalty should give an
    // error of order (omega dt)^2 / 8 of the oscillating part, well below it.
    assert!(err < 0.01, "energy error {err}");
}

#[test]
fn corner_first_elastic_bounce_conserves_energy() {
    // Corner impact: vertex contacts, vertex-to-edge region changes and the edge contacts
    // of the face as the block rotates, all conservative and continuous.
    let (err, steps, peak) = bounce(0.5, Vector::new(1.0, -5.0), 0.2);
    assert!(steps > 50 && peak > 0.0);
    assert!(err < 0.01, "energy error {err}");
}

#[test]
fn the_stable_bound_with_contact_stiffness_is_safe() {
    // dt follows 0.95 x the bound omega^2 <= max_i 2 (sum k_bonds + node_stiffness) / m_i,
    // re-read at every rebuild as the solver is meant to, with a penalty 10 x the default so
    // that contact dominates the stiffness of the surface nodes: the corner bounce must stay
    // stable and conserve energy (2 %: so close to the bound the error of velocity Verlet,
    // of order (omega dt)^2, is larger than at 0.2 x the bound).
    let (err, steps, _) = bounce_with(0.5, Vector::new(1.0, -5.0), Dt::Auto(0.95), 10.0);
    assert!(steps > 20);
    assert!(err < 0.02, "energy error {err} at the bound");
    // Ignoring the contact (0.95 x the bound of the bonds alone), the same run blows up, so
    // the check above can fail. (Measured while writing this test: the bound with contact
    // still holds at 1.2 x and breaks at 1.6 x, with either penalty; at the default
    // penalty, as stiff as a bond, the bonds' bound alone also holds at 0.95 x.)
    let run = std::panic::catch_unwind(|| bounce_with(0.5, Vector::new(1.0, -5.0), Dt::BondsOnly(0.95), 10.0));
    let blew_up = match run {
        Err(_) => true, // a non-finite position: the contact stage returned its error
        Ok((err, _, _)) => err.is_nan() || err >= 0.02,
    };
    assert!(blew_up, "ignoring contact stayed stable: this check could not fail");
}
