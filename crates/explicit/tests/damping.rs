//! (g) Gravity on a free plate; damping brings a plate to rest with its energy accounted.

mod common;
use common::*;
use explicit::{ExplicitOptions, ExplicitSolver, TimeStep};

/// A free plate under gravity falls as a rigid body: every node feels m g and no bond
/// strains, so the centroid moves by g t^2 / 2 and its velocity is g t. Velocity Verlet is
/// exact for constant acceleration, so the only error is round-off: 1e-9 relative.
#[test]
fn free_plate_centroid_accelerates_at_g() {
    let model = plate(20, 10, 0.05, PlateMesh::CrissCross).build();
    let mass: Vec<f64> = model.mass.clone();
    let m_total: f64 = mass.iter().sum();
    let laws = elastic();
    let b = bound(&model, &laws);
    let g = Vector::new(1.5, -9.81);
    let opts = ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), gravity: g, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    s.run(2000).unwrap();
    let t = s.time();
    let (u, v) = (s.displacements(), s.velocities());
    for c in 0..2 {
        let uc: f64 = u.iter().zip(&mass).map(|(u, m)| u[c] * m).sum::<f64>() / m_total;
        let vc: f64 = v.iter().zip(&mass).map(|(v, m)| v[c] * m).sum::<f64>() / m_total;
        let (ue, ve) = (0.5 * g[c] * t * t, g[c] * t);
        println!("component {c}: centroid u {uc:e} (g t^2/2 = {ue:e}), v {vc:e} (g t = {ve:e})");
        assert!((uc / ue - 1.0).abs() < 1e-9 && (vc / ve - 1.0).abs() < 1e-9);
    }
    // Energy: kinetic = work of gravity (no strain, no dissipation), to 1e-9.
    let e = s.energies();
    assert!(e.strain < 1e-9 * e.kinetic);
    assert!((e.total()).abs() < 1e-9 * e.kinetic, "balance {e:?}");
}

/// A "breathing" velocity field (zero linear and angular momentum) in a free plate. With local
/// damping alpha = 0.7 the kinetic energy drops below 1e-6 of its initial value within 3000
/// steps (about 25 oscillation periods), and kinetic + strain + damping dissipation equals the
/// initial energy to 0.5 % throughout (the Verlet fluctuation, as in the undamped test; the
/// damping maps themselves are accounted exactly).
#[test]
fn local_damping_brings_a_plate_to_rest() {
    let model = plate(20, 20, 0.05, PlateMesh::RightTriangle).build();
    let v: Vec<Vector> = model.nodes.iter().map(|p| Vector::new(p.x - 0.5, p.y - 0.5)).collect();
    let laws = elastic();
    let b = bound(&model, &laws);
    let opts =
        ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), local_damping: 0.7, initial_velocity: v, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let e0 = s.energies();
    let mut worst: f64 = 0.0;
    for _ in 0..30 {
        s.run(100).unwrap();
        let e = s.energies();
        worst = worst.max((e.total() - e0.total()).abs() / e0.total());
    }
    let e = s.energies();
    println!(
        "local damping: kinetic {:.3e} of initial after 3000 steps; balance error {worst:.3e}; dissipated {:.4} of initial",
        e.kinetic / e0.kinetic,
        e.damping / e0.total()
    );
    assert!(e.kinetic < 1e-6 * e0.kinetic, "not at rest: {}", e.kinetic / e0.kinetic);
    assert!(worst < 5e-3);
    assert!(e.damping > 0.5 * e0.total());
}

/// Mass-proportional damping C = a M. For a rigid translation (no bond forces) the velocity
/// decays as exp(-a t) to round-off (the map is the exact solution), and the dissipation
/// accounted (the trapezoid work of the damping force) matches the kinetic energy lost to
/// O((a dt)^2) per step: 1e-4 allowed, 8e-6 measured. On a vibrating 30 x 30 plate the balance
/// closes to 0.5 % (the undamped Verlet fluctuation of this plate is 0.15 %; on a 10 x 10 plate
/// it is 1.5 %, which is why the finer plate is used).
#[test]
fn mass_damping_decays_and_is_accounted() {
    let laws = elastic();
    let a = 300.0;
    let model = plate(10, 10, 0.1, PlateMesh::RightTriangle).build();
    let b = bound(&model, &laws);
    let v = vec![Vector::new(2.0, -1.0); model.nodes.len()];
    let opts =
        ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), mass_damping: a, initial_velocity: v, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws.clone(), opts).unwrap();
    s.run(500).unwrap();
    let decay = (-a * s.time()).exp();
    for vel in s.velocities() {
        assert!((vel[0] / (2.0 * decay) - 1.0).abs() < 1e-9 && (vel[1] / (-decay) - 1.0).abs() < 1e-9);
    }
    let e = s.energies();
    let ke0 = s.history()[0].kinetic;
    println!(
        "rigid decay: kinetic {:.3e} of initial, balance error {:.3e}",
        e.kinetic / ke0,
        (e.total() - ke0).abs() / ke0
    );
    assert!((e.total() - ke0).abs() < 1e-4 * ke0);

    let model = plate(30, 30, 1.0 / 30.0, PlateMesh::RightTriangle).build();
    let b = bound(&model, &laws);
    let v = smooth_velocity(&model, 1.0, 1.0, 1.0);
    let opts =
        ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), mass_damping: a, initial_velocity: v, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let e0 = s.energies().total();
    let mut worst: f64 = 0.0;
    for _ in 0..40 {
        s.run(100).unwrap();
        worst = worst.max((s.energies().total() - e0).abs() / e0);
    }
    let e = s.energies();
    println!(
        "mass damping: dissipated {:.4} of initial, kinetic {:.2e} of initial, balance error {worst:.3e}",
        e.damping / e0,
        e.kinetic / e0
    );
    assert!(e.damping > 0.9 * e0 && worst < 5e-3);
}

/// Fixed supports: a plate hanging from its top edge under gravity (rollers on y there)
/// settles with local damping; the reactions balance the weight and do no work.
#[test]
fn hanging_plate_reactions_balance_the_weight() {
    let model = plate(10, 10, 0.1, PlateMesh::CrissCross).build();
    let weight: f64 = model.mass.iter().sum::<f64>() * 9.81;
    let top = nodes_where(&model, |p| p[1] > 1.0 - 1e-9);
    let mut fixed: Vec<_> = top.iter().map(|&n| explicit::FixedDof::fixed(n, 1)).collect();
    fixed.push(explicit::FixedDof::fixed(top[0], 0));
    let laws = elastic();
    let b = bound(&model, &laws);
    let opts = ExplicitOptions {
        dt: TimeStep::Fixed(0.9 * b),
        gravity: Vector::new(0.0, -9.81),
        local_damping: 0.8,
        fixed,
        ..Default::default()
    };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    s.run(5000).unwrap();
    let f = s.nodal_forces();
    let reaction: f64 = top.iter().map(|&n| -f[n][1]).sum();
    let e = s.energies();
    println!("hanging plate: reactions {reaction:.6e} N vs weight {weight:.6e} N; kinetic {:.2e} J", e.kinetic);
    assert!((reaction / weight - 1.0).abs() < 1e-6);
    assert_eq!(e.reaction_work, 0.0);
    // Work of gravity = strain + dissipated (at rest), within the balance tolerance.
    assert!((e.total()).abs() < 5e-3 * e.load_work);
}
