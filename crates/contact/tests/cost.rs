//! Required test (8): the cost grows linearly. Times a rebuild + force pass for 1e4 and 1e5
//! surface nodes and prints it; asserts only on the work done (contacts and candidates per
//! node independent of the size), never on time.

use std::time::Instant;

use contact::{Contact, ContactParams};
use math::{Point, Vector};

/// `n` x `n` unit squares (two triangles each), `gap` apart, each its own piece.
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

#[test]
fn cost_per_node_is_flat_from_1e4_to_1e5_nodes() {
    let mut per_node = Vec::new();
    for n in [50, 158] {
        // d_c = 0.25, faces 0.05 apart: every face touches its neighbours' faces.
        let (x, cells, piece) = lattice(n, 0.05);
        let m = vec![1.0; x.len()];
        let v = vec![Vector::new(0.1, -0.2); x.len()];
        let mut f = vec![Vector::zeros(); x.len()];
        let mut c = Contact::new(&x, &cells, &m, ContactParams::new(0.25, 1.0e6, 0.3)).unwrap();
        c.set_pieces(&piece).unwrap();
        let t = Instant::now();
        let step = c.forces(&x, &v, 1e-3, &mut f).unwrap();
        let t_first = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let again = c.forces(&x, &v, 1e-3, &mut f).unwrap();
        let t_pass = t.elapsed().as_secs_f64();
        assert!(step.rebuilt && !again.rebuilt);
        let ns = c.surface_nodes().len() as f64;
        println!(
            "{} surface nodes: rebuild + force pass {:.3} ms ({:.0} ns/node), force pass alone {:.3} ms ({:.0} ns/node); {} active, {} candidates",
            ns,
            1e3 * t_first,
            1e9 * t_first / ns,
            1e3 * t_pass,
            1e9 * t_pass / ns,
            step.active,
            step.candidates
        );
        per_node.push((step.active as f64 / ns, step.candidates as f64 / ns));
    }
    // The work per node is the same at both sizes (up to the lattice's border, 3 %): the
    // grid adds no per-pair search cost that grows with n.
    let (a, b) = (per_node[0], per_node[1]);
    assert!((a.0 - b.0).abs() < 0.05 * b.0 && (a.1 - b.1).abs() < 0.05 * b.1, "{per_node:?}");
}
