//! (f) Bit-identical results for any thread count, and for fused or single steps.

mod common;
use common::*;
use dvib::BondLaw;
use explicit::{Energies, ExplicitOptions, ExplicitSolver, FixedDof, Frame, TimeStep};

/// A model that exercises every path: > 10 node chunks (NODE_CHUNK = 1024), intra bonds that
/// break, inter bonds (two block boundaries) that fail, gravity, a nodal force, mass and
/// local damping, fixed and prescribed-velocity DOFs, an initial velocity field.
fn run(threads: usize, stepwise: bool) -> (Frame, Energies, Vec<f64>) {
    let (nx, ny, h) = (200usize, 20usize, 0.01);
    let l = nx as f64 * h;
    let mut p = plate(nx, ny, h, PlateMesh::RightTriangle);
    p.block_splits_x = vec![0.7, 1.3];
    let mut model = p.build();
    notch(&mut model, l / 2.0, 5.0 * h);
    let laws = laws(Some(1.0005), BondLaw::Exponential(dvib::Exponential { dc: 2e-4, cap: Some(1.0), failure: 10.0 }));
    let b = bound(&model, &laws);
    let mut fixed = pull_ends(&model, l, 2.0);
    fixed.extend(
        nodes_where(&model, |q| q[1] < 1e-9 && q[0] > 0.5 && q[0] < 0.6).into_iter().map(|n| FixedDof::fixed(n, 1)),
    );
    let top = nodes_where(&model, |q| q[1] > ny as f64 * h - 1e-9 && (q[0] - 1.0).abs() < 0.05);
    let v = smooth_velocity(&model, l, ny as f64 * h, 0.5);
    let opts = ExplicitOptions {
        dt: TimeStep::Fixed(0.8 * b),
        gravity: Vector::new(0.0, -9.81),
        mass_damping: 50.0,
        local_damping: 0.05,
        fixed,
        nodal_forces: top.iter().map(|&n| (n, Vector::new(0.0, -1e4))).collect(),
        initial_velocity: v,
        threads: Some(threads),
        check_interval: 37,
        ..Default::default()
    };
    let mut s = ExplicitSolver::new(model, laws, opts).unwrap();
    assert_eq!(s.threads(), threads);
    if stepwise {
        for _ in 0..600 {
            s.step().unwrap();
        }
    } else {
        s.run(250).unwrap();
        s.record().unwrap();
        s.run(350).unwrap();
    }
    let e = s.energies();
    (s.frame(), e, s.bond_forces())
}

fn bits(f: &Frame) -> Vec<u64> {
    f.displacement.iter().chain(&f.velocity).flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect()
}

#[test]
fn one_two_and_three_threads_give_the_same_bits() {
    let (f1, e1, b1) = run(1, false);
    assert!(e1.broken_intra > 0 && e1.failed_inter > 0, "every path must be exercised: {e1:?}");
    assert!(e1.damping > 0.0 && e1.reaction_work != 0.0 && e1.load_work != 0.0);
    for t in [2, 3] {
        let (f, e, b) = run(t, false);
        assert_eq!(bits(&f), bits(&f1), "{t} threads: positions or velocities differ");
        assert_eq!(f.history, f1.history);
        assert_eq!(e, e1, "{t} threads: energies differ");
        assert!(b.iter().zip(&b1).all(|(a, c)| a.to_bits() == c.to_bits()));
    }
    println!("broken {}, failed {}: 1, 2 and 3 threads bit-identical", e1.broken_intra, e1.failed_inter);
}

/// `run(n)` fuses the steps inside it; `step()` one at a time gives the same bits.
#[test]
fn fused_and_single_steps_give_the_same_bits() {
    let (f1, e1, _) = run(2, false);
    let (f2, e2, _) = run(2, true);
    assert_eq!(bits(&f1), bits(&f2));
    assert_eq!(f1.history, f2.history);
    assert_eq!(e1, e2);
}
