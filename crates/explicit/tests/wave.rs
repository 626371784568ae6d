//! (b) Wave speed in a long bar.
//!
//! What the calibration implies (plane stress, lambda = 3, k l0^2 = lambda E V / 3 for each
//! bond of a triangle of volume V): a uniform small strain eps stretches a bond of direction
//! n by D = n . eps . n, so a triangle stores (lambda E V / 6) sum_{its bonds} D^2. Per
//! lattice, with a = eps_xx, b = eps_yy, c = eps_xy:
//! - right triangles (bonds at 0, 90, 45 deg): W = (E / 2) [a^2 + b^2 + ((a + b) / 2 + c)^2].
//!   Uniaxial stress (sigma_yy = sigma_xy = 0) needs b = 0, c = -a / 2 and gives
//!   sigma_xx = E a: a bar with free sides carries the 1D bar speed sqrt(E / rho) in the
//!   long-wave limit (the shear the coupling asks for is free to develop in a bar).
//! - criss-cross (bonds at 0, 90 and +-45 deg, weights 2 : 2 : 4 : 4):
//!   W = (E / 2) (a^2 + b^2 + a b + 2 c^2). Uniaxial stress needs b = -a / 2 (nu = 1/2) and
//!   gives sigma_xx = (3/4) E a: the bar speed is sqrt(3 E / (4 rho)) = 0.866 c0. Under
//!   uniaxial strain (b = 0: the sides held in y) sigma_xx = E a exactly: speed c0.
//!
//! The isotropic nu = 1/3 of docs/physics.md is an unstructured-mesh property; these structured
//! lattices are anisotropic, which is why the expected speed depends on the mesh.
//!
//! Measurement: a block of the bar's first 5 cm is given v0 = 1 m/s along x; half of it runs
//! down the bar as a pulse of plateau v0 / 2 (the other half reflects off the free end and
//! follows). The arrival time at a gauge (mean x velocity of the nodes of one column) is the
//! first crossing of 1/3 of the plateau, interpolated within the step: for the dispersive
//! front of a discrete lattice (an Airy-function step) the 1/3 level is the one that travels
//! exactly at the long-wave speed, so that two gauges 1.5 m apart give the speed with no
//! offset from the pulse's own length or the front's spreading. Tolerance 3 % (the brief's);
//! measured errors are below 0.1 %, and a wrong mass (rho V / 2 per node) or stiffness factor
//! moves the speed by 20 % or more.

mod common;
use common::*;
use explicit::{ExplicitOptions, ExplicitSolver, FixedDof, TimeStep};

/// Speed between gauges at x = 1.0 m and x = 2.5 m of a 3 m bar with `ny` cells across.
fn measured_speed(mesh: PlateMesh, ny: usize, sides_held: bool) -> f64 {
    let (nx, h) = (600usize, 0.005);
    let model = plate(nx, ny, h, mesh).build();
    let laws = elastic();
    let b = bound(&model, &laws);
    let v0 = 1.0;
    let v: Vec<Vector> =
        model.nodes.iter().map(|p| if p.x < 0.05 - 1e-9 { Vector::new(v0, 0.0) } else { Vector::zeros() }).collect();
    let fixed: Vec<FixedDof> =
        if sides_held { (0..model.nodes.len()).map(|n| FixedDof::fixed(n, 1)).collect() } else { Vec::new() };
    let gauges = [1.0, 2.5];
    let columns: Vec<Vec<usize>> = gauges.iter().map(|&g| nodes_where(&model, |p| (p[0] - g).abs() < 1e-9)).collect();
    assert!(columns.iter().all(|c| c.len() > ny));
    let opts = ExplicitOptions { dt: TimeStep::Fixed(0.9 * b), initial_velocity: v, fixed, ..Default::default() };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    let level = v0 / 2.0 / 3.0;
    let mut arrival = [None; 2];
    let mut prev = [0.0; 2];
    while arrival[1].is_none() {
        s.step().unwrap();
        assert!(s.time() < 3.0 / c0(), "the pulse never reached the far gauge");
        let vel = s.velocities();
        for g in 0..2 {
            let mean = columns[g].iter().map(|&n| vel[n][0]).sum::<f64>() / columns[g].len() as f64;
            if arrival[g].is_none() && mean >= level {
                arrival[g] = Some(s.time() - s.dt() * (mean - level) / (mean - prev[g]));
            }
            prev[g] = mean;
        }
    }
    (gauges[1] - gauges[0]) / (arrival[1].unwrap() - arrival[0].unwrap())
}

#[test]
fn right_triangle_bar_carries_the_1d_bar_speed() {
    for ny in [2, 4] {
        let c = measured_speed(PlateMesh::RightTriangle, ny, false);
        let err = c / c0() - 1.0;
        println!(
            "right triangles, {ny} cells wide: c = {c:.1} m/s, sqrt(E/rho) = {:.1} m/s, error {:+.3} %",
            c0(),
            100.0 * err
        );
        assert!(err.abs() < 0.03, "speed {c} vs {}", c0());
    }
}

#[test]
fn criss_cross_bar_carries_sqrt_three_quarters_e_over_rho() {
    let expected = (0.75 * E / RHO).sqrt();
    let c = measured_speed(PlateMesh::CrissCross, 4, false);
    let err = c / expected - 1.0;
    println!("criss-cross, free sides: c = {c:.1} m/s, sqrt(3E/4rho) = {expected:.1} m/s, error {:+.3} %", 100.0 * err);
    assert!(err.abs() < 0.03);
    // The same bar under uniaxial strain carries c0 = sqrt(E / rho).
    let c = measured_speed(PlateMesh::CrissCross, 4, true);
    let err = c / c0() - 1.0;
    println!("criss-cross, sides held: c = {c:.1} m/s, sqrt(E/rho) = {:.1} m/s, error {:+.3} %", c0(), 100.0 * err);
    assert!(err.abs() < 0.03);
}
