//! The penalty energy is a continuous function of the positions, so that the contact force
//! (its gradient) is conservative: two elastic bodies colliding through contact keep their
//! energy. Regression for the faces of structured meshes pressed together with nodes exactly
//! over nodes (a flyer on a target of the same mesh size): there, whether each matched pair
//! counted as node-to-node, and how many times, depended on the sign of a tiny curvature of
//! each face at the pair (the slabs of the two edges of a slightly concave junction overlap;
//! over a slightly convex one a node is in the vertex's exterior region, which counted only
//! if the vertex was in the node's too). The energy jumped by a whole contact between
//! configurations a nanometre apart, and an elastic impact gained 3 % of its energy.

mod common;
use common::*;

use contact::Contact;

/// Two strips of `n` x 1 cells, the upper one `gap` above the lower one and shifted by
/// `shift` along x. Returns the scene and the index of the first node of the upper strip.
fn strips(n: usize, gap: f64, shift: f64) -> (Scene, usize) {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), n, 1, H, 0.0, Vector::new(0.0, 0.0));
    let base = s.x.len();
    s.add_block(Point::new(shift, H + gap), n, 1, H, 0.0, Vector::new(0.0, 0.0));
    (s, base)
}

fn energy_and_forces(s: &Scene, x: &[Point]) -> (f64, Vec<Vector>) {
    let p = s.default_params(0.0);
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let mut f = vec![Vector::zeros(); x.len()];
    let step = c.forces(x, &s.v, 1e-6, &mut f).unwrap();
    (step.energy, f)
}

#[test]
fn matched_junctions_are_continuous_in_the_curvature_of_either_face() {
    let n = 6;
    let dc = strips(n, H, 0.0).0.default_params(0.0).distance;
    let eps = 1e-9 * H;
    for shift in [0.0, 1e-4 * H] {
        let (s, base) = strips(n, 0.6 * dc, shift);
        // The matched pair in the middle: lower top node q (row 1 of the lower strip) and
        // upper bottom node p (row 0 of the upper strip), both at column 3.
        let q = (n + 1) + 3;
        let p = base + 3;
        let (e_flat, _) = energy_and_forces(&s, &s.x);
        let pen = 0.4 * dc;
        let one = 0.5 * s.default_params(0.0).stiffness * pen * pen;
        let mut worst = 0.0f64;
        for a in [-1.0, 0.0, 1.0] {
            for b in [-1.0, 0.0, 1.0] {
                // q up: the lower face is convex at q, down: concave; p likewise.
                let mut x = s.x.clone();
                x[q][1] += a * eps;
                x[p][1] -= b * eps;
                let (e, _) = energy_and_forces(&s, &x);
                worst = worst.max((e - e_flat).abs());
                assert!(
                    (e - e_flat).abs() < 1e-6 * one,
                    "shift {shift}: q {a:+} eps, p {b:+} eps: energy {e} vs {e_flat} flat ({:.3} contacts apart)",
                    (e - e_flat) / one
                );
            }
        }
        println!(
            "shift {shift:.1e}: flat energy {e_flat:.6e} J ({:.3} contacts), worst change under curvatures of 1e-9 h: {worst:.3e} J",
            e_flat / one
        );
    }
}

#[test]
fn contact_force_does_no_work_around_a_closed_path_over_rough_faces() {
    // Faces of matched meshes with nodes jittered normal to the face by up to 1e-4 h (each
    // junction slightly convex or concave at random), the upper strip 0.6 d_c above. Move
    // the upper strip rigidly around a closed loop (along the face by 3 cells and back, up
    // and down by 0.2 d_c) in small steps, and integrate the work of the contact force on it
    // by the trapezoid rule: for a conservative force it is minus the energy change, zero
    // around the loop, up to the second-order error of the rule (and the kinks where a
    // contact starts at g = d_c or changes edge). A jump of the energy by one contact would
    // show as a mismatch of that size.
    let n = 10;
    let dc = strips(n, H, 0.0).0.default_params(0.0).distance;
    let (mut s, base) = strips(n, 0.6 * dc, 0.0);
    let mut rng = Rng(5);
    for i in 0..=n {
        s.x[(n + 1) + i][1] += rng.range(-1e-4, 1e-4) * H;
        s.x[base + i][1] += rng.range(-1e-4, 1e-4) * H;
    }
    let params = s.default_params(0.0);
    let one = 0.5 * params.stiffness * (0.4 * dc) * (0.4 * dc);
    let upper = base..s.x.len();
    // The loop: right 3 h, up 0.2 d_c, left 3 h, down 0.2 d_c.
    let legs = [[3.0 * H, 0.0], [0.0, 0.2 * dc], [-3.0 * H, 0.0], [0.0, -0.2 * dc]];
    let steps_per_leg = 6000;
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, params).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let mut f = vec![Vector::zeros(); s.x.len()];
    let eval = |c: &mut Contact, x: &[Point], f: &mut Vec<Vector>| -> (f64, Vector) {
        f.iter_mut().for_each(|v| *v = Vector::zeros());
        let e = c.forces(x, &s.v, 1e-6, f).unwrap().energy;
        let mut sum = Vector::zeros();
        for i in upper.clone() {
            sum += f[i];
        }
        (e, sum)
    };
    let mut x = s.x.clone();
    let (e_start, mut f_prev) = eval(&mut c, &x, &mut f);
    let mut e_prev = e_start;
    let (mut work, mut worst_step) = (0.0, 0.0f64);
    for leg in legs {
        let d = Vector::new(leg[0] / steps_per_leg as f64, leg[1] / steps_per_leg as f64);
        for _ in 0..steps_per_leg {
            for i in upper.clone() {
                x[i] += d;
            }
            let (e, fs) = eval(&mut c, &x, &mut f);
            let w = 0.5 * (f_prev + fs).dot(&d);
            work += w;
            worst_step = worst_step.max((e - e_prev + w).abs());
            e_prev = e;
            f_prev = fs;
        }
    }
    let (e_end, _) = eval(&mut c, &x, &mut f);
    println!(
        "closed loop over jittered matched faces: energy {e_start:.6e} -> {e_end:.6e} J, work {work:.3e} J, worst step mismatch {worst_step:.3e} J ({:.2e} contacts)",
        worst_step / one
    );
    assert!(e_start > 5.0 * one, "the strips were not in contact");
    // Back where it started: same energy (to round-off), and no net work.
    assert!((e_end - e_start).abs() < 1e-9 * e_start);
    assert!(work.abs() < 1e-4 * one, "net work {work} J around the loop ({} contacts)", work / one);
    assert!(worst_step < 1e-3 * one, "energy and work disagree by {worst_step} J in one step");
}
