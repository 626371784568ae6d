//! Cost of the contact stage per surface node: a lattice of square pieces (two triangles
//! each, every node on a surface), 0.2 d_c apart so that every face touches its neighbours.
//! Prints the time of a surface extraction, a candidate rebuild (grid + lists), and a force
//! pass (frictionless and with friction), in ns per surface node, for 1e4 .. 1e6 nodes.
//!
//!     cargo run --release -p contact --example contact_bench [max_nodes]

use std::time::Instant;

use contact::{Contact, ContactParams};
use math::{Point, Vector};

/// `n` x `n` unit squares, `gap` apart, each its own piece; returns (positions, cells,
/// pieces).
fn lattice(n: usize, gap: f64) -> (Vec<Point>, Vec<[usize; 3]>, Vec<u32>) {
    let (mut x, mut cells, mut piece) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..n {
            let (ox, oy) = (i as f64 * (1.0 + gap), j as f64 * (1.0 + gap));
            let b = x.len();
            x.extend(math::points(&[[ox, oy], [ox + 1.0, oy], [ox + 1.0, oy + 1.0], [ox, oy + 1.0]]));
            cells.push([b, b + 1, b + 2]);
            cells.push([b, b + 2, b + 3]);
            piece.extend([(j * n + i) as u32; 4]);
        }
    }
    (x, cells, piece)
}

fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..reps {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.unwrap())
}

fn main() {
    let max: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    println!(
        "{:>9} {:>9} {:>10} {:>10} {:>10} {:>10}  (ns per surface node)",
        "nodes", "active", "surfaces", "rebuild", "forces", "friction"
    );
    let mut nodes = 10_000;
    while nodes <= max {
        let n = ((nodes / 4) as f64).sqrt().round() as usize;
        let (x, cells, piece) = lattice(n, 0.2 * 0.25);
        let m = vec![1.0; x.len()];
        let v: Vec<Vector> = (0..x.len()).map(|i| Vector::new((i % 7) as f64 * 0.1, (i % 5) as f64 * -0.1)).collect();
        let mut f = vec![Vector::zeros(); x.len()];
        let ns = x.len() as f64;
        let mut c = Contact::new(&x, &cells, &m, ContactParams::new(0.25, 1.0e6, 0.0)).unwrap();
        let (t_surf, _) = best_of(3, || {
            let mut c2 = c.clone();
            c2.set_pieces(&piece).unwrap();
        });
        c.set_pieces(&piece).unwrap();
        let (t_build, _) = best_of(3, || c.rebuild(&x).unwrap());
        let (t_force, step) = best_of(5, || c.forces(&x, &v, 1e-3, &mut f).unwrap());
        assert!(!step.rebuilt);
        let mut cf = Contact::new(&x, &cells, &m, ContactParams::new(0.25, 1.0e6, 0.3)).unwrap();
        cf.set_pieces(&piece).unwrap();
        cf.rebuild(&x).unwrap();
        let (t_fric, _) = best_of(5, || cf.forces(&x, &v, 1e-3, &mut f).unwrap());
        println!(
            "{:>9} {:>9} {:>10.1} {:>10.1} {:>10.1} {:>10.1}",
            x.len(),
            step.active,
            1e9 * t_surf / ns,
            1e9 * t_build / ns,
            1e9 * t_force / ns,
            1e9 * t_fric / ns
        );
        nodes *= 10;
    }
}
