//! Point location, simplicity and exact signed area.

use cgal_bridge::{Side, is_simple, locate, locate_many, signed_area};

mod common;
use common::{Lcg, unit_square};

#[test]
fn locate_square_inside_boundary_outside() {
    let sq = unit_square();
    assert_eq!(locate([0.5, 0.5], &sq), Side::Inside);
    assert_eq!(locate([0.0, 0.5], &sq), Side::Boundary);
    assert_eq!(locate([1.0, 1.0], &sq), Side::Boundary);
    assert_eq!(locate([0.3, 0.0], &sq), Side::Boundary);
    assert_eq!(locate([1.5, 0.5], &sq), Side::Outside);
    assert_eq!(locate([-1e-300, 0.5], &sq), Side::Outside);
    assert_eq!(locate([1e-300, 0.5], &sq), Side::Inside);
    // Clockwise orientation gives the same answers.
    let cw: Vec<[f64; 2]> = sq.iter().rev().copied().collect();
    assert_eq!(locate([0.5, 0.5], &cw), Side::Inside);
    assert_eq!(locate([1.0, 0.25], &cw), Side::Boundary);
}

#[test]
fn locate_exact_on_slanted_edge() {
    // A triangle with the hypotenuse on y = x, from (0, 0) to (3, 3).
    let tri = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]];
    let x = 0.1; // not representable: still exactly on y = x as a double pair (x, x)
    assert_eq!(locate([x, x], &tri), Side::Boundary);
    let above = f64::from_bits(x.to_bits() + 1);
    assert_eq!(locate([x, above], &tri), Side::Outside);
    let below = f64::from_bits(x.to_bits() - 1);
    assert_eq!(locate([x, below], &tri), Side::Inside);
}

#[test]
fn locate_non_convex_and_batched() {
    // U shape: the notch is outside.
    let u = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [2.0, 3.0], [2.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]];
    let pts = [[0.5, 2.5], [1.5, 2.5], [2.5, 2.5], [1.5, 1.0], [1.5, 0.5], [2.0, 2.0], [4.0, 0.0], [f64::NAN, 1.0]];
    let want = [
        Side::Inside,
        Side::Outside,
        Side::Inside,
        Side::Boundary,
        Side::Inside,
        Side::Boundary,
        Side::Outside,
        Side::Outside,
    ];
    assert_eq!(locate_many(&pts, &u), want);
    for (p, w) in pts.iter().zip(want) {
        assert_eq!(locate(*p, &u), w);
    }
    // Batched and single agree on many random points.
    let mut rng = Lcg(7);
    let many: Vec<[f64; 2]> = (0..5000).map(|_| [rng.range(-0.5, 3.5), rng.range(-0.5, 3.5)]).collect();
    let batched = locate_many(&many, &u);
    for (p, s) in many.iter().zip(&batched) {
        assert_eq!(locate(*p, &u), *s);
    }
    assert!(batched.contains(&Side::Inside) && batched.contains(&Side::Outside));
}

#[test]
fn degenerate_polygons_do_not_crash() {
    assert_eq!(locate([0.0, 0.0], &[]), Side::Outside);
    assert_eq!(locate([0.0, 0.0], &[[0.0, 0.0]]), Side::Boundary);
    assert_eq!(locate([0.5, 0.5], &[[0.0, 0.0], [1.0, 1.0]]), Side::Boundary);
    assert_eq!(locate([0.5, 0.6], &[[0.0, 0.0], [1.0, 1.0]]), Side::Outside);
    assert_eq!(locate([0.5, 0.5], &[[0.0, 0.0], [f64::INFINITY, 0.0], [0.0, 1.0]]), Side::Outside);
    assert!(!is_simple(&[]));
    assert!(!is_simple(&[[0.0, 0.0], [1.0, 0.0]]));
    assert_eq!(signed_area(&[[0.0, 0.0], [1.0, 0.0]]), 0.0);
    assert!(signed_area(&[[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]).is_nan());
}

#[test]
fn simplicity() {
    assert!(is_simple(&unit_square()));
    // Bow tie.
    assert!(!is_simple(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]));
    // Repeated vertex.
    assert!(!is_simple(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]]));
    // All collinear.
    assert!(!is_simple(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]));
    // A vertex touching another edge.
    assert!(!is_simple(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.0], [0.0, 2.0]]));
    // A notch one ulp away from touching is simple.
    let eps = f64::from_bits(1); // the smallest positive double
    assert!(is_simple(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, eps], [0.0, 2.0]]));
    // Collinear vertex on an edge is fine; clockwise is still simple.
    assert!(is_simple(&[[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0]]));
    assert!(is_simple(&[[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]));
    assert!(!is_simple(&[[0.0, 0.0], [f64::NAN, 1.0], [1.0, 1.0]]));
}

#[test]
fn signed_area_is_exact() {
    assert_eq!(signed_area(&unit_square()), 1.0);
    let cw: Vec<[f64; 2]> = unit_square().iter().rev().copied().collect();
    assert_eq!(signed_area(&cw), -1.0);
    // Far from the origin the shoelace sum cancels catastrophically in doubles.
    let o = 1.0e15;
    let tri = [[o, o], [o + 1.0, o], [o, o + 1.0]];
    assert_eq!(signed_area(&tri), 0.5);
    let naive: f64 = (0..3)
        .map(|i| {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0;
    assert_ne!(naive, 0.5, "the example should defeat a naive sum");
    // Rounded once: 0.1 * 0.1 as a rectangle area is the exact product of the two doubles,
    // rounded once (which here equals the rounded f64 product).
    let r = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]];
    assert_eq!(signed_area(&r), 0.1 * 0.1);
    // A sliver one ulp wide at 1e150: the exact area is X * ulp(X) (one rounding).
    let x = 1e150f64;
    let next = f64::from_bits(x.to_bits() + 1);
    let d = next - x;
    let t = [[x, x], [x, -x], [next, 0.0]];
    assert_eq!(signed_area(&t), x * d);
}
