//! (c) Energy balance with fracture; (d) beta = null never breaks.

mod common;
use common::*;
use dvib::{BondKind, BondLaw, BondState};
use explicit::{ExplicitOptions, ExplicitSolver, TimeStep};

struct PullResult {
    /// max over the run of |balance error| / max |external work|.
    rel_error: f64,
    broken: u64,
    fracture: f64,
    /// Distance of the nearest broken bond from the notch tip at the end (m).
    break_from_tip: f64,
}

/// A 60 x 6 bar (h = 1 cm) with an edge notch two cells deep at mid-length, pulled apart at
/// 1 m/s at both ends for 2 ms: a crack runs from the notch tip (and the stress waves break
/// bonds elsewhere too).
fn pull(mesh: PlateMesh, fraction: f64) -> PullResult {
    let (nx, ny, h) = (60usize, 6usize, 0.01);
    let l = nx as f64 * h;
    let mut model = plate(nx, ny, h, mesh).build();
    notch(&mut model, l / 2.0, 2.0 * h);
    let laws = laws(Some(1.001), capped_inter());
    let b = bound(&model, &laws);
    let fixed = pull_ends(&model, l, 1.0);
    let kept = model.clone();
    let opts = ExplicitOptions { dt: TimeStep::Fixed(fraction * b), fixed, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let e0 = s.energies().total();
    let (mut err, mut work): (f64, f64) = (0.0, 0.0);
    while s.time() < 2e-3 {
        s.step().unwrap();
        let e = s.energies();
        err = err.max((e.total() - e0).abs());
        work = work.max(e.external_work().abs());
    }
    let e = s.energies();
    let tip = [l / 2.0, 2.0 * h];
    let mut break_from_tip = f64::INFINITY;
    for (bond, st) in kept.bonds.iter().zip(s.bond_states()) {
        if st != BondState::Intact {
            let (p, q) = (kept.nodes[bond.nodes[0]], kept.nodes[bond.nodes[1]]);
            let m = [(p[0] + q[0]) / 2.0 - tip[0], (p[1] + q[1]) / 2.0 - tip[1]];
            break_from_tip = break_from_tip.min((m[0] * m[0] + m[1] * m[1]).sqrt());
        }
    }
    PullResult { rel_error: err / work, broken: e.broken_intra, fracture: e.fracture, break_from_tip }
}

/// The balance kinetic + strain + dissipated - external work (reactions of the pulled ends,
/// trapezoid rule) closes to 2 % of the external work at 0.9 of the stable bound, and the
/// error shrinks when dt is halved.
///
/// Tolerances: a bond that breaks between two steps is charged what the integrator took out
/// of the mechanical energy (its energy at the start of the step plus the trapezoid work on
/// it), so the balance error is of second order: measured 0.36 % (right triangles) and
/// 0.35 % (criss-cross) at 0.9 dt_stable, 0.07 % and 0.06 % at half that. 2 % is the brief's
/// bound; requiring the halved step to cut the error by at least 2 (second order gives ~4-5
/// here, first order 2) checks convergence. Charging the energy at the first strain past the
/// limit instead would leave a first-order error of several percent here.
#[test]
fn pulled_notched_bar_energy_balance_closes_and_converges() {
    for mesh in [PlateMesh::RightTriangle, PlateMesh::CrissCross] {
        let full = pull(mesh, 0.9);
        let half = pull(mesh, 0.45);
        println!(
            "{mesh:?}: balance error {:.3} % at 0.9 dt_stable, {:.3} % at 0.45; broken {} / {}; fracture {:.2} J / {:.2} J",
            100.0 * full.rel_error,
            100.0 * half.rel_error,
            full.broken,
            half.broken,
            full.fracture,
            half.fracture
        );
        // Bonds broke, next to the notch tip (a bond midpoint within 1.5 cells) among other
        // places.
        assert!(full.broken > 0 && full.fracture > 0.0);
        assert!(
            full.break_from_tip < 0.015 && half.break_from_tip < 0.015,
            "{mesh:?}: nearest break {} / {} m from the notch tip",
            full.break_from_tip,
            half.break_from_tip
        );
        assert!(full.rel_error < 0.02, "{mesh:?}: balance error {} at dt", full.rel_error);
        assert!(
            half.rel_error < 0.5 * full.rel_error,
            "{mesh:?}: error does not shrink: {} -> {}",
            full.rel_error,
            half.rel_error
        );
    }
}

/// A bar with a block boundary in the middle, pulled until the inter-block bonds fail: the
/// fracture dissipation is the cohesive energy k l0^2 dc^2 of each failed bond (it released
/// 1 - 11 e^-10 of it before failing; the rest, and the trapezoid term, are below 1 %), and
/// no intra-block bond breaks (beta far away).
#[test]
fn failed_inter_block_bonds_dissipate_their_cohesive_energy() {
    let (nx, ny, h) = (40usize, 4usize, 0.01);
    let l = nx as f64 * h;
    let mut p = plate(nx, ny, h, PlateMesh::RightTriangle);
    p.block_splits_x = vec![l / 2.0 + 0.5 * h];
    let model = p.build();
    let dc = 2e-3;
    let laws = laws(Some(2.0), BondLaw::Exponential(dvib::Exponential { dc, cap: Some(1.0), failure: 10.0 }));
    let cohesive: f64 =
        model.bonds.iter().filter(|b| b.kind == BondKind::Inter).map(|b| b.stiffness * b.l0 * b.l0 * dc * dc).sum();
    let n_inter = model.bonds.iter().filter(|b| b.kind == BondKind::Inter).count() as u64;
    let b = bound(&model, &laws);
    let opts = ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), fixed: pull_ends(&model, l, 2.0), ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let e0 = s.energies().total();
    while s.energies().failed_inter < n_inter {
        s.run(10).unwrap();
        assert!(s.time() < 5e-3, "inter bonds did not all fail");
    }
    let e = s.energies();
    let states = s.bond_states();
    println!(
        "failed {} of {n_inter}; fracture {:.4e} J vs cohesive {:.4e} J; balance error {:.3e} of work",
        e.failed_inter,
        e.fracture,
        cohesive,
        (e.total() - e0).abs() / e.external_work()
    );
    assert_eq!(e.broken_intra, 0);
    assert!(states.iter().all(|&s| s != BondState::Broken));
    assert!((e.fracture / cohesive - 1.0).abs() < 0.01);
    assert!((e.total() - e0).abs() < 0.02 * e.external_work());
}

/// beta = null: no intra-block bond breaks at any load. The same bar pulled to 50 % strain
/// (ends at 20 m/s for 7.5 ms) keeps every bond intact, while beta = 1.01 breaks bonds.
#[test]
fn beta_null_never_breaks() {
    let (nx, ny, h) = (30usize, 3usize, 0.01);
    let l = nx as f64 * h;
    for beta in [None, Some(1.01)] {
        let model = plate(nx, ny, h, PlateMesh::RightTriangle).build();
        let laws = laws(beta, capped_inter());
        let b = bound(&model, &laws);
        let opts =
            ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), fixed: pull_ends(&model, l, 10.0), ..Default::default() };
        let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
        while s.time() < 7.5e-3 {
            s.run(100).unwrap();
        }
        let e = s.energies();
        let max_d = s.bond_strains().iter().fold(0.0f64, |m, &d| m.max(d));
        println!("beta {beta:?}: max strain {max_d:.3}, broken {}", e.broken_intra);
        match beta {
            None => {
                assert!(max_d > 0.3, "the bar must be strained far: {max_d}");
                assert_eq!(e.broken_intra, 0);
                assert_eq!(e.fracture, 0.0);
                assert!(s.bond_states().iter().all(|&s| s == BondState::Intact));
            }
            Some(_) => assert!(e.broken_intra > 0),
        }
    }
}
