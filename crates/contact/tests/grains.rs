//! Loose nodes are grains of radius d_c (docs/physics.md section 8.8): two loose nodes of
//! different pieces repel when closer than 2 d_c (or their reference distance, where that is
//! smaller), with the penalty law k_p (d - g); a pair joined by a bond of any state gets no
//! pass (the bond is its contact).

use contact::{Contact, ContactParams, pieces};
use math::{Point, Vector};

/// Three loose nodes (no cell, every node its own piece): 0 and 1 at distance `g`, node 2 far.
fn pair(g: f64, reference_gap: f64, bonded: bool, dc: f64, kp: f64) -> (f64, Vec<Vector>, usize) {
    let reference = math::points(&[[0.0, 0.0], [reference_gap, 0.0], [10.0, 0.0]]);
    let x = math::points(&[[0.0, 0.0], [g, 0.0], [10.0, 0.0]]);
    let cells: Vec<[usize; 3]> = Vec::new();
    let mut c = Contact::new(&reference, &cells, &[2.0; 3], ContactParams::new(dc, kp, 0.0)).unwrap();
    if bonded {
        c.set_bonds([[0, 1]]).unwrap();
    }
    c.set_pieces(&pieces(3, std::iter::empty()).unwrap()).unwrap();
    let mut f = vec![Vector::zeros(); 3];
    let st = c.forces(&x, &[Vector::zeros(); 3], 1e-6, &mut f).unwrap();
    (st.energy, f, st.active)
}

#[test]
fn two_loose_nodes_repel_as_grains_of_radius_dc() {
    let (dc, kp) = (0.01, 1e6);
    // Apart (reference far): the force starts at 2 d_c, k_p (2 d_c - g) on each, opposite.
    for g in [0.5 * dc, 1.2 * dc, 1.9 * dc] {
        let (e, f, n) = pair(g, 1.0, false, dc, kp);
        let want = kp * (2.0 * dc - g);
        assert_eq!(n, 1);
        assert!((f[1].x - want).abs() <= 1e-9 * want && (f[0].x + want).abs() <= 1e-9 * want, "{g}: {f:?}");
        assert!((e - 0.5 * want * want / kp).abs() <= 1e-9 * e);
        assert_eq!(f[2], Vector::zeros());
    }
    // Beyond 2 d_c nothing (the former law stopped at d_c: 1.2 d_c felt nothing).
    let (e, f, n) = pair(2.001 * dc, 1.0, false, dc, kp);
    assert_eq!((e, n), (0.0, 0));
    assert!(f.iter().all(|v| *v == Vector::zeros()));
    // A pair that started 1.5 d_c apart starts at rest: its diameter is its reference distance.
    let (e, _, n) = pair(1.5 * dc, 1.5 * dc, false, dc, kp);
    assert_eq!((e, n), (0.0, 0));
    let (_, f, _) = pair(1.0 * dc, 1.5 * dc, false, dc, kp);
    assert!((f[1].x - kp * 0.5 * dc).abs() <= 1e-9 * kp * dc);
    // Joined by a bond: no pass at any distance.
    let (e, f, n) = pair(0.5 * dc, 1.0, true, dc, kp);
    assert_eq!((e, n), (0.0, 0));
    assert!(f.iter().all(|v| *v == Vector::zeros()));
    let _ = Point::origin();
}

/// Two loose grains `g` apart (within 2 d_c), at rest, spinning at `w` with inverse moments of
/// inertia `iinv`, friction 0.5 and rolling resistance `mu_r`: the torques and the friction
/// work of the evaluation.
fn spinning_pair(g: f64, w: [f64; 2], iinv: [f64; 2], mu_r: f64, dt: f64) -> ([f64; 2], f64, Vec<Vector>) {
    let (dc, kp) = (0.01, 1e6);
    let x = math::points(&[[0.0, 0.0], [g, 0.0]]);
    let cells: Vec<[usize; 3]> = Vec::new();
    let (mut f, mut torque) = (vec![Vector::zeros(); 2], [0.0; 2]);
    let spin = contact::Spin { w: &w, iinv: &iinv, torque: &mut torque, resistance: mu_r };
    // The reference far apart, so the pair touches at 2 d_c.
    let reference = math::points(&[[0.0, 0.0], [1.0, 0.0]]);
    let mut c = Contact::new(&reference, &cells, &[2.0; 2], ContactParams::new(dc, kp, 0.5)).unwrap();
    c.set_pieces(&pieces(2, std::iter::empty()).unwrap()).unwrap();
    let st = c.forces_with_spin(&x, &[Vector::zeros(); 2], spin, dt, &mut f).unwrap();
    (torque, st.friction_work, f)
}

/// Rolling resistance (docs/physics.md section 8.9) between two loose grains turning like
/// meshed gears (`w_1 = -w_0`: their surfaces do not slide, so friction does nothing): fast,
/// the torque is the cap `mu_r r f_n` (r = g / 2, f_n = k_p (2 d_c - g)) against the relative
/// spin, opposite on the two, and the step's work its half `M w_rel dt / 2` (the trapezoid
/// rule's new half); slow, it is viscous, `eta I_eff w_rel / dt` (eta = 0.5, one contact each).
#[test]
fn rolling_resistance_opposes_the_relative_spin_capped_at_mu_r_r_f_n() {
    let (g, dc, kp, mu_r, dt) = (0.015, 0.01, 1e6, 0.3, 1e-6);
    let cap = mu_r * 0.5 * g * kp * (2.0 * dc - g);
    let (torque, work, f) = spinning_pair(g, [100.0, -100.0], [1.0, 1.0], mu_r, dt);
    assert!((torque[0] + cap).abs() <= 1e-12 * cap && (torque[1] - cap).abs() <= 1e-12 * cap, "{torque:?}, cap {cap}");
    assert!((work - 0.5 * cap * 200.0 * dt).abs() <= 1e-12 * work, "work {work}");
    assert!(f.iter().all(|v| v.y.abs() <= 1e-12 * kp * dc), "meshed gears slide: {f:?}");
    // Slow: viscous, I_eff = 1 / (iinv_0 + iinv_1) = 0.5.
    let (w, iinv) = (1e-6, [1.0, 1.0]);
    let (torque, _, _) = spinning_pair(g, [w, -w], iinv, mu_r, dt);
    let want = 0.5 * 0.5 * (2.0 * w) / dt;
    assert!(
        want < cap && (torque[0] + want).abs() <= 1e-12 * want && torque[1] == -torque[0],
        "{torque:?}, want {want}"
    );
    // Without rolling resistance, no torque where nothing slides.
    let (torque, work, _) = spinning_pair(g, [100.0, -100.0], [1.0, 1.0], 0.0, dt);
    assert!(torque.iter().all(|t| t.abs() <= 1e-12 * cap) && work.abs() <= 1e-12, "{torque:?} {work}");
}
