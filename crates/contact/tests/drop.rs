//! Required test (1): a block dropped on another block under gravity never passes through it,
//! and the deepest penetration d_c - g stays under d_c / 4 with the default penalty.

mod common;
use common::*;

/// Drops an elastic 10 x 10 block (1 cm cells) onto a 30 x 8 block whose bottom row is fixed,
/// with the given initial downward speed and tilt, and returns (deepest penetration / d_c,
/// number of steps with a contact).
fn drop(speed: f64, angle: f64, overhang: bool, duration: f64) -> (f64, usize) {
    let mut s = Scene::default();
    let lower = s.add_block(Point::new(0.0, 0.0), 30, 8, H, 0.0, Vector::new(0.0, 0.0));
    for i in s.blocks[lower].clone() {
        if s.x[i][1] == 0.0 {
            s.fixed[i] = true;
        }
    }
    let dc = s.default_params(0.0).distance;
    // The tilted block's lowest corner sits half a block diagonal lower than its centre.
    let drop_x = if overhang { 0.25 } else { 0.1 };
    let half_diag = 0.5 * 0.1 * 2f64.sqrt();
    let centre_y = 0.08 + 2.0 * dc + if angle != 0.0 { half_diag } else { 0.05 };
    let upper = s.add_block(Point::new(drop_x, centre_y - 0.05), 10, 10, H, angle, Vector::new(0.0, -speed));
    let params = s.default_params(0.0);
    let mut sim = Sim::new(s, params, Vector::new(0.0, -9.81), 0.5);
    let steps = (duration / sim.dt) as usize;
    let (mut deepest, mut in_contact) = (0.0f64, 0);
    for _ in 0..steps {
        sim.step();
        deepest = deepest.max(sim.last.deepest_penetration);
        if sim.last.active > 0 {
            in_contact += 1;
        }
        // Never through: no node of the upper block inside the lower block's outline.
        for i in sim.scene.blocks[upper].clone() {
            assert!(
                !sim.scene.inside_block(lower, sim.scene.x[i]),
                "node {i} passed into the lower block at t = {}",
                sim.time
            );
        }
        for i in sim.scene.blocks[lower].clone() {
            assert!(
                !sim.scene.inside_block(upper, sim.scene.x[i]),
                "node {i} passed into the upper block at t = {}",
                sim.time
            );
        }
    }
    println!(
        "drop v = {speed} m/s, tilt {angle:.2} rad, overhang {overhang}: deepest penetration {:.3e} m = {:.4} d_c, {in_contact} steps in contact, dt = {:.3e} s, min bound/dt {:.2}, {} rebuilds",
        deepest,
        deepest / dc,
        sim.dt,
        sim.min_bound_ratio,
        sim.rebuilds
    );
    (deepest / dc, in_contact)
}

#[test]
fn block_dropped_flat_on_a_block_stays_out_of_it() {
    // 2 m/s is a drop from 20 cm; the block overhangs the lower block's corner, so the
    // lower corner node presses into the upper block's bottom face and the upper corner
    // sits on the lower face. Expected penetration about v sqrt(m / k_p) ~ 1e-5 m, far
    // below d_c / 4 = 1.25e-3 m; a missed contact would instead let it fall through.
    let (pen, steps) = drop(2.0, 0.0, true, 0.012);
    assert!(steps > 0, "the block never reached the lower one");
    assert!(pen < 0.25, "penetration {pen} d_c");
}

#[test]
fn tilted_block_dropped_fast_on_its_corner_stays_out() {
    // Corner first at 20 m/s (one node takes the impact; vertex and edge contacts both
    // occur as the block rotates onto its face): the hardest case for the penalty.
    let (pen, steps) = drop(20.0, 0.4, false, 0.004);
    assert!(steps > 0, "the block never reached the lower one");
    assert!(pen < 0.25, "penetration {pen} d_c");
}
