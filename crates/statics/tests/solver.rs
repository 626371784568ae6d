//! The static solver on small in-memory models (no files): the consistent tangent against
//! finite differences of the internal forces, a closed form, the support check, and breakage
//! that stays when the load goes away.

use dvib::calibrate::{CellSpec, MaterialConstants, Rule, calibrate};
use dvib::{BondKind, BondLaw, BondState, Model};
use math::{Point, Vector};
use statics::{FixedDof, StaticError, StaticOptions, StaticSolver};

/// An n x n-node plate of side `size` (m), jittered, triangulated; blocks split it in two
/// halves (x < size/2 and x >= size/2) when `blocks` is set.
fn plate(n: usize, size: f64, blocks: bool) -> Model {
    let h = size / (n - 1) as f64;
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut pts = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let jx = if i > 0 && i < n - 1 { 0.3 * h * (next() - 0.5) } else { 0.0 };
            let jy = if j > 0 && j < n - 1 { 0.3 * h * (next() - 0.5) } else { 0.0 };
            pts.push(Point::new(i as f64 * h + jx, j as f64 * h + jy));
        }
    }
    let mut cells = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let (a, b, c, d) = (j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i);
            for t in [[a, b, c], [a, c, d]] {
                cells.push(CellSpec { tag: cells.len() + 1, nodes: t.to_vec(), body: 0, material: 0 });
            }
        }
    }
    let block: Vec<i64> = pts.iter().map(|p| if blocks { (p[0] >= 0.5 * size) as i64 } else { -1 }).collect();
    let mat = MaterialConstants { density: 2400.0, e_intra: 60e9, e_inter: Some(40e9), law_key: [0, 0] };
    let np = pts.len();
    calibrate(&pts, (1..=np).collect(), block, &cells, &[mat], 3.0, 1.0, Rule::Bond).unwrap().0
}

fn nodes_where(m: &Model, f: impl Fn(Point) -> bool) -> Vec<usize> {
    (0..m.nodes.len()).filter(|&i| f(m.nodes[i])).collect()
}

fn rollers(m: &Model) -> Vec<FixedDof> {
    let mut fixed: Vec<FixedDof> =
        nodes_where(m, |p| p[0] == 0.0).into_iter().map(|node| FixedDof { node, component: 0 }).collect();
    fixed.extend(nodes_where(m, |p| p[1] == 0.0).into_iter().map(|node| FixedDof { node, component: 1 }));
    fixed
}

fn laws() -> Vec<BondLaw> {
    vec![
        BondLaw::Elastobrittle(dvib::Elastobrittle { beta: Some(1.0005) }),
        BondLaw::Exponential(dvib::Exponential { dc: 1e-3, cap: None, failure: 10.0 }),
    ]
}

/// The assembled tangent equals the derivative of the assembled internal forces, to 1e-6 of
/// the tangent's largest entry, at a random deformed state with stretched and compressed
/// bonds of both laws (so that the geometric term f/l and the exponential's nonlinear k_t
/// both matter). Central differences with a step of 1e-9 m (1e-7 of a bond length) are
/// accurate to about 1e-8 here.
#[test]
fn the_tangent_is_the_derivative_of_the_internal_forces() {
    let m = plate(6, 0.01, true);
    assert!(m.bonds.iter().any(|b| b.kind == BondKind::Inter));
    let n = m.nodes.len();
    let fixed = rollers(&m);
    let mut s = StaticSolver::new(m, laws(), &fixed, vec![Vector::zeros(); n]).unwrap();
    let mut seed = 7u64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    // Displacements of 2e-6 m on bonds of 2e-3 m: strains up to about 1e-3 (D/dc up to 1).
    let u: Vec<Vector> = (0..n).map(|_| Vector::new(2e-6 * next(), 2e-6 * next())).collect();
    s.set_displacements(&u).unwrap();
    let k = s.tangent().unwrap();
    let scale = k.values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let eps = 1e-9;
    let mut worst = 0.0f64;
    for g in 0..2 * n {
        let Some(col) = k.equation[g] else { continue };
        let mut up = s.displacements();
        up[g / 2][g % 2] += eps;
        s.set_displacements(&up).unwrap();
        let fp = s.internal_forces();
        up[g / 2][g % 2] -= 2.0 * eps;
        s.set_displacements(&up).unwrap();
        let fm = s.internal_forces();
        up[g / 2][g % 2] += eps;
        s.set_displacements(&up).unwrap();
        for r in 0..2 * n {
            let Some(row) = k.equation[r] else { continue };
            let fd = (fp[r / 2][r % 2] - fm[r / 2][r % 2]) / (2.0 * eps);
            let range = k.col_ptr[col]..k.col_ptr[col + 1];
            let kv = k.row_idx[range.clone()].binary_search(&row).map_or(0.0, |p| k.values[range.start + p]);
            worst = worst.max((kv - fd).abs() / scale);
        }
    }
    assert!(worst < 1e-6, "tangent and finite differences differ by {worst:e} of the largest entry");
    // And the tangent is symmetric.
    for c in 0..k.n {
        for p in k.col_ptr[c]..k.col_ptr[c + 1] {
            let r = k.row_idx[p];
            let q = k.col_ptr[r] + k.row_idx[k.col_ptr[r]..k.col_ptr[r + 1]].binary_search(&c).unwrap();
            assert!((k.values[p] - k.values[q]).abs() <= 1e-12 * scale);
        }
    }
}

/// One bond along x, its left node pinned, its right node on a roller in y, pulled by F: the
/// closed form of the elastobrittle law is D = F / (k l0) exactly (the bond stays on the x
/// axis), reached to the tolerance in a few iterations.
#[test]
fn a_single_bond_reaches_its_closed_form() {
    let k = 1e8;
    let model = Model {
        node_tags: vec![1, 2],
        nodes: vec![Point::new(0.0, 0.0), Point::new(0.5, 0.0)],
        mass: vec![1.0, 1.0],
        body: vec![0, 0],
        block: vec![-1, -1],
        cells: vec![],
        bonds: vec![dvib::Bond { nodes: [0, 1], kind: BondKind::Intra, l0: 0.5, stiffness: k, cell: 1, material: 0 }],
    };
    let fixed =
        [FixedDof { node: 0, component: 0 }, FixedDof { node: 0, component: 1 }, FixedDof { node: 1, component: 1 }];
    let f = 2e4;
    let mut s = StaticSolver::new(model, laws(), &fixed, vec![Vector::zeros(), Vector::new(f, 0.0)]).unwrap();
    let opts = StaticOptions { load_steps: 1, tolerance: 1e-13, max_iterations: 10, line_search: Default::default() };
    let rec = s.run(&opts, |_| {}).unwrap();
    let u = s.displacements()[1][0];
    assert!((u - f / k).abs() <= 1e-12 * f / k, "u = {u:e}, expected {:e}", f / k);
    assert_eq!(s.reactions()[0], Vector::new(-f, 0.0));
    assert!(rec[0].newton_iterations <= 2);
}

#[test]
fn supports_that_leave_a_rigid_motion_are_refused() {
    let m = plate(4, 1.0, false);
    let n = m.nodes.len();
    let case = |fixed: Vec<FixedDof>| StaticSolver::new(m.clone(), laws(), &fixed, vec![Vector::zeros(); n]).err();
    match case(vec![]) {
        Some(StaticError::Mechanism { free, fixed: 0, nodes, .. }) => {
            assert_eq!(nodes, n);
            assert!(
                free.contains("translate in x") && free.contains("translate in y") && free.contains("rotate"),
                "{free}"
            );
        }
        other => panic!("{other:?}"),
    }
    // One pinned node: translations held, the rotation about it free.
    match case(vec![FixedDof { node: 0, component: 0 }, FixedDof { node: 0, component: 1 }]) {
        Some(StaticError::Mechanism { free, .. }) => assert!(free.starts_with("rotate"), "{free}"),
        other => panic!("{other:?}"),
    }
    // x held along a vertical line, y at one node: rigid.
    let mut ok: Vec<FixedDof> =
        nodes_where(&m, |p| p[0] == 0.0).into_iter().map(|node| FixedDof { node, component: 0 }).collect();
    ok.push(FixedDof { node: 0, component: 1 });
    assert!(case(ok).is_none());
    // x held along a horizontal line only: y free.
    let xs: Vec<FixedDof> =
        nodes_where(&m, |p| p[1] == 0.0).into_iter().map(|node| FixedDof { node, component: 0 }).collect();
    match case(xs) {
        Some(StaticError::Mechanism { free, .. }) => {
            assert!(free.contains("translate in y") && !free.contains("in x"), "{free}")
        }
        other => panic!("{other:?}"),
    }
}

/// Two bonds side by side between a pinned node and a node on a roller, one breakable
/// (beta - 1 = 1e-3), one not (stiffness k each, length l0). At half the load F = 3 k l0 1e-3
/// they share it at D = 0.75e-3, below the strength: nothing breaks. At the full load the
/// shared strain 1.5e-3 breaks one, and the step's second round puts the whole load on the
/// other (D = 3e-3). Taking the load away leaves it broken (D = 0, no force); pushing brings
/// it back in compression (a broken bond still resists compression): D = -F / (4 k l0) at
/// load factor -0.5.
#[test]
fn breakage_is_irreversible_and_broken_bonds_still_push() {
    let (k, l0) = (1e8, 0.5);
    let bond = |material| dvib::Bond { nodes: [0, 1], kind: BondKind::Intra, l0, stiffness: k, cell: 1, material };
    let model = Model {
        node_tags: vec![1, 2],
        nodes: vec![Point::new(0.0, 0.0), Point::new(l0, 0.0)],
        mass: vec![1.0, 1.0],
        body: vec![0, 0],
        block: vec![-1, -1],
        cells: vec![],
        bonds: vec![bond(0), bond(1)],
    };
    let laws = vec![
        BondLaw::Elastobrittle(dvib::Elastobrittle { beta: Some(1.001) }),
        BondLaw::Elastobrittle(dvib::Elastobrittle { beta: Some(1.001) }),
        BondLaw::Elastobrittle(dvib::Elastobrittle { beta: None }),
        BondLaw::Elastobrittle(dvib::Elastobrittle { beta: None }),
    ];
    let fixed =
        [FixedDof { node: 0, component: 0 }, FixedDof { node: 0, component: 1 }, FixedDof { node: 1, component: 1 }];
    let f = 3.0 * k * l0 * 1e-3;
    let mut s = StaticSolver::new(model, laws, &fixed, vec![Vector::zeros(), Vector::new(f, 0.0)]).unwrap();
    let opts = StaticOptions { load_steps: 1, tolerance: 1e-12, max_iterations: 10, line_search: Default::default() };
    let strain = |s: &StaticSolver<BondLaw>| s.displacements()[1][0] / l0;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();

    let half = s.solve_level(1, 0.5, &opts).unwrap();
    assert_eq!(half.broken_intra, 0);
    assert!(close(strain(&s), 0.75e-3), "{}", strain(&s));

    let full = s.solve_level(2, 1.0, &opts).unwrap();
    assert_eq!((full.broken_intra, full.rounds.len()), (1, 2));
    assert_eq!(s.bond_states(), &[BondState::Broken, BondState::Intact]);
    assert!(close(strain(&s), 3e-3), "the intact bond carries it all: {}", strain(&s));
    assert_eq!(s.bond_forces()[0], 0.0);

    let none = s.solve_level(3, 0.0, &opts).unwrap();
    assert_eq!(none.broken_intra, 0);
    assert_eq!(s.bond_states()[0], BondState::Broken, "unloading heals nothing");
    assert!(strain(&s).abs() < 1e-15);

    let push = s.solve_level(4, -0.5, &opts).unwrap();
    assert_eq!(push.broken_intra, 0);
    assert!(close(strain(&s), -0.75e-3), "both bonds resist compression: {}", strain(&s));
    assert_eq!(s.bond_states()[0], BondState::Broken);
    let forces = s.bond_forces();
    assert!(forces[0] < 0.0 && close(forces[0], forces[1]));
}
