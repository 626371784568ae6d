//! Plain f64 polygon helpers for validating scenario outlines. Exact predicates (CGAL, through
//! the bridge) are used where nodes are assigned to blocks; outlines typed by people are small
//! and far from degenerate, so f64 with a relative tolerance is enough to reject bad ones.

/// A point in the plane (m).
pub type Point = [f64; 2];

/// Signed area (m^2): positive for counter-clockwise vertex order.
pub fn signed_area(poly: &[Point]) -> f64 {
    let n = poly.len();
    let mut twice = 0.0;
    for i in 0..n {
        let [x0, y0] = poly[i];
        let [x1, y1] = poly[(i + 1) % n];
        twice += x0 * y1 - x1 * y0;
    }
    0.5 * twice
}

/// Area-weighted centroid (m).
pub fn centroid(poly: &[Point]) -> Point {
    let n = poly.len();
    let (mut cx, mut cy, mut a2) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let [x0, y0] = poly[i];
        let [x1, y1] = poly[(i + 1) % n];
        let c = x0 * y1 - x1 * y0;
        a2 += c;
        cx += (x0 + x1) * c;
        cy += (y0 + y1) * c;
    }
    [cx / (3.0 * a2), cy / (3.0 * a2)]
}

fn cross(o: Point, a: Point, b: Point) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Length scale of a polygon, for relative tolerances.
fn scale(poly: &[Point]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in poly {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE)
}

/// Do segments ab and cd intersect (touching counts)? `eps` is an area tolerance.
fn segments_touch(a: Point, b: Point, c: Point, d: Point, eps: f64) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    let sgn = |v: f64| {
        if v > eps {
            1
        } else if v < -eps {
            -1
        } else {
            0
        }
    };
    let (s1, s2, s3, s4) = (sgn(d1), sgn(d2), sgn(d3), sgn(d4));
    if s1 * s2 < 0 && s3 * s4 < 0 {
        return true;
    }
    let on = |p: Point, q: Point, r: Point| {
        r[0] >= p[0].min(q[0]) - eps.sqrt()
            && r[0] <= p[0].max(q[0]) + eps.sqrt()
            && r[1] >= p[1].min(q[1]) - eps.sqrt()
            && r[1] <= p[1].max(q[1]) + eps.sqrt()
    };
    (s1 == 0 && on(c, d, a)) || (s2 == 0 && on(c, d, b)) || (s3 == 0 && on(a, b, c)) || (s4 == 0 && on(a, b, d))
}

/// The first pair of non-adjacent edges (i, j) that touch or cross, if any: a simple polygon
/// has none. Also catches repeated vertices (zero-length edges touch their neighbours).
pub fn self_intersection(poly: &[Point]) -> Option<(usize, usize)> {
    let n = poly.len();
    let s = scale(poly);
    let eps = 1e-12 * s * s;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[0] - b[0]).hypot(a[1] - b[1]) <= 1e-12 * s {
            return Some((i, i));
        }
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue; // adjacent through the closing edge
            }
            let (c, d) = (poly[j], poly[(j + 1) % n]);
            if segments_touch(a, b, c, d, eps) {
                return Some((i, j));
            }
        }
    }
    None
}

/// Where a point lies relative to a polygon, with a tolerance band of `tol` (m) for the boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    Inside,
    Boundary,
    Outside,
}

/// Distance (m) from p to the segment ab.
pub fn distance_to_segment(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Distance (m) from p to the outline of a polygon.
pub fn distance_to_outline(p: Point, poly: &[Point]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| distance_to_segment(p, poly[i], poly[(i + 1) % n])).fold(f64::INFINITY, f64::min)
}

/// Point location by crossing number, with points within `tol` of the outline on the boundary.
pub fn locate(p: Point, poly: &[Point], tol: f64) -> Location {
    if distance_to_outline(p, poly) <= tol {
        return Location::Boundary;
    }
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    if inside { Location::Inside } else { Location::Outside }
}

/// Smallest distance (m) between the outlines of two polygons; 0 when their edges cross.
pub fn outline_distance(p: &[Point], q: &[Point]) -> f64 {
    let (n, m) = (p.len(), q.len());
    let s = scale(p).max(scale(q));
    let eps = 1e-12 * s * s;
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        for j in 0..m {
            let (c, d) = (q[j], q[(j + 1) % m]);
            if segments_touch(a, b, c, d, eps) {
                return 0.0;
            }
            best = best
                .min(distance_to_segment(a, c, d))
                .min(distance_to_segment(b, c, d))
                .min(distance_to_segment(c, a, b))
                .min(distance_to_segment(d, a, b));
        }
    }
    best
}

/// Do two simple polygons share interior area? (Edges crossing, or one inside the other.)
/// Touching along an edge does not count as overlap.
pub fn interiors_overlap(p: &[Point], q: &[Point]) -> bool {
    let tol = 1e-9 * scale(p).max(scale(q));
    // A vertex of one strictly inside the other, or an edge midpoint strictly inside.
    let probe = |a: &[Point], b: &[Point]| {
        let n = a.len();
        (0..n).any(|i| {
            let (u, v) = (a[i], a[(i + 1) % n]);
            let mid = [0.5 * (u[0] + v[0]), 0.5 * (u[1] + v[1])];
            locate(u, b, tol) == Location::Inside || locate(mid, b, tol) == Location::Inside
        })
    };
    if probe(p, q) || probe(q, p) {
        return true;
    }
    // Proper crossings of edges (d1 * d2 has units of area squared).
    let s = scale(p).max(scale(q));
    let e = (1e-12 * s * s).powi(2);
    let (n, m) = (p.len(), q.len());
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        for j in 0..m {
            let (c, d) = (q[j], q[(j + 1) % m]);
            let (d1, d2) = (cross(c, d, a), cross(c, d, b));
            let (d3, d4) = (cross(a, b, c), cross(a, b, d));
            if d1 * d2 < -e && d3 * d4 < -e {
                return true;
            }
        }
    }
    // Identical polygons: the centroid of one inside the other.
    locate(centroid(p), q, tol) == Location::Inside
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [Point; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

    #[test]
    fn area_and_centroid_of_unit_square() {
        assert_eq!(signed_area(&SQUARE), 1.0);
        assert_eq!(centroid(&SQUARE), [0.5, 0.5]);
        let mut cw = SQUARE.to_vec();
        cw.reverse();
        assert_eq!(signed_area(&cw), -1.0);
    }

    #[test]
    fn bow_tie_is_not_simple_and_square_is() {
        assert_eq!(self_intersection(&SQUARE), None);
        let bow = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(self_intersection(&bow).is_some());
        let repeated = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(self_intersection(&repeated).is_some());
    }

    #[test]
    fn location_and_overlap() {
        assert_eq!(locate([0.5, 0.5], &SQUARE, 1e-9), Location::Inside);
        assert_eq!(locate([1.0, 0.5], &SQUARE, 1e-9), Location::Boundary);
        assert_eq!(locate([1.5, 0.5], &SQUARE, 1e-9), Location::Outside);
        let right: Vec<Point> = SQUARE.iter().map(|p| [p[0] + 1.0, p[1]]).collect();
        assert!(!interiors_overlap(&SQUARE, &right), "edge contact is not overlap");
        assert_eq!(outline_distance(&SQUARE, &right), 0.0);
        let shifted: Vec<Point> = SQUARE.iter().map(|p| [p[0] + 0.5, p[1] + 0.25]).collect();
        assert!(interiors_overlap(&SQUARE, &shifted));
        assert!(interiors_overlap(&SQUARE, &SQUARE));
        let far: Vec<Point> = SQUARE.iter().map(|p| [p[0], p[1] + 1.5]).collect();
        assert!((outline_distance(&SQUARE, &far) - 0.5).abs() < 1e-15);
        let small = [[0.25, 0.25], [0.5, 0.25], [0.5, 0.5], [0.25, 0.5]];
        assert!(interiors_overlap(&SQUARE, &small), "containment is overlap");
    }
}
