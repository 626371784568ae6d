//! (a) Exact orientation where a naive f64 determinant fails.

use cgal_bridge::{Orientation, orientation};

/// The sign of (b - a) x (c - a) computed exactly: every coordinate here is an integer
/// multiple of 2^-53 below 2^5, so scaled by 2^53 it is an integer below 2^58 and the
/// determinant fits an i128.
fn exact(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Orientation {
    let s = |v: f64| -> i128 {
        let scaled = v * (1u64 << 53) as f64; // exact: a power-of-two scaling
        assert_eq!(scaled.fract(), 0.0, "test coordinate is not on the 2^-53 grid");
        scaled as i128
    };
    let (ax, ay, bx, by, cx, cy) = (s(a[0]), s(a[1]), s(b[0]), s(b[1]), s(c[0]), s(c[1]));
    let det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    match det.signum() {
        1 => Orientation::CounterClockwise,
        -1 => Orientation::Clockwise,
        _ => Orientation::Collinear,
    }
}

fn naive(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Orientation {
    let det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if det > 0.0 {
        Orientation::CounterClockwise
    } else if det < 0.0 {
        Orientation::Clockwise
    } else {
        Orientation::Collinear
    }
}

#[test]
fn near_collinear_grid_on_y_equals_x() {
    // The classic experiment: p = (0.5 + i u, 0.5 + j u) against the line through
    // (12, 12) and (24, 24), with u = 2^-53 (the spacing of doubles just above 0.5).
    let u = 1.0 / (1u64 << 53) as f64;
    let (q, r) = ([12.0, 12.0], [24.0, 24.0]);
    let mut naive_wrong = 0;
    let mut seen = [0usize; 3];
    for i in 0..64 {
        for j in 0..64 {
            let p = [0.5 + i as f64 * u, 0.5 + j as f64 * u];
            let truth = exact(p, q, r);
            assert_eq!(orientation(p, q, r), truth, "p = {p:?}");
            // Every permutation is consistent.
            assert_eq!(orientation(q, r, p), truth);
            assert_eq!(orientation(r, p, q), truth);
            let flipped = match truth {
                Orientation::Clockwise => Orientation::CounterClockwise,
                Orientation::CounterClockwise => Orientation::Clockwise,
                Orientation::Collinear => Orientation::Collinear,
            };
            assert_eq!(orientation(q, p, r), flipped);
            if naive(p, q, r) != truth {
                naive_wrong += 1;
            }
            seen[match truth {
                Orientation::Clockwise => 0,
                Orientation::Collinear => 1,
                Orientation::CounterClockwise => 2,
            }] += 1;
        }
    }
    // The test only means something if plain doubles get it wrong here.
    assert!(naive_wrong > 100, "naive determinant wrong only {naive_wrong} times");
    assert!(seen.iter().all(|&n| n > 0), "not all three outcomes exercised: {seen:?}");
}

#[test]
fn exactly_collinear_points_with_large_coordinates() {
    // Integers below 2^53: b = a + d and c = a + 3 d exactly, so the points are collinear,
    // though the determinant's products (about 1e31) round in doubles.
    let a = [3.0e15 + 1.0, 7.0e15 + 3.0];
    let d = [12345.0, 67891.0];
    let b = [a[0] + d[0], a[1] + d[1]];
    let c = [a[0] + 3.0 * d[0], a[1] + 3.0 * d[1]];
    assert_eq!(orientation(a, b, c), Orientation::Collinear);
    // One unit off the line either way.
    assert_eq!(orientation(a, b, [c[0], c[1] + 1.0]), Orientation::CounterClockwise);
    assert_eq!(orientation(a, b, [c[0], c[1] - 1.0]), Orientation::Clockwise);
}

#[test]
fn random_small_perturbations_match_i128_reference() {
    let mut state = 0x9E3779B97F4A7C15u64;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) as i64
    };
    let u = 1.0 / (1u64 << 53) as f64;
    for _ in 0..20_000 {
        // Points within 2^-33 of (0.5, 0.5), on or one ulp off y = x: the 2^-53 grid holds
        // every double in [0.5, 1).
        let t = |k: i64| 0.5 + ((k.rem_euclid(1 << 20)) as f64) * u;
        let base = next();
        let a = [t(base), t(base)];
        let b = [t(base + 4096 * 7), t(base + 4096 * 7 + next().rem_euclid(3) - 1)];
        let c = [t(base + 4096 * 13), t(base + 4096 * 13 + next().rem_euclid(3) - 1)];
        assert_eq!(orientation(a, b, c), exact(a, b, c), "{a:?} {b:?} {c:?}");
    }
}

#[test]
fn non_finite_is_collinear_not_a_crash() {
    assert_eq!(orientation([f64::NAN, 0.0], [1.0, 0.0], [0.0, 1.0]), Orientation::Collinear);
    assert_eq!(orientation([0.0, 0.0], [f64::INFINITY, 0.0], [0.0, 1.0]), Orientation::Collinear);
}

#[test]
fn simple_turns() {
    assert_eq!(orientation([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Orientation::CounterClockwise);
    assert_eq!(orientation([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]), Orientation::Clockwise);
    assert_eq!(orientation([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]), Orientation::Collinear);
    assert_eq!(orientation([1.0, 1.0], [1.0, 1.0], [2.0, 5.0]), Orientation::Collinear);
}
