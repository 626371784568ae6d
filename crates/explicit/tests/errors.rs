//! Every input reachable from a file gives an error value, never a panic.

mod common;
use common::*;
use dvib::{BondKind, BondLaw, BondState, Model};
use explicit::{ExplicitOptions, ExplicitSolver, FixedDof, SolveError, TimeStep};

fn small() -> Model {
    plate(3, 2, 0.1, PlateMesh::RightTriangle).build()
}

fn opts() -> ExplicitOptions {
    ExplicitOptions { dt: TimeStep::Fixed(1e-7), ..Default::default() }
}

fn build(model: Model, laws: Vec<BondLaw>, o: ExplicitOptions) -> Result<ExplicitSolver, SolveError> {
    ExplicitSolver::new(model, laws, o)
}

#[test]
fn bad_models_are_errors() {
    let mut m = small();
    m.mass[3] = 0.0;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidNode { node: 3, .. })));
    let mut m = small();
    m.mass[1] = f64::NAN;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidNode { node: 1, .. })));
    let mut m = small();
    m.nodes[2][1] = f64::INFINITY;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidNode { node: 2, .. })));
    let mut m = small();
    m.mass.pop();
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidModel { .. })));
    let mut m = small();
    m.bonds[4].l0 = 0.0;
    let e = build(m, elastic(), opts()).err().unwrap();
    assert!(matches!(e, SolveError::InvalidBond { bond: 4, .. }) && e.to_string().contains("l0"), "{e}");
    let mut m = small();
    m.bonds[0].stiffness = -1.0;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidBond { bond: 0, .. })));
    let mut m = small();
    m.bonds[2].nodes = [0, 999];
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidBond { bond: 2, .. })));
    let mut m = small();
    m.bonds[2].nodes = [5, 5];
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidBond { bond: 2, .. })));
    let mut m = small();
    m.bonds[1].cell = 12345;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidBond { bond: 1, .. })));
    let mut m = small();
    m.bonds[1].material = 3;
    let e = build(m, elastic(), opts()).err().unwrap();
    assert!(e.to_string().contains("law slot"), "{e}");
    let mut m = small();
    m.cells[0].volume = 0.0;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidCell { cell: 0, .. })));
    let mut m = small();
    m.cells[1].tag = m.cells[0].tag;
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidCell { .. })));
    // Two nodes at the same place joined by a bond.
    let mut m = small();
    let [a, b] = m.bonds[0].nodes;
    m.nodes[b] = m.nodes[a];
    assert!(matches!(build(m, elastic(), opts()), Err(SolveError::InvalidBond { bond: 0, .. })));
    // The empty model is fine (nothing to do), but has no bound for an automatic step.
    assert!(build(Model::default(), elastic(), opts()).is_ok());
    assert!(matches!(
        build(Model::default(), elastic(), ExplicitOptions::default()),
        Err(SolveError::NoStableBound { .. })
    ));
}

#[test]
fn bad_laws_and_options_are_errors() {
    let bad_law = vec![BondLaw::Elastobrittle(dvib::Elastobrittle { beta: Some(0.5) }), capped_inter()];
    assert!(matches!(build(small(), bad_law, opts()), Err(SolveError::InvalidLaw { index: 0, .. })));
    let bad_inter = laws(None, BondLaw::Exponential(dvib::Exponential { dc: -1.0, cap: Some(1.0), failure: 10.0 }));
    assert!(matches!(build(small(), bad_inter, opts()), Err(SolveError::InvalidLaw { index: 1, .. })));
    let n = small().nodes.len();
    let nb = small().bonds.len();
    let cases: Vec<(&str, ExplicitOptions)> = vec![
        ("dt", ExplicitOptions { dt: TimeStep::Fixed(0.0), ..opts() }),
        ("dt", ExplicitOptions { dt: TimeStep::Fixed(f64::NAN), ..opts() }),
        ("dt", ExplicitOptions { dt: TimeStep::Auto { fraction: -1.0 }, ..opts() }),
        ("gravity", ExplicitOptions { gravity: Vector::new(0.0, f64::NAN), ..opts() }),
        ("mass_damping", ExplicitOptions { mass_damping: -1.0, ..opts() }),
        ("local_damping", ExplicitOptions { local_damping: 1.0, ..opts() }),
        ("fixed", ExplicitOptions { fixed: vec![FixedDof::fixed(n, 0)], ..opts() }),
        ("fixed", ExplicitOptions { fixed: vec![FixedDof::fixed(0, 2)], ..opts() }),
        ("fixed", ExplicitOptions { fixed: vec![FixedDof::fixed(0, 1), FixedDof::fixed(0, 1)], ..opts() }),
        (
            "fixed",
            ExplicitOptions { fixed: vec![FixedDof { node: 0, component: 0, velocity: f64::INFINITY }], ..opts() },
        ),
        ("nodal_forces", ExplicitOptions { nodal_forces: vec![(n + 5, Vector::new(1.0, 0.0))], ..opts() }),
        ("nodal_forces", ExplicitOptions { nodal_forces: vec![(0, Vector::new(f64::NAN, 0.0))], ..opts() }),
        ("initial_velocity", ExplicitOptions { initial_velocity: vec![Vector::zeros(); n - 1], ..opts() }),
        (
            "initial_displacement",
            ExplicitOptions { initial_displacement: vec![Vector::new(f64::NAN, 0.0); n], ..opts() },
        ),
        ("initial_history", ExplicitOptions { initial_history: vec![BondState::Intact.into(); nb + 1], ..opts() }),
        ("threads", ExplicitOptions { threads: Some(0), ..opts() }),
        ("check_interval", ExplicitOptions { check_interval: 0, ..opts() }),
        ("runaway_factor", ExplicitOptions { runaway_factor: 0.5, ..opts() }),
        ("energy_floor", ExplicitOptions { energy_floor: Some(-1.0), ..opts() }),
    ];
    for (key, o) in cases {
        match build(small(), elastic(), o) {
            Err(SolveError::InvalidOption { key: k, .. }) => assert_eq!(k, key),
            other => panic!("{key}: {:?}", other.err()),
        }
    }
}

/// Initial states and displacements are honoured: a broken bond carries no tension from the
/// start, and a prestrained bond past its limit breaks at step 0 (its energy counted as
/// fracture, so the balance starts closed).
#[test]
fn initial_state_and_displacement() {
    let m = small();
    let nb = m.bonds.len();
    let mut states = vec![dvib::History::default(); nb];
    states[3] = BondState::Broken.into();
    let u: Vec<Vector> = m.nodes.iter().map(|p| Vector::new(1e-3 * p.x, 0.0)).collect();
    let o = ExplicitOptions { initial_history: states, initial_displacement: u, ..opts() };
    let s = build(m.clone(), laws(Some(1.0007), capped_inter()), o).unwrap();
    let f = s.bond_forces();
    assert_eq!(s.bond_states()[3], BondState::Broken);
    assert_eq!(f[3], 0.0);
    // Strain 1e-3 along x, beta - 1 = 7e-4: horizontal bonds (D = 1e-3) broke at the start,
    // diagonals (D = 5e-4) and verticals (D = 0) did not; the count includes bond 3, broken
    // from the start.
    let e = s.energies();
    let horizontal: Vec<usize> = (0..nb)
        .filter(|&b| (m.nodes[m.bonds[b].nodes[0]][1] - m.nodes[m.bonds[b].nodes[1]][1]).abs() < 1e-12)
        .collect();
    let expected = horizontal.len() as u64 + u64::from(!horizontal.contains(&3));
    let states = s.bond_states();
    assert!(horizontal.iter().all(|&b| states[b] == BondState::Broken));
    assert_eq!(e.broken_intra, expected);
    assert!(e.fracture > 0.0 && e.strain > 0.0);
    assert!(m.bonds.iter().all(|b| b.kind == BondKind::Intra));
}
