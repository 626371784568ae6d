//! The gap of a pass is the signed distance to the other piece's material, in front of its
//! faces, behind them and around its corners, so the penalty energy is continuous wherever
//! the surface is a valid one; and a pass that appears deeper than the motion since the last
//! evaluation explains starts at zero force ("no energy from nothing").
//!
//! Regression for the 100 m/s impact on fine meshes, which ran away at 1.4 and 1 mm: a node
//! behind a one-sided face entered that edge's slab from the side (the old law had no gap
//! there, and then a deep one: 3.4e4 J in one step, in a run that started with 2.4e3 J), and
//! passes whose in/out sign flipped between two evaluations (cells turned inside out in
//! the crushed zone) appeared at up to 2 d_c.

mod common;
use common::*;

use contact::Contact;

/// An L of 4 x 4 cells of side `H` without its top-right 2 x 2 quadrant: material
/// [0, 4H] x [0, 2H] and [0, 2H] x [2H, 4H], one piece, with a reflex vertex at (2H, 2H) and
/// convex ones at (4H, 2H) and (2H, 4H). The nodes of the removed quadrant are moved 10 m
/// away. Returns the scene and the L's outline (counter-clockwise), for a brute-force signed
/// distance.
fn l_shape() -> (Scene, Vec<Point>) {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 4, 4, H, 0.0, Vector::new(0.0, 0.0));
    let removed = |x: Point| x.x > 2.0 * H + 1e-9 && x.y > 2.0 * H + 1e-9;
    let centroid = |c: &[usize; 3], x: &[Point]| {
        let mut g = Point::origin();
        for &i in c {
            g += x[i].coords / 3.0;
        }
        g
    };
    let x0 = s.x.clone();
    s.cells.retain(|c| !removed(centroid(c, &x0)));
    let in_cells = |i: usize, cells: &[[usize; 3]]| cells.iter().any(|c| c.contains(&i));
    let cells = s.cells.clone();
    s.bonds.retain(|b| cells.iter().any(|c| c.contains(&b.n[0]) && c.contains(&b.n[1])));
    for i in 0..s.x.len() {
        if !in_cells(i, &cells) {
            s.x[i][0] += 10.0;
        }
    }
    let outline = math::points(&[
        [0.0, 0.0],
        [4.0 * H, 0.0],
        [4.0 * H, 2.0 * H],
        [2.0 * H, 2.0 * H],
        [2.0 * H, 4.0 * H],
        [0.0, 4.0 * H],
    ]);
    (s, outline)
}

/// Signed distance (m) from `p` to the polygon `poly`: negative inside.
fn signed_distance(poly: &[Point], p: Point) -> f64 {
    let n = poly.len();
    let mut d2 = f64::INFINITY;
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        d2 = d2.min(contact::point_segment_distance_squared(p, a, b));
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    if inside { -d2.sqrt() } else { d2.sqrt() }
}

/// Moves a loose point along `path` (positions), one evaluation per point with the velocity
/// of that move, and checks at every point: the energy is 0.5 k_p (d_c - s)^2 with s the
/// brute-force signed distance to the L (within 1e-9 of a full contact), no pass is cut, and
/// the work of the contact force on the point (trapezoid rule) matches the energy change.
/// Returns (largest energy seen, net work, largest one-step mismatch) in units of a full
/// contact 0.5 k_p d_c^2. The force is continuous but for its kinks where the nearest
/// feature changes (a ridge of the distance, e.g. on a corner's bisector), where the
/// trapezoid rule errs by up to |jump of F| |dx| / 2 <= 2 k_p d_c |dx|: 4 |dx| / d_c
/// contacts, 6e-4 for the loops' steps of 1.6e-4 d_c. So 1e-3 in one step and over a loop
/// (one or two kinks) allows those and nothing else: an energy jump or a force that is not
/// its gradient errs by a sizeable fraction of a contact.
fn walk(path: &[Point]) -> (f64, f64, f64) {
    let (mut s, outline) = l_shape();
    let p = s.add_point(path[0], Vector::zeros(), s.mass[0]);
    let params = s.default_params(0.0);
    let (dc, kp) = (params.distance, params.stiffness);
    let full = 0.5 * kp * dc * dc;
    let dt = 1e-7;
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, params).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let (mut e_max, mut work, mut worst) = (0.0f64, 0.0, 0.0f64);
    let mut last: Option<(f64, Point, Vector)> = None;
    for &q in path {
        let from = s.x[p];
        s.v[p] = (q - from) / dt;
        s.x[p] = q;
        let mut f = vec![Vector::zeros(); s.x.len()];
        let step = c.forces(&s.x, &s.v, dt, &mut f).unwrap();
        assert_eq!(step.cut, 0, "a pass was cut at {q:?}");
        let sd = signed_distance(&outline, q);
        let want = if sd.abs() < dc { 0.5 * kp * (dc - sd).powi(2) } else { 0.0 };
        assert!(
            (step.energy - want).abs() <= 1e-9 * full,
            "at {q:?} (s = {:.4} d_c): energy {:.6} contacts, want {:.6}",
            sd / dc,
            step.energy / full,
            want / full
        );
        e_max = e_max.max(step.energy);
        if let Some((e0, x0, f0)) = last {
            let w = 0.5 * (f0 + f[p]).dot(&(q - x0));
            work += w;
            worst = worst.max((step.energy - e0 + w).abs());
        }
        last = Some((step.energy, q, f[p]));
    }
    (e_max / full, work / full, worst / full)
}

fn circle(centre: Point, r: f64, n: usize) -> Vec<Point> {
    (0..=n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            centre + r * Vector::new(a.cos(), a.sin())
        })
        .collect()
}

fn dc_of_l() -> f64 {
    l_shape().0.default_params(0.0).distance
}

#[test]
fn around_a_reflex_vertex_the_energy_is_that_of_the_signed_distance() {
    // A loop of radius d_c / 2 around the notch's vertex: a quarter of it in the notch (in
    // front of both faces, in the overlap of their slabs), three quarters in the material:
    // behind one face, then behind the vertex itself (in no edge's slab, where the old law
    // had no gap at all), then behind the other face.
    let dc = dc_of_l();
    let (e_max, work, worst) = walk(&circle(Point::new(2.0 * H, 2.0 * H), 0.5 * dc, 20_000));
    println!("reflex vertex: largest energy {e_max:.3} contacts, net work {work:.2e}, worst step {worst:.2e}");
    assert!(e_max > 1.0, "the loop never went behind the faces: {e_max}");
    assert!(work.abs() < 1e-3, "net work {work} contacts around a closed loop");
    assert!(worst < 1e-3, "energy and work disagree by {worst} contacts in one step");
}

#[test]
fn around_a_convex_corner_the_energy_is_that_of_the_signed_distance() {
    let dc = dc_of_l();
    let (e_max, work, worst) = walk(&circle(Point::new(4.0 * H, 2.0 * H), 0.5 * dc, 20_000));
    println!("convex corner: largest energy {e_max:.3} contacts, net work {work:.2e}, worst step {worst:.2e}");
    assert!(e_max > 1.0);
    assert!(work.abs() < 1e-3, "net work {work} contacts around a closed loop");
    assert!(worst < 1e-3, "energy and work disagree by {worst} contacts in one step");
}

#[test]
fn behind_a_face_across_the_end_of_its_slab_the_energy_is_continuous() {
    // 0.3 d_c under the notch's floor, from under the floor (in its slab, behind it) to
    // under the upper arm (past the slab's end, where the nearest point is the vertex), up
    // to 0.85 d_c from the vertex: the step the study's runaway took.
    let dc = dc_of_l();
    let n = 10_000;
    let (x0, x1) = (3.0 * H, 2.0 * H - 0.8 * dc);
    let path: Vec<Point> =
        (0..=n).map(|i| Point::new(x0 + (x1 - x0) * i as f64 / n as f64, 2.0 * H - 0.3 * dc)).collect();
    let (e_max, _, worst) = walk(&path);
    println!("behind the floor, past its slab: largest energy {e_max:.3} contacts, worst step {worst:.2e}");
    assert!(e_max > 1.0);
    assert!(worst < 1e-3, "energy and work disagree by {worst} contacts in one step");
}

/// A 4 x 4 block and a loose point `y0` d_c above its top face, evaluated once there.
fn block_and_point(y0: f64) -> (Scene, Contact, usize, f64, f64) {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 4, 4, H, 0.0, Vector::new(0.0, 0.0));
    let params = s.default_params(0.0);
    let (dc, kp) = (params.distance, params.stiffness);
    let p = s.add_point(Point::new(2.5 * H, 4.0 * H + y0 * dc), Vector::zeros(), s.mass[0]);
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, params).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let mut f = vec![Vector::zeros(); s.x.len()];
    c.forces(&s.x, &s.v, DT, &mut f).unwrap();
    (s, c, p, dc, kp)
}

const DT: f64 = 1e-7;

/// Moves the point to `y` d_c above the face in one step, with velocity `speed` times the
/// move over DT (1: the velocity that explains the move; 0: none), and evaluates.
fn move_to(s: &mut Scene, c: &mut Contact, p: usize, dc: f64, y: f64, speed: f64) -> (contact::ContactStep, Vector) {
    let to = 4.0 * H + y * dc;
    s.v[p] = Vector::new(0.0, speed * (to - s.x[p].y) / DT);
    s.x[p][1] = to;
    let mut f = vec![Vector::zeros(); s.x.len()];
    let step = c.forces(&s.x, &s.v, DT, &mut f).unwrap();
    (step, f[p])
}

#[test]
fn a_pass_that_appears_deeper_than_motion_explains_starts_at_zero_force() {
    // From 2 d_c above to 0.5 d_c inside in one step. With the velocity of that move (an
    // impact at 1.5e4 m/s), the pass is real: the full penalty.
    let (mut s, mut c, p, dc, kp) = block_and_point(2.0);
    let (st, f) = move_to(&mut s, &mut c, p, dc, -0.5, 1.0);
    assert_eq!(st.cut, 0);
    assert!((st.energy - 0.5 * kp * (1.5 * dc).powi(2)).abs() < 1e-9 * st.energy);
    assert!(f[1] > 0.0);

    // The same positions with the point at rest: nothing moved it there, so the pass is cut.
    let (mut s, mut c, p, dc, kp) = block_and_point(2.0);
    let (st, f) = move_to(&mut s, &mut c, p, dc, -0.5, 0.0);
    assert_eq!((st.cut, st.energy, f), (1, 0.0, Vector::zeros()));
    // Then it is an ordinary contact from that depth: deeper by 0.1 d_c is resisted by
    // 0.1 d_c of penetration ...
    let (st, _) = move_to(&mut s, &mut c, p, dc, -0.6, 1.0);
    assert_eq!(st.cut, 0);
    assert!((st.energy - 0.5 * kp * (0.1 * dc).powi(2)).abs() < 1e-6 * st.energy, "{}", st.energy);
    // ... out again, the reach follows the gap up with no force ...
    for y in [-0.4, -0.1, 0.2, 0.5] {
        let (st, _) = move_to(&mut s, &mut c, p, dc, y, 1.0);
        assert_eq!((st.cut, st.energy), (0, 0.0), "at {y} d_c");
    }
    // ... and once beyond d_c, the pass is back to the full d_c.
    move_to(&mut s, &mut c, p, dc, 1.5, 1.0);
    let (st, _) = move_to(&mut s, &mut c, p, dc, 0.5, 1.0);
    assert!((st.energy - 0.5 * kp * (0.5 * dc).powi(2)).abs() < 1e-9 * st.energy);
}

#[test]
fn a_node_coming_back_from_deeper_than_the_contact_distance_is_cut() {
    // 1.2 d_c inside (beyond the reach of any pass: no force), then at 0.95 d_c, moved there
    // at the speed of that move: a pass appears at 1.95 d_c of penetration, far more than
    // twice the 0.25 d_c of motion, with 4 full contacts' worth of energy from nothing.
    let (mut s, mut c, p, dc, _) = block_and_point(2.0);
    let (st, _) = move_to(&mut s, &mut c, p, dc, -1.2, 1.0);
    assert_eq!(st.energy, 0.0);
    let (st, f) = move_to(&mut s, &mut c, p, dc, -0.95, 1.0);
    assert_eq!((st.cut, st.energy, f), (1, 0.0, Vector::zeros()));
}
