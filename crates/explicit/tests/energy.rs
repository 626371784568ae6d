//! (a) Energy conservation of undamped, unbroken explicit runs.

mod common;
use common::*;
use explicit::{ExplicitOptions, ExplicitSolver, TimeStep};

/// A 30 x 30 plate (1 m, h = 3.3 cm) with a smooth initial velocity field, no loads, no
/// damping, linear elastic bonds: kinetic + strain - external work (= 0) must stay within
/// 0.5 % of its initial value over 1e4 steps at 0.9 of the stable bound.
///
/// Why 0.5 % is a meaningful bound: velocity Verlet conserves a shadow energy; the energy it
/// reports oscillates around it by about (omega dt)^2 / 4 of the energy in a mode of
/// frequency omega, with no drift. The field excites the lowest modes, omega dt ~ 0.1 here,
/// so the expected fluctuation is ~0.1-0.2 %; a force that is not the gradient of the strain
/// energy (a wrong factor or sign), a non-symplectic update or a lost half kick drifts by far
/// more than 0.5 % over 1e4 steps (tens of oscillation periods).
#[test]
fn undamped_plate_conserves_energy_over_1e4_steps() {
    for mesh in [PlateMesh::RightTriangle, PlateMesh::CrissCross] {
        let model = plate(30, 30, 1.0 / 30.0, mesh).build();
        let laws = elastic();
        let b = bound(&model, &laws);
        let v = smooth_velocity(&model, 1.0, 1.0, 1.0);
        let opts = ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), initial_velocity: v, ..Default::default() };
        let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
        let e0 = s.energies();
        // Unstrained at the start, up to the round-off of l = |x_j - x_i| against l0.
        assert!(e0.kinetic > 0.0 && e0.strain.abs() < 1e-12 * e0.kinetic);
        let mut drift: f64 = 0.0;
        let mut max_strain: f64 = 0.0;
        for _ in 0..100 {
            s.run(100).unwrap();
            let r = s.record().unwrap();
            let total = r.kinetic + r.strain + r.contact + r.dissipated - r.external_work;
            drift = drift.max((total - e0.total()).abs() / e0.total());
            max_strain = max_strain.max(r.strain);
        }
        assert_eq!(s.steps(), 10_000);
        println!("{mesh:?}: max relative energy error {drift:.3e} over 1e4 steps at 0.9 dt_stable");
        assert!(drift < 5e-3, "{mesh:?}: energy drift {drift}");
        // The run did exchange kinetic and strain energy (the test is not vacuous).
        assert!(max_strain > 0.2 * e0.kinetic, "{mesh:?}: strain energy only reached {max_strain}");
        let last = s.history().last().unwrap();
        assert_eq!((last.broken_intra, last.failed_inter, last.dissipated), (0, 0, 0.0));
    }
}

/// With a capped inter-block law across two block boundaries the same holds (the exponential
/// branch in tension and the cap in compression are conservative too).
#[test]
fn plate_with_inter_block_bonds_conserves_energy() {
    let mut p = plate(30, 30, 1.0 / 30.0, PlateMesh::RightTriangle);
    p.block_splits_x = vec![0.34, 0.67];
    let model = p.build();
    let s_model_kinds: Vec<_> = model.bonds.iter().map(|b| b.kind).collect();
    assert!(s_model_kinds.contains(&dvib::BondKind::Inter));
    // dc = 3e-4, failure far away: the field (v0 = 0.3 m/s: strains ~ v0 / c = 1.5e-4) takes the inter bonds
    // through the force peak and into the compression cap.
    let (dc, cap) = (3e-4, 0.25);
    let laws = laws(None, dvib::BondLaw::Exponential(dvib::Exponential { dc, cap: Some(cap), failure: 1e6 }));
    let b = bound(&model, &laws);
    let v = smooth_velocity(&model, 1.0, 1.0, 0.3);
    let opts = ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), initial_velocity: v, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let e0 = s.energies().total();
    let kinds: Vec<_> = s_model_kinds;
    let mut drift: f64 = 0.0;
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for _ in 0..50 {
        s.run(100).unwrap();
        drift = drift.max((s.energies().total() - e0).abs() / e0);
        for (d, k) in s.bond_strains().iter().zip(&kinds) {
            if *k == dvib::BondKind::Inter {
                lo = lo.min(d / dc);
                hi = hi.max(d / dc);
            }
        }
    }
    assert!(hi > 1.0 && lo < -cap, "the inter bonds must pass the peak and the cap: {lo} .. {hi}");
    println!("inter-block plate: max relative energy error {drift:.3e}; inter strain range {lo:.2} dc .. {hi:.2} dc");
    assert!(drift < 5e-3, "energy drift {drift}");
}
