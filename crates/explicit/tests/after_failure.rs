//! After failure (docs/physics.md, section 8): dashpots of quiet boundaries, friction on broken
//! bonds in compression, and the watchdog's balance and speed limits.

mod common;
use common::*;
use dvib::{Bond, BondKind, BondLaw, BondState, Elastobrittle, History, Model};
use explicit::{ExplicitOptions, ExplicitSolver, FixedDof, SolveError, TimeStep};

/// A plate in rigid translation with a dashpot `c = a m` on every node (per component) keeps
/// its bonds unstrained, so each velocity component decays as `exp(-a t)` exactly: the
/// dashpot map is the exact solution, so the only error is round-off (1e-9 relative). The
/// energy the dashpots take is the kinetic energy lost, to the trapezoid rule's O(a^2 dt^2)
/// (here a dt = 2e-4: 1e-6 relative).
#[test]
fn dashpots_decay_a_rigid_motion_exactly_and_account_for_it() {
    let model = plate(4, 3, 0.05, PlateMesh::RightTriangle).build();
    let (ax, ay) = (200.0, 50.0);
    let dashpots = model.mass.iter().enumerate().map(|(i, &m)| (i, Vector::new(ax * m, ay * m))).collect();
    let v0 = Vector::new(1.0, -2.0);
    let laws = elastic();
    let dt = 0.5 * bound(&model, &laws);
    let n = model.nodes.len();
    let opts =
        ExplicitOptions { dt: TimeStep::Fixed(dt), dashpots, initial_velocity: vec![v0; n], ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let k0 = s.energies().kinetic;
    s.run(400).unwrap();
    let t = s.time();
    for v in s.velocities() {
        let expect = Vector::new(v0.x * (-ax * t).exp(), v0.y * (-ay * t).exp());
        assert!((v - expect).norm() <= 1e-9 * v0.norm(), "{v:?} vs {expect:?}");
    }
    let e = s.energies();
    let lost = k0 - e.kinetic;
    assert!(lost > 0.3 * k0, "the dashpots took {lost} of {k0} J");
    assert!((e.damping - lost).abs() <= 1e-6 * k0, "dashpot work {:e} J, kinetic energy lost {lost:e} J", e.damping);
}

/// Two nodes joined by a broken bond, pressed together by a normal force N and pushed
/// sideways by T (node 0 held). With friction mu the bond is a Coulomb contact: for T < mu N
/// it sticks, at rest where its tangential spring (the bond's stiffness k) carries T, so the
/// node moves u_t = T / k sideways; for T > mu N it slides without limit, its slip work
/// dissipated. Both runs keep their energy balance to 1 % of the work done: a single
/// oscillator's Verlet energy fluctuates by about (omega dt)^2 / 8 of its energy, 0.5 % at the
/// dt here (0.1 of the bound, omega dt = 0.2), while a sign error in the slip work would be of
/// the order of the slip work itself (over 10 % of the work in the sliding run).
#[test]
fn a_broken_bond_in_compression_sticks_below_and_slides_above_its_coulomb_limit() {
    let (l0, k, mass) = (0.1, 1e8, 10.0);
    let model = Model {
        node_tags: vec![1, 2],
        nodes: math::points(&[[0.0, 0.0], [l0, 0.0]]),
        mass: vec![mass; 2],
        body: vec![0; 2],
        block: vec![-1; 2],
        cells: vec![dvib::Cell { tag: 1, nodes: vec![0, 1].into(), body: 0, material: 0, volume: 1.0 }],
        bonds: vec![Bond { nodes: [0, 1], kind: BondKind::Intra, l0, stiffness: k, cell: 1, material: 0 }],
    };
    let laws = vec![BondLaw::Elastobrittle(Elastobrittle { beta: Some(1.001) }), capped_inter()];
    let (normal, mu) = (1e4, 0.5);
    let run = |t: f64, steps: u64| {
        let opts = ExplicitOptions {
            fixed: vec![FixedDof::fixed(0, 0), FixedDof::fixed(0, 1)],
            nodal_forces: vec![(1, Vector::new(-normal, t))],
            initial_history: vec![History::from(BondState::Broken)],
            bond_friction: mu,
            local_damping: 0.5,
            dt: TimeStep::Auto { fraction: 0.1 },
            ..Default::default()
        };
        let mut s = ExplicitSolver::new(model.clone(), laws.clone(), opts).unwrap();
        s.run(steps).unwrap();
        s
    };
    let stick = run(0.6 * mu * normal, 100_000);
    let u = stick.displacements()[1];
    let expect = 0.6 * mu * normal / k;
    assert!((u.y - expect).abs() <= 0.02 * expect, "stuck at u_t = {:e}, T / k = {expect:e}", u.y);
    assert!(stick.velocities()[1].norm() * (mass / k).sqrt() < 1e-3 * expect, "at rest");
    let e = stick.energies();
    assert!(e.total().abs() <= 1e-2 * e.external_work(), "stick balance {e:?}");

    let slide = run(1.4 * mu * normal, 20_000);
    let u = slide.displacements()[1];
    assert!(u.y > 20.0 * 1.4 * mu * normal / k, "sliding: u_t = {:e}", u.y);
    let e = slide.energies();
    assert!(e.damping > 0.1 * e.external_work(), "slip work {e:?}");
    assert!(e.total().abs() <= 1e-2 * e.external_work(), "slide balance {e:?}");

    // Without friction the broken bond carries no shear at all.
    let free = {
        let opts = ExplicitOptions {
            fixed: vec![FixedDof::fixed(0, 0), FixedDof::fixed(0, 1)],
            nodal_forces: vec![(1, Vector::new(-normal, 0.1 * normal))],
            initial_history: vec![History::from(BondState::Broken)],
            ..Default::default()
        };
        let mut s = ExplicitSolver::new(model.clone(), laws.clone(), opts).unwrap();
        s.run(4000).unwrap();
        s
    };
    assert!(free.displacements()[1].y > 100.0 * 0.1 * normal / k);
}

/// The watchdog's speed limit stops a run whose node outruns it, with a message naming the
/// node and the speed, and its balance limit one whose balance drifts (an unstable dt).
#[test]
fn the_watchdog_stops_a_run_past_its_speed_or_balance_limit() {
    let model = plate(4, 3, 0.05, PlateMesh::RightTriangle).build();
    let laws = elastic();
    let n = model.nodes.len();
    let v = vec![Vector::new(0.0, 50.0); n];
    let opts = ExplicitOptions { initial_velocity: v, speed_limit: Some(40.0), ..Default::default() };
    let Err(e) = ExplicitSolver::new(model.clone(), laws.clone(), opts).unwrap().run(200) else {
        panic!("a node at 50 m/s passed a limit of 40 m/s")
    };
    assert!(matches!(e, SolveError::Unstable { .. }) && e.to_string().contains("faster than the limit"), "{e}");

    // Above the stable bound the balance drifts before the energy runs away.
    let b = bound(&model, &laws);
    let opts = ExplicitOptions {
        dt: TimeStep::Fixed(1.05 * b),
        allow_unstable_dt: true,
        initial_velocity: smooth_velocity(&model, 0.2, 0.15, 1.0),
        balance_limit: Some(0.02),
        check_interval: 10,
        ..Default::default()
    };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let e = s.run(5000).unwrap_err();
    assert!(e.to_string().contains("energy balance error"), "{e}");
}

/// A gradual release: a plate held at x = 0 and pulled at x = W, with the pull first balanced
/// by relaxed forces on its loaded nodes. At the start those nodes are in equilibrium; once
/// the relaxed forces have gone to zero (after T) the plate settles, under local damping, where
/// the same plate pulled at once settles (1e-6 relative: both are the static solution), and
/// the run's balance counts the relaxed forces' work (to 1e-3 of the work done).
#[test]
fn relaxed_forces_start_in_equilibrium_and_release_the_load_gradually() {
    let model = plate(6, 3, 0.05, PlateMesh::RightTriangle).build();
    let w = 0.3;
    let held: Vec<usize> = nodes_where(&model, |p| p.x.abs() < 1e-12);
    let pulled: Vec<usize> = nodes_where(&model, |p| (p.x - w).abs() < 1e-12);
    let fixed = held.iter().flat_map(|&i| [FixedDof::fixed(i, 0), FixedDof::fixed(i, 1)]).collect();
    let opts = ExplicitOptions {
        fixed,
        nodal_forces: pulled.iter().map(|&i| (i, Vector::new(1e5, 0.0))).collect(),
        local_damping: 0.6,
        ..Default::default()
    };
    let laws = elastic();
    let mut at_once = ExplicitSolver::new(model.clone(), laws.clone(), opts.clone()).unwrap();
    let mut gradual = ExplicitSolver::new(model, laws, opts).unwrap();
    let release = 200.0 * gradual.dt();
    gradual.relax_unbalanced_forces(&pulled, release).unwrap();
    let f = gradual.nodal_forces();
    for &i in &pulled {
        assert!(f[i].norm() <= 1e-9 * 1e5, "node {i} starts in equilibrium: {:?}", f[i]);
    }
    gradual.run(100).unwrap();
    let halfway = gradual.displacements();
    at_once.run(100).unwrap();
    let early = at_once.displacements();
    let tip = pulled[pulled.len() / 2];
    // Half way through the release about half the pull acts (at once: all of it, overshooting).
    assert!(halfway[tip].x < 0.6 * early[tip].x, "gradual {} against at once {}", halfway[tip].x, early[tip].x);
    at_once.run(20_000).unwrap();
    gradual.run(20_000).unwrap();
    let (a, g) = (at_once.displacements(), gradual.displacements());
    for (a, g) in a.iter().zip(&g) {
        assert!((a - g).norm() <= 1e-6 * a.norm().max(1e-12) + 1e-15, "{a:?} vs {g:?}");
    }
    let e = gradual.energies();
    assert!(e.total().abs() <= 1e-3 * e.external_work().abs(), "balance {e:?}");
}

/// A roller side is a wall for every node that reaches it: a piece broken off a plate (its
/// inter-block bonds failed) flies at 2 m/s towards a wall at x = 0 and comes back, no node
/// deeper behind the wall than the contact distance, with the wall's penalty energy in the
/// balance (within 1 %: the small impact's Verlet error with breakage and contact is 0.3 %).
#[test]
fn a_wall_sends_back_a_piece_that_reaches_it() {
    let mut p = plate(8, 4, 0.05, PlateMesh::RightTriangle);
    p.origin = Point::new(0.01, 0.0);
    p.block_splits_x = vec![0.21];
    let model = p.build();
    let failed: Vec<History> = model
        .bonds
        .iter()
        .map(|b| History::from(if b.kind == BondKind::Inter { BondState::Failed } else { BondState::Intact }))
        .collect();
    let l0: Vec<f64> = model.bonds.iter().map(|b| b.l0).collect();
    let k: Vec<f64> = model.bonds.iter().map(|b| b.stiffness).collect();
    let params = contact::ContactParams::from_bonds(&l0, &k, 1.0, 0.0).unwrap();
    let v: Vec<Vector> = model.nodes.iter().map(|p| Vector::new(if p.x < 0.21 { -2.0 } else { 0.0 }, 0.0)).collect();
    let left: Vec<usize> = nodes_where(&model, |p| p.x < 0.21);
    let opts = ExplicitOptions {
        initial_velocity: v,
        initial_history: failed,
        contact: Some(params),
        walls: vec![explicit::Wall { axis: 0, position: 0.0, inward: 1.0 }],
        ..Default::default()
    };
    let laws = vec![BondLaw::Elastobrittle(Elastobrittle { beta: None }), capped_inter()];
    let mass: Vec<f64> = model.mass.clone();
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let start = s.energies().total();
    let mut deepest = 0.0f64;
    while s.time() < 0.02 {
        s.run(50).unwrap();

        deepest = deepest.max(s.positions().iter().map(|p| -p.x).fold(f64::NEG_INFINITY, f64::max));
    }
    let vel = s.velocities();
    let m: f64 = left.iter().map(|&i| mass[i]).sum();
    let vx = left.iter().map(|&i| mass[i] * vel[i].x).sum::<f64>() / m;
    // It rebounds (0.42 m/s measured: the rest of its kinetic energy rings in the piece, whose
    // strain energy is 29 J of the 175 J after the bounce).
    assert!(vx > 0.1, "the piece comes back from the wall: {vx} m/s");
    assert!(deepest < params.distance, "{deepest} m behind the wall (d_c = {} m)", params.distance);
    let e = s.energies();
    assert!((e.total() - start).abs() <= 0.01 * start, "balance {e:?} against {start} J at the start");
}

/// A wall acts on a model still in one piece (no contact pass runs then): an intact plate
/// moving at 2 m/s onto a roller wall at x = 0 comes back from it without passing it by more
/// than the contact distance, its energy balanced to 1 % (the wall's penalty energy in the
/// balance), and the wall's stiffness entered the stable bound (an automatic dt went down).
/// Without the one-piece pass the plate goes through the wall, still at -2 m/s.
#[test]
fn a_wall_sends_back_a_body_still_in_one_piece() {
    let mut p = plate(8, 4, 0.05, PlateMesh::RightTriangle);
    p.origin = Point::new(0.01, 0.0);
    let model = p.build();
    let l0: Vec<f64> = model.bonds.iter().map(|b| b.l0).collect();
    let k: Vec<f64> = model.bonds.iter().map(|b| b.stiffness).collect();
    let params = contact::ContactParams::from_bonds(&l0, &k, 1.0, 0.0).unwrap();
    let n = model.nodes.len();
    let opts = ExplicitOptions {
        initial_velocity: vec![Vector::new(-2.0, 0.0); n],
        contact: Some(params),
        walls: vec![explicit::Wall { axis: 0, position: 0.0, inward: 1.0 }],
        ..Default::default()
    };
    let laws = vec![BondLaw::Elastobrittle(Elastobrittle { beta: None }), capped_inter()];
    let mass: Vec<f64> = model.mass.clone();
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let (start, dt0) = (s.energies().total(), s.dt());
    let mut deepest = 0.0f64;
    while s.time() < 0.02 {
        s.run(50).unwrap();
        deepest = deepest.max(s.positions().iter().map(|p| -p.x).fold(f64::NEG_INFINITY, f64::max));
    }
    assert_eq!(s.contact_summary().map(|c| c.0), Some(false), "the plate stayed one piece");
    let vel = s.velocities();
    let vx = (0..n).map(|i| mass[i] * vel[i].x).sum::<f64>() / mass.iter().sum::<f64>();
    assert!(vx > 0.1, "the plate comes back from the wall: {vx} m/s");
    assert!(deepest < params.distance, "{deepest} m behind the wall (d_c = {} m)", params.distance);
    assert!(s.dt() < dt0, "the wall's stiffness is in the bound: dt {} from {dt0}", s.dt());
    let e = s.energies();
    assert!((e.total() - start).abs() <= 0.01 * start, "balance {e:?} against {start} J at the start");
}
