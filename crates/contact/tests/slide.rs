//! Required tests (2) and (3): a block sliding on a long flat face made of many edges keeps
//! its tangential speed when frictionless (smooth node-to-edge contact: no bumps at the edge
//! junctions), and decelerates at mu g with mu = 0.3.

mod common;
use common::*;

const G: f64 = 9.81;

/// A fixed floor of 300 x 1 cells (3 m long, 300 surface edges on top) and an elastic 6 x 6
/// block resting on it (bottom at exactly the contact distance above the floor, so it
/// settles under gravity with no impact), moving at `v0` along the floor.
fn slide_scene(v0: f64, friction: f64) -> (Sim, usize) {
    let mut s = Scene::default();
    let floor = s.add_block(Point::new(0.0, -H), 300, 1, H, 0.0, Vector::new(0.0, 0.0));
    for i in s.blocks[floor].clone() {
        s.fixed[i] = true;
    }
    let dc = s.default_params(0.0).distance;
    let block = s.add_block(Point::new(0.1, dc), 6, 6, H, 0.0, Vector::new(v0, 0.0));
    let params = s.default_params(friction);
    // dt = 0.8 x the bound with 6 k_p of contact at every node (still below the bound with
    // the contact's own node stiffness, which every rebuild checks).
    (Sim::new(s, params, Vector::new(0.0, -G), 0.8), block)
}

#[test]
fn frictionless_block_keeps_its_speed_over_a_long_slide() {
    let v0 = 10.0;
    let (mut sim, block) = slide_scene(v0, 0.0);
    // Slide 2 m: the 7 bottom nodes cross 200 edge junctions each, and 200 floor nodes pass
    // under the block's bottom face.
    let steps = (0.2 / sim.dt) as usize;
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut in_contact = 0;
    for k in 0..steps {
        sim.step();
        if sim.last.active > 0 {
            in_contact += 1;
        }
        if k * 100 >= steps {
            let vx = sim.scene.com_velocity(block)[0];
            vmin = vmin.min(vx);
            vmax = vmax.max(vx);
        }
    }
    let vend = sim.scene.com_velocity(block)[0];
    let x_end = sim.scene.x[sim.scene.blocks[block].start][0];
    println!(
        "frictionless slide: {} steps of {:.3e} s, {:.3} m slid, v_x from {v0} to {vend:.6} m/s (loss {:.2e}), range [{vmin:.6}, {vmax:.6}], deepest {:.3e} m",
        steps,
        sim.dt,
        x_end - 0.1,
        (v0 - vend) / v0,
        sim.last.deepest_penetration
    );
    assert!(x_end - 0.1 > 1.95, "the block did not slide far: {}", x_end - 0.1);
    // It rested on the floor the whole time (gravity holds it; no bounce off a bump).
    assert!(in_contact as f64 > 0.99 * steps as f64, "in contact {in_contact} of {steps} steps");
    // Tolerance 2 % (the brief): with normals exactly perpendicular to the face, only the
    // block's rocking (a tilt of its bottom face, 1e-7 rad here) couples normal to
    // tangential force; a bump at every junction would cost a fraction of the speed per
    // junction and fail this by far.
    assert!(((vend - v0) / v0).abs() < 0.02 && ((vmin - v0) / v0).abs() < 0.02 && ((vmax - v0) / v0).abs() < 0.02);
}

#[test]
fn block_sliding_with_friction_decelerates_at_mu_g() {
    let (mu, v0) = (0.3, 0.7);
    let (mut sim, block) = slide_scene(v0, mu);
    let e0 = sim.mechanical_energy();
    let ke0 = sim.scene.kinetic();
    let t_stop = v0 / (mu * G);
    // Fit v_x(t) by least squares over the sliding phase, [0.02, 0.8 t_stop].
    let (t0, t1) = (0.02, 0.8 * t_stop);
    let (mut n, mut st, mut sv, mut stt, mut stv) = (0.0, 0.0, 0.0, 0.0, 0.0);
    while sim.time < 1.3 * t_stop {
        sim.step();
        if sim.time > t0 && sim.time < t1 {
            let v = sim.scene.com_velocity(block)[0];
            n += 1.0;
            st += sim.time;
            sv += v;
            stt += sim.time * sim.time;
            stv += sim.time * v;
        }
    }
    let slope = (n * stv - st * sv) / (n * stt - st * st);
    let decel = -slope;
    let err = (decel - mu * G) / (mu * G);
    let vend = sim.scene.com_velocity(block);
    // Energy balance: kinetic + strain + penalty + gravity + friction work is conserved.
    let balance = (sim.mechanical_energy() + sim.friction_work - e0) / ke0;
    println!(
        "friction slide mu = {mu}: deceleration {decel:.4} m/s^2 vs mu g = {:.4} (error {:.3} %), v at 1.3 t_stop = [{:.2e}, {:.2e}] m/s, friction work {:.4} J vs initial kinetic {:.4} J, balance error {:.2e} of it",
        mu * G,
        100.0 * err,
        vend[0],
        vend[1],
        sim.friction_work,
        ke0,
        balance
    );
    // Tolerance 5 % (the brief). While sliding the law is exactly mu f_n, and the normal
    // forces sum to the weight on average, so the error left is the rocking of the block
    // (the friction couple moves the normal load forward) averaged over the fit.
    assert!(err.abs() < 0.05, "deceleration {decel} vs {}", mu * G);
    // It stops and stays stopped (no reversal by the viscous stick range).
    assert!(vend[0].abs() < 1e-3, "still moving at {}", vend[0]);
    // The friction work accounts for the kinetic energy lost, within 1 % of it (the work is
    // summed with the half-step velocities, first order in dt).
    assert!(balance.abs() < 0.01, "energy balance off by {balance} of the initial kinetic energy");
}

#[test]
fn point_masses_slide_over_edge_junctions_without_bumps() {
    // The sensitive version of the test above: with the default penalty a resting node sits
    // 1e-9 m inside d_c, so the vertex regions at the junctions are nanometres wide and
    // even a rule that double-counts a junction would go unseen. Here a soft penalty puts
    // 0.1 kg point masses 0.3 d_c deep, at 0.5 m/s, on a floor of 200 edges of uneven
    // length (nodes jittered along the face, kept collinear), tilted by 0.3 rad with gravity
    // normal to it.
    let theta: f64 = 0.3;
    let (t, nrm) = (Vector::new(theta.cos(), theta.sin()), Vector::new(-theta.sin(), theta.cos()));
    let mut s = Scene::default();
    let floor = s.add_block(Point::new(0.0, -H), 200, 1, H, 0.0, Vector::new(0.0, 0.0));
    let mut rng = Rng(11);
    for i in s.blocks[floor].clone() {
        s.fixed[i] = true;
        let (mut u, w) = (s.x[i][0], s.x[i][1]);
        if u > 0.0 && u < 1.99 {
            u += rng.range(-0.3, 0.3) * H;
        }
        s.x[i] = Point::from(u * t + w * nrm);
    }
    let dc = s.default_params(0.0).distance;
    let (m, v0, depth) = (0.1, 0.5, 0.3 * dc);
    let kp = m * G / depth;
    let pts: Vec<usize> = (0..5)
        .map(|k| {
            let (u, w) = (0.05 + 0.013 * k as f64, dc - depth);
            s.add_point(Point::from(u * t + w * nrm), v0 * t, m)
        })
        .collect();
    let mut params = s.default_params(0.0);
    params.stiffness = kp;
    let mut sim = Sim::new(s, params, -G * nrm, 0.5);
    let (mut worst, mut deepest, mut steps) = (0.0f64, 0.0f64, 0);
    while sim.time < 1.5 / v0 {
        sim.step();
        steps += 1;
        deepest = deepest.max(sim.last.deepest_penetration);
        for &i in &pts {
            let vt = sim.scene.v[i][0] * t[0] + sim.scene.v[i][1] * t[1];
            worst = worst.max((vt - v0).abs() / v0);
        }
    }
    let slid = (sim.scene.x[pts[0]][0] * t[0] + sim.scene.x[pts[0]][1] * t[1]) - 0.05;
    println!(
        "point masses on a jittered tilted face: {steps} steps, {slid:.3} m slid, worst tangential speed change {worst:.2e}, deepest {:.3} d_c",
        deepest / dc
    );
    assert!(slid > 1.4);
    // Contact was real: about 0.3 d_c deep (plus the small normal bounce).
    assert!(deepest > 0.25 * dc && deepest < 0.5 * dc, "deepest {deepest}");
    // Smooth: the normal is exactly perpendicular to the face on edges and at vertices, so
    // the tangential speed changes by round-off only (1e-9 allows for the rounding of the
    // tilted coordinates). Mutations checked while writing this test: taking a vertex
    // contact inside an edge's slab (a junction counted twice), or letting the face's nodes
    // push a point by a node-to-node law, both change the speed by order 1 (the points stall
    // and bounce off the junctions) and fail it.
    assert!(worst < 1e-9, "tangential speed changed by {worst}");
}
