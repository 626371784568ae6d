//! Helpers shared by the integration tests: a deterministic LCG and checks on a tiling.
#![allow(dead_code)]

use cgal_bridge::{ClippedCell, Orientation, Side, is_simple, locate, orientation, signed_area};

/// A 64-bit linear congruential generator (Knuth's MMIX constants): deterministic and
/// dependency-free.
pub struct Lcg(pub u64);

impl Lcg {
    /// The next raw state.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0
    }

    /// A uniform double in [0, 1) from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform double in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// `count` distinct seeds strictly inside `outline`, by rejection in its bounding box.
pub fn random_seeds(rng: &mut Lcg, outline: &[[f64; 2]], count: usize) -> Vec<[f64; 2]> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for v in outline {
        x0 = x0.min(v[0]);
        x1 = x1.max(v[0]);
        y0 = y0.min(v[1]);
        y1 = y1.max(v[1]);
    }
    let mut seeds: Vec<[f64; 2]> = Vec::with_capacity(count);
    while seeds.len() < count {
        let p = [rng.range(x0, x1), rng.range(y0, y1)];
        if locate(p, outline) == Side::Inside && !seeds.contains(&p) {
            seeds.push(p);
        }
    }
    seeds
}

/// Every structural property a clipped Voronoi tiling must have. `axis_aligned` outlines
/// let vertices on the outline be checked exactly (a vertex on a slanted edge is rounded).
pub fn check_tiling(cells: &[ClippedCell], seeds: &[[f64; 2]], outline: &[[f64; 2]], axis_aligned: bool) {
    let total: f64 = cells.iter().map(|c| c.area).sum();
    let expected = signed_area(outline);
    assert!(((total - expected) / expected).abs() <= 1e-12, "areas sum to {total}, outline area {expected}");

    // Seeds in order, every seed has a piece, and the seed lies in (one of) its piece(s).
    for w in cells.windows(2) {
        assert!(w[0].seed <= w[1].seed, "cells not ordered by seed");
    }
    for (s, &seed) in seeds.iter().enumerate() {
        let mine: Vec<&ClippedCell> = cells.iter().filter(|c| c.seed == s).collect();
        assert!(!mine.is_empty(), "seed {s} has no cell");
        // On a slanted outline edge the rounded vertices may leave a seed that lies on (or
        // within rounding of) the edge a hair outside: allow that distance there.
        assert!(
            mine.iter().any(|c| locate(seed, &c.polygon) != Side::Outside
                || (!axis_aligned && boundary_distance(seed, &c.polygon) < 1e-14)),
            "seed {s} at {seed:?} is in none of its pieces"
        );
    }

    for (k, c) in cells.iter().enumerate() {
        let p = &c.polygon;
        assert!(p.len() >= 3, "cell {k} has {} vertices", p.len());
        assert!(is_simple(p), "cell {k} is not simple: {p:?}");
        let a = signed_area(p);
        assert!(a > 0.0, "cell {k} is not counter-clockwise");
        assert!((a - c.area).abs() <= 1e-12 * expected, "cell {k}: area {} but its rounded polygon has {a}", c.area);
        // Starts at its lowest-then-leftmost vertex; no repeats, no collinear triples.
        let start = p[0];
        for v in p.iter().skip(1) {
            assert!(
                v[1] > start[1] || (v[1] == start[1] && v[0] > start[0]),
                "cell {k} does not start at its lowest-then-leftmost vertex"
            );
        }
        let n = p.len();
        for i in 0..n {
            let (u, v, w) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
            assert_ne!(u, v, "cell {k} repeats a vertex");
            assert_ne!(orientation(u, v, w), Orientation::Collinear, "cell {k} has a collinear vertex");
        }
        // Inside the outline.
        for v in p {
            if axis_aligned {
                assert_ne!(locate(*v, outline), Side::Outside, "cell {k} vertex {v:?} outside");
            }
        }
        // Voronoi property: each vertex is (to rounding) nearest to the cell's own seed.
        let own = seeds[c.seed];
        for v in p {
            let d_own = dist2(*v, own);
            for (j, &s) in seeds.iter().enumerate() {
                assert!(
                    d_own <= dist2(*v, s) * (1.0 + 1e-9) + 1e-24,
                    "cell {k} (seed {}) vertex {v:?} is nearer seed {j}",
                    c.seed
                );
            }
        }
        // Neighbours: sorted, no self, symmetric, and sharing a segment of their edges.
        for w in c.neighbours.windows(2) {
            assert!(w[0] < w[1], "cell {k}: neighbours not sorted / repeated");
        }
        for &j in &c.neighbours {
            assert_ne!(j, k, "cell {k} is its own neighbour");
            assert!(j < cells.len(), "cell {k}: neighbour {j} out of range");
            assert!(cells[j].neighbours.contains(&k), "neighbours not symmetric: {k} -> {j}");
            assert!(shares_edge(c, &cells[j]), "neighbours {k}, {j} share no edge");
        }
    }
    // Pieces with a common edge are neighbours.
    for a in 0..cells.len() {
        for b in a + 1..cells.len() {
            if shares_edge(&cells[a], &cells[b]) {
                assert!(cells[a].neighbours.contains(&b), "cells {a}, {b} share an edge but are not neighbours");
            }
        }
    }
}

/// Distance from `p` to the boundary of `polygon`.
pub fn boundary_distance(p: [f64; 2], polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
            dist2(p, [a[0] + t * dx, a[1] + t * dy]).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Squared distance.
pub fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// Whether some edge of `a` and some edge of `b` overlap in a segment of positive length
/// (collinear by the exact predicate, overlapping projections on the dominant axis).
pub fn shares_edge(a: &ClippedCell, b: &ClippedCell) -> bool {
    let edges =
        |p: &[[f64; 2]]| -> Vec<([f64; 2], [f64; 2])> { (0..p.len()).map(|i| (p[i], p[(i + 1) % p.len()])).collect() };
    let eb = edges(&b.polygon);
    edges(&a.polygon).iter().any(|&(u, v)| {
        eb.iter().any(|&(s, t)| {
            if orientation(u, v, s) != Orientation::Collinear || orientation(u, v, t) != Orientation::Collinear {
                return false;
            }
            let axis = if (v[0] - u[0]).abs() >= (v[1] - u[1]).abs() { 0 } else { 1 };
            let (lo1, hi1) = (u[axis].min(v[axis]), u[axis].max(v[axis]));
            let (lo2, hi2) = (s[axis].min(t[axis]), s[axis].max(t[axis]));
            lo1.max(lo2) < hi1.min(hi2)
        })
    })
}

/// The unit square, counter-clockwise.
pub fn unit_square() -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
}

/// Bit-exact comparison of two outputs.
pub fn same_bits(a: &[ClippedCell], b: &[ClippedCell]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.seed == y.seed
                && x.neighbours == y.neighbours
                && x.area.to_bits() == y.area.to_bits()
                && x.polygon.len() == y.polygon.len()
                && x.polygon
                    .iter()
                    .zip(&y.polygon)
                    .all(|(u, v)| u[0].to_bits() == v[0].to_bits() && u[1].to_bits() == v[1].to_bits())
        })
}
