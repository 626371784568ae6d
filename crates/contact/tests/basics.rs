//! Required tests (4) zero force apart and with one piece, (6) momentum conservation for a
//! node-edge pair; plus surfaces after breakage, determinism and errors.

mod common;
use common::*;

use contact::{Contact, ContactError, ContactParams, pieces};

fn two_blocks(gap: f64) -> (Scene, ContactParams) {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 8, 4, H, 0.0, Vector::new(0.0, 0.0));
    let dc = s.default_params(0.0).distance;
    s.add_block(Point::new(0.02, 0.04 + gap * dc), 4, 4, H, 0.0, Vector::new(0.0, 0.0));
    let p = s.default_params(0.3);
    (s, p)
}

#[test]
fn pieces_at_rest_farther_than_the_contact_distance_feel_nothing() {
    // 1.001 d_c apart: every gap is above d_c, so no contact, whatever the candidates
    // (the skin makes them candidates).
    let (s, p) = two_blocks(1.001);
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let mut f = vec![Vector::zeros(); s.x.len()];
    let step = c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
    assert!(step.candidates > 0, "the skin should make candidates of the facing nodes");
    assert_eq!((step.active, step.energy, step.friction_work, step.deepest_penetration), (0, 0.0, 0.0, 0.0));
    assert!(f.iter().all(|v| *v == Vector::zeros()), "a force appeared between separated pieces");
    // And at 0.999 d_c they do touch (so the test above can fail).
    let (s, p) = two_blocks(0.999);
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let step = c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
    assert!(step.active > 0 && step.energy > 0.0);
}

#[test]
fn one_piece_costs_nothing() {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 8, 8, H, 0.0, Vector::new(0.0, 0.0));
    let p = s.default_params(0.3);
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    let mut f = vec![Vector::zeros(); s.x.len()];
    // Before set_pieces (one piece by default), and after naming one piece.
    for round in 0..2 {
        if round == 1 {
            c.set_pieces(&s.pieces()).unwrap();
        }
        // Squash the block: its own faces would be in contact if a piece saw itself.
        let x: Vec<Point> = s.x.iter().map(|p| Point::new(p.x, 0.01 * p.y)).collect();
        for _ in 0..10 {
            let step = c.forces(&x, &s.v, 1e-6, &mut f).unwrap();
            assert_eq!(step, Default::default());
        }
        assert!(!c.is_active());
        assert_eq!(c.stats().grid_builds, 0, "a grid was built with one piece");
        assert!(c.surface_nodes().is_empty());
        let mut k = vec![1.0; s.x.len()];
        c.node_stiffness(&mut k).unwrap();
        assert!(k.iter().all(|&v| v == 0.0));
    }
    assert!(f.iter().all(|v| *v == Vector::zeros()));
    // Back to one piece after two: the lists are dropped and nothing runs.
    let two: Vec<u32> = (0..s.x.len()).map(|i| (i % 2) as u32).collect();
    c.set_pieces(&two).unwrap();
    c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
    assert_eq!(c.stats().grid_builds, 1);
    c.set_pieces(&vec![7; s.x.len()]).unwrap();
    c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
    assert_eq!(c.stats().grid_builds, 1);
}

/// Triangle a b c (piece 0, edge a-b one-sided, outward normal -y... depending on order) and
/// a loose node p (piece 1) near edge a-b.
type Pair = (Vec<Point>, Vec<Vector>, Vec<f64>, Contact);

fn pair(rng: &mut Rng, friction: f64) -> Pair {
    let a = Point::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1));
    let ang: f64 = rng.range(0.0, std::f64::consts::TAU);
    let l = rng.range(0.5, 2.0);
    let b = Point::new(a.x + l * ang.cos(), a.y + l * ang.sin());
    // c on the left of a -> b; p on the right, within d_c = 0.1 of the edge interior.
    let nrm = Vector::new(ang.sin(), -ang.cos());
    let c = Point::new(0.5 * (a.x + b.x) - nrm.x, 0.5 * (a.y + b.y) - nrm.y);
    let t = rng.range(0.05, 0.95);
    let g = rng.range(0.01, 0.099);
    let p = a + t * (b - a) + g * nrm;
    let x = vec![a, b, c, p];
    let v: Vec<Vector> = (0..4).map(|_| Vector::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0))).collect();
    let m: Vec<f64> = (0..4).map(|_| rng.range(0.5, 5.0)).collect();
    let mut contact = Contact::new(&x, &[[0usize, 1, 2]], &m, ContactParams::new(0.1, 1e5, friction)).unwrap();
    contact.set_pieces(&[0, 0, 0, 1]).unwrap();
    (x, v, m, contact)
}

#[test]
fn node_edge_pair_conserves_momentum_to_round_off() {
    let mut rng = Rng(6);
    for case in 0..500 {
        let friction = if case % 2 == 0 { 0.0 } else { 0.6 };
        let (x, v, _, mut c) = pair(&mut rng, friction);
        let mut f = vec![Vector::zeros(); 4];
        let step = c.forces(&x, &v, 1e-3, &mut f).unwrap();
        assert!(step.active >= 1, "case {case}: no contact");
        let scale: f64 = f.iter().map(|v| v[0].abs() + v[1].abs()).sum();
        let sum = [f.iter().map(|v| v[0]).sum::<f64>(), f.iter().map(|v| v[1]).sum::<f64>()];
        // Round-off: a few ulps of the largest force.
        assert!(
            sum[0].abs() <= 1e-14 * scale && sum[1].abs() <= 1e-14 * scale,
            "case {case}: net force {sum:?} of {scale}"
        );
        if friction == 0.0 {
            // The normal force acts along the line between the node and its contact point:
            // no net torque either (about the node's position, scale force x size).
            let o = x[3];
            let torque: f64 = (0..4).map(|i| (x[i][0] - o[0]) * f[i][1] - (x[i][1] - o[1]) * f[i][0]).sum();
            assert!(torque.abs() <= 1e-13 * scale * 2.0, "case {case}: net torque {torque}");
        } else {
            assert!(step.friction_work >= 0.0);
        }
    }
}

#[test]
fn friction_opposes_sliding_and_is_capped_at_coulomb() {
    // p slides along the edge fast: |f_t| = mu f_n exactly, against the motion.
    let x = math::points(&[[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.4, -0.05]]);
    // CCW triangle a b c: the material is above a -> b, the outward normal is -y, p below.
    let mut c = Contact::new(&x, &[[0usize, 1, 2]], &[1.0; 4], ContactParams::new(0.1, 1e5, 0.3)).unwrap();
    c.set_pieces(&[0, 0, 0, 1]).unwrap();
    // 20 m/s: c |v_t| = 0.5 / (1.52 dt) x 20 = 6.6e3 N > mu f_n = 1.5e3 N.
    let v = vec![Vector::zeros(), Vector::zeros(), Vector::zeros(), Vector::new(20.0, 0.0)];
    let mut f = vec![Vector::zeros(); 4];
    let dt = 1e-3;
    let step = c.forces(&x, &v, dt, &mut f).unwrap();
    let f_n = 1e5 * (0.1 - 0.05);
    assert_eq!(step.active, 1);
    assert!((f[3][1] + f_n).abs() < 1e-9 * f_n, "normal {:?}", f[3]);
    assert!((f[3][0] + 0.3 * f_n).abs() < 1e-9 * f_n, "friction {:?}", f[3]);
    // The trapezoid rule: the first evaluation counts half its force's work over the step,
    // the next the other half with half of its own.
    assert!((step.friction_work - 0.5 * 0.3 * f_n * 20.0 * dt).abs() < 1e-9, "{}", step.friction_work);
    assert!((step.energy - 0.5 * 1e5 * 0.05 * 0.05).abs() < 1e-9);
    assert!((step.deepest_penetration - 0.05).abs() < 1e-12);
    let again = c.forces(&x, &v, dt, &mut [Vector::zeros(); 4]).unwrap();
    assert!((again.friction_work - 0.3 * f_n * 20.0 * dt).abs() < 1e-9, "{}", again.friction_work);
    // Slowly: viscous, c |v_t| with c = eta m_eff / dt (one contact), m_eff = 1 / (1 +
    // 0.6^2 + 0.4^2).
    let v = vec![Vector::zeros(), Vector::zeros(), Vector::zeros(), Vector::new(1e-3, 0.0)];
    let mut f = vec![Vector::zeros(); 4];
    c.forces(&x, &v, dt, &mut f).unwrap();
    let c_t = 0.5 / ((1.0 + 0.36 + 0.16) * dt);
    assert!((f[3][0] + c_t * 1e-3).abs() < 1e-9 * c_t * 1e-3, "viscous {:?} vs {}", f[3], -c_t * 1e-3);
}

#[test]
fn surfaces_follow_the_pieces() {
    // A 4 x 2 block cut into two halves by breaking the bonds of the middle column of
    // squares: the torn cells are in no piece, each half gets its own face there.
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 4, 2, H, 0.0, Vector::new(0.0, 0.0));
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, s.default_params(0.0)).unwrap();
    let left = |i: usize| s.x[i][0] < 0.015;
    let intact = s.bonds.iter().map(|b| b.n).filter(|n| left(n[0]) == left(n[1]));
    let p = pieces(s.x.len(), intact).unwrap();
    assert_eq!(p.iter().max(), Some(&1));
    c.set_pieces(&p).unwrap();
    let edges = c.surface_edges();
    // Left piece: nodes at x = 0, 0.01, full cells the 1 x 2 squares between (outline: 6
    // edges); right piece: x = 0.02 .. 0.04, 2 x 2 squares (8 edges). The torn column
    // x in [0.01, 0.02] is in no piece, so its vertical edges at x = 0.01 and 0.02 became
    // faces of the two pieces; the interior edges of each piece are not surfaces.
    assert_eq!(edges.len(), 6 + 8, "{edges:?}");
    for e in &edges {
        assert!(e.one_sided);
        let (a, b) = (s.x[e.nodes[0]], s.x[e.nodes[1]]);
        // The material is on the left of a -> b: the outward normal (right-hand) points
        // away from the piece's centroid.
        let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let n = [b[1] - a[1], -(b[0] - a[0])];
        let centre = if e.piece == p[0] { [0.005, 0.01] } else { [0.03, 0.01] };
        assert!((mid[0] - centre[0]) * n[0] + (mid[1] - centre[1]) * n[1] > 0.0, "edge {e:?} points inwards");
    }
    // Every node is on a surface except the one interior node of the right piece, (3, 1).
    assert_eq!(c.surface_nodes().len(), s.x.len() - 1);
    assert!(!c.surface_nodes().contains(&(5 + 3)));
    // A loose node: break every bond of node (2, 1) (the middle node): it is its own piece
    // with no cell, and a surface node; its neighbours' cells are torn.
    let mid = 5 + 2; // node (2, 1)
    let intact = s.bonds.iter().map(|b| b.n).filter(|n| n[0] != mid && n[1] != mid);
    let p = pieces(s.x.len(), intact).unwrap();
    c.set_pieces(&p).unwrap();
    assert!(c.surface_nodes().contains(&(mid as u32)));
    assert_eq!(c.surface_edges().iter().filter(|e| e.nodes.contains(&mid)).count(), 0);
}

#[test]
fn same_inputs_give_the_same_bits() {
    let (mut s, p) = two_blocks(0.5);
    let mut rng = Rng(3);
    for x in s.x.iter_mut() {
        x[0] += rng.range(-1e-4, 1e-4);
        x[1] += rng.range(-1e-4, 1e-4);
    }
    for v in s.v.iter_mut() {
        *v = Vector::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
    }
    let run = || {
        let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
        c.set_pieces(&s.pieces()).unwrap();
        let mut f = vec![Vector::zeros(); s.x.len()];
        let st = c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
        (f, st)
    };
    let (f1, s1) = run();
    let (f2, s2) = run();
    assert!(s1.active > 0);
    assert_eq!(s1, s2);
    assert!(f1.iter().zip(&f2).all(|(a, b)| a[0].to_bits() == b[0].to_bits() && a[1].to_bits() == b[1].to_bits()));
    // The flat interface gives the same bits too.
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let flat = |a: &[[f64; 2]]| a.iter().flat_map(|v| *v).collect::<Vec<f64>>();
    let mut f3 = vec![0.0; 2 * s.x.len()];
    let s3 = c.forces_flat(&flat(&math::point_arrays(&s.x)), &flat(&math::vector_arrays(&s.v)), 1e-6, &mut f3).unwrap();
    assert_eq!(s1, s3);
    assert!(flat(&math::vector_arrays(&f1)).iter().zip(&f3).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let p = ContactParams::new(0.1, 1e5, 0.3);
    // Empty model: valid, never any contact.
    let mut c = Contact::new(&[], &Vec::<[usize; 3]>::new(), &[], p).unwrap();
    c.set_pieces(&[]).unwrap();
    assert_eq!(c.forces(&[], &[], 1e-3, &mut []).unwrap(), Default::default());
    // Shapes and values.
    let x = math::points(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, -0.05]]);
    assert!(matches!(Contact::new(&x, &[[0usize, 1, 9]], &[1.0; 4], p), Err(ContactError::NodeIndex { node: 9, .. })));
    assert!(matches!(Contact::new(&x, &[vec![0usize, 1]], &[1.0; 4], p), Err(ContactError::CellSize { len: 2, .. })));
    assert!(matches!(
        Contact::new(&x, &[[0usize, 1, 2]], &[1.0; 3], p),
        Err(ContactError::Length { what: "mass", .. })
    ));
    assert!(matches!(
        Contact::new(&x, &[[0usize, 1, 2]], &[1.0, 0.0, 1.0, 1.0], p),
        Err(ContactError::Value { index: 1, .. })
    ));
    let mut xn = x.clone();
    xn[2][1] = f64::NAN;
    assert!(matches!(Contact::new(&xn, &[[0usize, 1, 2]], &[1.0; 4], p), Err(ContactError::Value { index: 2, .. })));
    assert!(matches!(
        Contact::new(&x, &[[0usize, 1, 2]], &[1.0; 4], ContactParams::new(-1.0, 1.0, 0.0)),
        Err(ContactError::Parameter { .. })
    ));
    let mut c = Contact::new(&x, &[[0usize, 1, 2]], &[1.0; 4], p).unwrap();
    assert!(matches!(c.set_pieces(&[0, 1]), Err(ContactError::Length { .. })));
    c.set_pieces(&[0, 0, 0, 1]).unwrap();
    let v = vec![Vector::zeros(); 4];
    let mut f = vec![Vector::zeros(); 4];
    assert!(matches!(c.forces(&x[..3], &v, 1e-3, &mut f), Err(ContactError::Length { what: "positions", .. })));
    assert!(matches!(c.forces(&x, &v, 0.0, &mut f), Err(ContactError::Parameter { name: "dt", .. })));
    // NaN position of a surface node: an error naming it, nothing added.
    assert!(matches!(c.forces(&xn, &v, 1e-3, &mut f), Err(ContactError::NonFinite { what: "position", node: 2, .. })));
    let mut vn = v.clone();
    vn[3][0] = f64::INFINITY;
    assert!(matches!(c.forces(&x, &vn, 1e-3, &mut f), Err(ContactError::NonFinite { what: "velocity", node: 3, .. })));
    assert!(f.iter().all(|v| *v == Vector::zeros()));
    // Zero-length edge (a and b on top of each other): skipped and counted, no NaN.
    let mut xz = x.clone();
    xz[1] = xz[0];
    xz[3] = Point::new(0.02, -0.05);
    let step = c.forces(&xz, &v, 1e-3, &mut f).unwrap();
    assert!(step.skipped >= 1, "{step:?}");
    assert!(f.iter().all(|v| v[0].is_finite() && v[1].is_finite()));
    // Node exactly on a vertex: no normal, skipped.
    let mut xv = x.clone();
    xv[3] = xv[0];
    let mut f = vec![Vector::zeros(); 4];
    let step = c.forces(&xv, &v, 1e-3, &mut f).unwrap();
    assert!(f.iter().all(|v| v[0].is_finite() && v[1].is_finite()), "{step:?}");
    // Degenerate (zero-area) cells are counted and never a side of a surface.
    let xd = math::points(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
    let c = Contact::new(&xd, &[[0usize, 1, 2]], &[1.0; 3], p).unwrap();
    assert_eq!(c.stats().degenerate_cells, 1);
    // Huge coordinates do not hang or panic the grid.
    let xh = math::points(&[[0.0, 0.0], [1e300, 0.0], [0.0, 1.0], [-1e300, 1e300]]);
    let mut c = Contact::new(&x, &[[0usize, 1, 2]], &[1.0; 4], p).unwrap();
    c.set_pieces(&[0, 0, 0, 1]).unwrap();
    let mut f = vec![Vector::zeros(); 4];
    let step = c.forces(&xh, &v, 1e-3, &mut f).unwrap();
    assert_eq!(step.active, 0);
}

#[test]
fn exactly_aligned_nodes_are_not_a_soft_or_hard_spot() {
    // Regression: with open edge interiors, a node exactly over a junction of a flat face
    // fell out of both edges (and a face node exactly under it took it as node-to-node), so
    // the exactly aligned faces of structured meshes at rest saw a different stiffness.
    // Two 4 x 1 strips, the upper one 0.6 d_c above, nodes exactly above nodes (same
    // floats), then shifted by 1e-9 h: the energy and the total force must agree to 1e-6.
    let measure = |shift: f64| {
        let mut s = Scene::default();
        s.add_block(Point::new(0.0, 0.0), 4, 1, H, 0.0, Vector::new(0.0, 0.0));
        let p = s.default_params(0.0);
        let base = s.x.len();
        s.add_block(Point::new(0.0, 0.0), 4, 1, H, 0.0, Vector::new(0.0, 0.0));
        for i in base..s.x.len() {
            s.x[i][1] += H + 0.6 * p.distance;
            s.x[i][0] += shift * H;
        }
        let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
        c.set_pieces(&s.pieces()).unwrap();
        let mut f = vec![Vector::zeros(); s.x.len()];
        let step = c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
        let up: f64 = f[base..].iter().map(|v| v[1]).sum();
        (step.energy, up, p)
    };
    let (e0, f0, p) = measure(0.0);
    let (e1, f1, _) = measure(1e-9);
    let (e2, f2, _) = measure(0.5);
    println!(
        "aligned: energy {e0:.6e} J, lift {f0:.6e} N; shifted 1e-9 h: {e1:.6e}, {f1:.6e}; half a cell: {e2:.6e}, {f2:.6e}"
    );
    // Each pass sees the distance to the other strip's surface, so every node within d_c of
    // it is one full contact at penetration 0.4 d_c. Aligned, the 3 inner nodes of each strip
    // are over junctions (the nearer edge, or two halves) and the end nodes exactly over the
    // end of the other's face (the edge's slab is closed): 10. Shifted by 1e-9 h, the same
    // 10: 4 nodes of each strip over the other's face, and the end node hanging past it in
    // the exterior region of the other's corner node, 0.6 d_c away. (Before, the end pair
    // counted once; but then a node passing from a face into a corner's exterior region lost
    // its contact whenever the corner did not also lie in its own exterior region, and the
    // energy jumped by a whole contact.) Half a cell over, the corner nodes are more than
    // d_c apart: the 8 over the faces.
    let pen = 0.4 * p.distance;
    let one = (0.5 * p.stiffness * pen * pen, p.stiffness * pen);
    for ((e, f), n) in [((e0, f0), 10.0), ((e1, f1), 10.0), ((e2, f2), 8.0)] {
        let (e_want, f_want) = (n * one.0, n * one.1);
        assert!(
            (e - e_want).abs() <= 1e-9 * e_want && (f - f_want).abs() <= 1e-9 * f_want,
            "{e} vs {e_want}, {f} vs {f_want}"
        );
    }
    // Not a soft or hard spot: exactly aligned and shifted by 1e-9 h agree to round-off.
    assert!((e0 - e1).abs() <= 1e-9 * e0 && (f0 - f1).abs() <= 1e-9 * f0);
}

#[test]
fn a_loose_node_over_a_junction_feels_one_contact() {
    // Loose node p exactly above the shared node of two collinear one-sided edges.
    let x = math::points(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -0.06]]);
    let cells = [[0usize, 1, 3], [1, 2, 3]];
    let mut c = Contact::new(&x, &cells, &[1.0; 5], ContactParams::new(0.1, 1e5, 0.0)).unwrap();
    c.set_pieces(&[0, 0, 0, 0, 1]).unwrap();
    let mut f = vec![Vector::zeros(); 5];
    let step = c.forces(&x, &[Vector::zeros(); 5], 1e-3, &mut f).unwrap();
    let want = 1e5 * (0.1 - 0.06);
    assert!((f[4][1] + want).abs() < 1e-9 * want && f[4][0].abs() < 1e-12, "{:?} vs {want}", f[4]);
    assert!((step.energy - 0.5 * 1e5 * 0.04 * 0.04).abs() < 1e-9);
}

/// The cells turned inside out are counted in each cell's own orientation, as given: a
/// clockwise cell counts while it stays clockwise, a counter-clockwise one once it is turned.
#[test]
fn inside_out_cells_are_counted_as_given() {
    let x = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0), Point::new(1.0, 1.0)];
    // The first counter-clockwise, the second clockwise.
    let cells = vec![vec![0usize, 1, 2], vec![1, 2, 3]];
    let params = ContactParams::from_bonds(&[1.0], &[1e6], 1.0, 0.0).unwrap();
    let c = Contact::new(&x, &cells, &[1.0; 4], params).unwrap();
    assert_eq!(c.inverted_cells(&x), 1, "the clockwise cell, as given");
    // Node 2 pulled through edge 0-1 turns the first (the second stays clockwise); node 3
    // then moved to the other side of edge 1-2 turns the second counter-clockwise.
    let mut y = x.clone();
    y[2] = Point::new(0.0, -1.0);
    assert_eq!(c.inverted_cells(&y), 2);
    y[3] = Point::new(1.5, -1.5);
    assert_eq!(c.inverted_cells(&y), 1, "the second counter-clockwise now");
}

/// Of the cells turned inside out, those within one piece are counted apart: a cell whose
/// nodes lie in two pieces has come apart, and its nodes may pass each other's lines.
#[test]
fn inside_out_cells_within_a_piece_are_those_whose_nodes_share_one() {
    let x = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0), Point::new(1.0, 1.0)];
    // Both counter-clockwise.
    let cells = vec![vec![0usize, 1, 2], vec![1, 3, 2]];
    let params = ContactParams::from_bonds(&[1.0], &[1e6], 1.0, 0.0).unwrap();
    let c = Contact::new(&x, &cells, &[1.0; 4], params).unwrap();
    // Node 2 pulled through edge 0-1 turns the first cell; node 3 pulled through edge 1-2
    // turns the second.
    let mut y = x.clone();
    y[2] = Point::new(0.5, -1.0);
    y[3] = Point::new(3.0, -1.0);
    assert_eq!(c.inverted_cells(&y), 2);
    assert_eq!(c.inverted_cells_within_a_piece(&y, &[0, 0, 0, 0]), 2, "one piece: both");
    assert_eq!(c.inverted_cells_within_a_piece(&y, &[0, 0, 0, 1]), 1, "node 3 apart: the first");
    assert_eq!(c.inverted_cells_within_a_piece(&y, &[0, 1, 0, 1]), 0, "every cell across two pieces");
    assert_eq!(c.inverted_cells_within_a_piece(&x, &[0, 0, 0, 0]), 0, "none turned");
}

#[test]
fn an_evaluation_writes_only_the_nodes_it_lists() {
    // The top block pressed 0.5 d_c into the bottom one and sliding over it (friction on):
    // every node given a force or a torque is in written_nodes, which lists surface nodes
    // only, so a caller may clear and rewrite those alone.
    let (mut s, p) = two_blocks(0.5);
    for (k, v) in s.v.iter_mut().enumerate() {
        *v = if k >= 45 { Vector::new(2.0, -0.5) } else { Vector::zeros() };
    }
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    assert!(c.written_nodes().is_empty(), "nothing evaluated yet");
    let mut f = vec![Vector::zeros(); s.x.len()];
    let step = c.forces(&s.x, &s.v, 1e-6, &mut f).unwrap();
    assert!(step.active > 0 && step.friction_work > 0.0, "{step:?}");
    let written = c.written_nodes().to_vec();
    let forced: Vec<usize> = (0..f.len()).filter(|&i| f[i] != Vector::zeros()).collect();
    assert!(forced.len() >= 2, "{forced:?}");
    for i in forced {
        assert!(written.contains(&(i as u32)), "node {i} has force {:?} but is not listed", f[i]);
    }
    for i in &written {
        assert!(c.surface_nodes().contains(i), "node {i} is listed but not on a surface");
    }
    // With spinning grains the torques go to the same nodes.
    let (w, iinv) = (vec![50.0; s.x.len()], vec![1.0; s.x.len()]);
    let mut torque = vec![0.0; s.x.len()];
    let spin = contact::Spin { w: &w, iinv: &iinv, torque: &mut torque, resistance: 0.1 };
    c.forces_with_spin(&s.x, &s.v, spin, 1e-6, &mut vec![Vector::zeros(); s.x.len()]).unwrap();
    for (i, t) in torque.iter().enumerate() {
        assert!(*t == 0.0 || c.written_nodes().contains(&(i as u32)), "node {i} has torque {t} but is not listed");
    }
    assert!(torque.iter().any(|t| *t != 0.0), "no torque: the check above could not fail");
    // Apart, nothing is written, and the list says so.
    let far: Vec<Point> =
        s.x.iter().enumerate().map(|(k, x)| if k >= 45 { x + Vector::new(0.0, 1.0) } else { *x }).collect();
    c.forces(&far, &s.v, 1e-6, &mut f).unwrap();
    assert!(c.written_nodes().is_empty(), "{:?}", c.written_nodes());
}
