//! A safe Rust API over CGAL 5.5 (Debian's `libcgal-dev`), through a `cxx` bridge.
//!
//! Everything here is exact: predicates (orientation, point location, simplicity) use CGAL's
//! `Exact_predicates_inexact_constructions_kernel`, and the clipped Voronoi diagram is built
//! with `Exact_predicates_exact_constructions_kernel` and CGAL's 2D regularized Boolean
//! operations. A number that comes back as `f64` from an exact computation (an area, a
//! Voronoi vertex) is rounded once, to nearest.
//!
//! Points are `[x, y]` in any length unit (the callers use metres); polygons are vertex
//! lists without a repeated closing vertex.
//!
//! Nothing here panics on bad input: the predicates document what they return for
//! non-finite coordinates, and [`clipped_voronoi`] returns a [`BridgeError`].

#![warn(missing_docs)]

mod ffi;

use std::cmp::Ordering;

use ffi::sys as raw;

/// Everything that can go wrong in this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BridgeError {
    /// [`clipped_voronoi`] was given no seed.
    #[error("no seeds: at least one Voronoi seed is needed")]
    NoSeeds,
    /// A coordinate is NaN or infinite.
    #[error("{what} {index} has a non-finite coordinate")]
    NonFinite {
        /// Which input: `"seed"` or `"outline vertex"`.
        what: &'static str,
        /// Index of the offending point in its input slice.
        index: usize,
    },
    /// Two seeds are the same point.
    #[error("seeds {first} and {second} coincide")]
    CoincidentSeeds {
        /// The smaller index of the two.
        first: usize,
        /// The larger index of the two.
        second: usize,
    },
    /// A seed lies strictly outside the outline (seeds on the boundary are fine).
    #[error("seed {index} lies outside the outline")]
    SeedOutside {
        /// Index of the seed.
        index: usize,
    },
    /// The outline has fewer than 3 vertices.
    #[error("the outline has {len} vertices; a polygon needs at least 3")]
    OutlineTooShort {
        /// Number of vertices given.
        len: usize,
    },
    /// The outline is not a simple polygon (its edges cross or touch, or it has no area).
    #[error("the outline is not a simple polygon (edges cross, touch, or repeat a vertex)")]
    OutlineNotSimple,
    /// The outline is simple but clockwise.
    #[error("the outline is clockwise; it must be counter-clockwise")]
    OutlineClockwise,
    /// CGAL itself failed (a C++ exception, e.g. a violated precondition). A bug, reported
    /// with CGAL's message rather than a crash.
    #[error("CGAL failed: {0}")]
    Cgal(String),
}

/// The orientation of an ordered point triple.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Orientation {
    /// The triple turns right (negative signed area).
    Clockwise,
    /// The three points lie on one line (or coincide).
    Collinear,
    /// The triple turns left (positive signed area).
    CounterClockwise,
}

/// Exact orientation of the triple (a, b, c): the sign of
/// `(b - a) x (c - a)`, decided exactly (CGAL's filtered predicate on the EPICK kernel),
/// however close to collinear the points are.
///
/// Cheap enough for inner loops: one call across the bridge with six doubles.
/// A non-finite coordinate defines no orientation: the answer is then
/// [`Orientation::Collinear`].
#[inline]
pub fn orientation(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Orientation {
    if !(finite(a) && finite(b) && finite(c)) {
        return Orientation::Collinear;
    }
    match raw::orientation(a[0], a[1], b[0], b[1], c[0], c[1]) {
        1 => Orientation::CounterClockwise,
        -1 => Orientation::Clockwise,
        _ => Orientation::Collinear,
    }
}

/// Where a point lies with respect to a closed polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Strictly inside.
    Inside,
    /// On an edge or a vertex.
    Boundary,
    /// Strictly outside.
    Outside,
}

impl Side {
    fn from_code(code: i32) -> Side {
        match code {
            1 => Side::Inside,
            0 => Side::Boundary,
            _ => Side::Outside,
        }
    }
}

/// Exact location of `p` against `polygon` (a simple polygon, either orientation).
///
/// A winding-number test on exact orientations: points on an edge or a vertex are
/// [`Side::Boundary`] exactly. For a non-simple polygon the non-zero winding rule decides
/// inside. A polygon of fewer than 3 vertices has no inside (its points are on its
/// "boundary"); a non-finite coordinate in `p` or in `polygon` gives [`Side::Outside`].
pub fn locate(p: [f64; 2], polygon: &[[f64; 2]]) -> Side {
    if !finite(p) || !polygon.iter().all(|&v| finite(v)) {
        return Side::Outside;
    }
    Side::from_code(raw::locate(p[0], p[1], polygon.as_flattened()))
}

/// [`locate`] for many points against one polygon, in one call across the bridge.
///
/// Returns one [`Side`] per point, in order. A non-finite point is [`Side::Outside`]; a
/// polygon with a non-finite vertex makes every point [`Side::Outside`].
pub fn locate_many(points: &[[f64; 2]], polygon: &[[f64; 2]]) -> Vec<Side> {
    if !polygon.iter().all(|&v| finite(v)) {
        return vec![Side::Outside; points.len()];
    }
    let mut codes = vec![-1i32; points.len()];
    if points.iter().all(|&p| finite(p)) {
        raw::locate_many(points.as_flattened(), polygon.as_flattened(), &mut codes);
    } else {
        for (code, &p) in codes.iter_mut().zip(points) {
            if finite(p) {
                *code = raw::locate(p[0], p[1], polygon.as_flattened());
            }
        }
    }
    codes.into_iter().map(Side::from_code).collect()
}

/// Exact test that `polygon` is simple: at least 3 vertices, no two edges meet except
/// consecutive ones at their common vertex, no repeated vertex, and a non-zero area
/// (CGAL's `is_simple_2` on the EPICK kernel). Either orientation. A non-finite
/// coordinate gives `false`.
pub fn is_simple(polygon: &[[f64; 2]]) -> bool {
    if polygon.len() < 3 || !polygon.iter().all(|&v| finite(v)) {
        return false;
    }
    raw::is_simple(polygon.as_flattened())
}

/// Signed area of `polygon` (positive when counter-clockwise), in squared length units.
///
/// Computed exactly (the shoelace sum in rational arithmetic) and rounded once to the
/// nearest double, so its sign is always right. Fewer than 3 vertices give `0.0`; a
/// non-finite coordinate gives NaN.
pub fn signed_area(polygon: &[[f64; 2]]) -> f64 {
    if !polygon.iter().all(|&v| finite(v)) {
        return f64::NAN;
    }
    if polygon.len() < 3 {
        return 0.0;
    }
    raw::signed_area(polygon.as_flattened())
}

/// One piece of a clipped Voronoi cell (see [`clipped_voronoi`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ClippedCell {
    /// Index of the seed whose cell this is, into the `seeds` given. A cell cut into
    /// several pieces by a non-convex outline gives several `ClippedCell`s with one seed.
    pub seed: usize,
    /// The piece's outline: counter-clockwise, starting at its lowest-then-leftmost vertex
    /// (smallest y, then smallest x), no repeated closing vertex, no repeated or collinear
    /// consecutive vertices. Exact vertices rounded once to nearest.
    pub polygon: Vec<[f64; 2]>,
    /// The exact area of the piece, rounded once to nearest (squared length units).
    pub area: f64,
    /// Indices, into the returned vector, of the pieces that share a boundary segment of
    /// positive length with this one; sorted ascending, without repeats.
    pub neighbours: Vec<usize>,
}

/// The Voronoi diagram of `seeds`, each cell clipped exactly to `outline`.
///
/// `outline` must be a simple counter-clockwise polygon, convex or not; every seed must lie
/// inside it or on its boundary, and no two seeds may coincide. Each seed's cell is the
/// intersection of the half-planes of its Delaunay neighbours' bisectors (CGAL's
/// `Delaunay_triangulation_2`; collinear seeds give a 1D triangulation and strip-shaped
/// cells), built with the exact-constructions kernel, then intersected with the outline by
/// CGAL's regularized Boolean operations. The pieces tile the outline: their exact areas
/// sum to its exact area.
///
/// Output order: by seed index, then the pieces of one seed in the lexicographic order of
/// their vertex lists (lowest-then-leftmost first). The output is a pure function of the
/// input: the same bits on every run.
///
/// # Errors
/// [`BridgeError::NoSeeds`], [`BridgeError::NonFinite`], [`BridgeError::OutlineTooShort`],
/// [`BridgeError::OutlineNotSimple`], [`BridgeError::OutlineClockwise`],
/// [`BridgeError::CoincidentSeeds`], [`BridgeError::SeedOutside`] (checked in that order),
/// and [`BridgeError::Cgal`] if CGAL throws.
pub fn clipped_voronoi(seeds: &[[f64; 2]], outline: &[[f64; 2]]) -> Result<Vec<ClippedCell>, BridgeError> {
    if seeds.is_empty() {
        return Err(BridgeError::NoSeeds);
    }
    if let Some(index) = seeds.iter().position(|&s| !finite(s)) {
        return Err(BridgeError::NonFinite { what: "seed", index });
    }
    if let Some(index) = outline.iter().position(|&v| !finite(v)) {
        return Err(BridgeError::NonFinite { what: "outline vertex", index });
    }
    if outline.len() < 3 {
        return Err(BridgeError::OutlineTooShort { len: outline.len() });
    }
    if !is_simple(outline) {
        return Err(BridgeError::OutlineNotSimple);
    }
    if signed_area(outline) <= 0.0 {
        return Err(BridgeError::OutlineClockwise);
    }
    if let Some((first, second)) = first_coincident_pair(seeds) {
        return Err(BridgeError::CoincidentSeeds { first, second });
    }
    if let Some(index) = locate_many(seeds, outline).iter().position(|&s| s == Side::Outside) {
        return Err(BridgeError::SeedOutside { index });
    }

    let out = raw::clipped_voronoi(seeds.as_flattened(), outline.as_flattened())
        .map_err(|e| BridgeError::Cgal(e.what().to_string()))?;
    unflatten(&out)
}

/// Turns the flat arrays of the bridge into cells, checking their consistency.
fn unflatten(out: &raw::CellsOut) -> Result<Vec<ClippedCell>, BridgeError> {
    let count = out.seeds.len();
    let bad = || BridgeError::Cgal("inconsistent output arrays from the C++ side".to_string());
    if out.vertex_offsets.len() != count + 1 || out.neighbour_offsets.len() != count + 1 || out.areas.len() != count {
        return Err(bad());
    }
    let mut cells = Vec::with_capacity(count);
    for k in 0..count {
        let (v0, v1) = (out.vertex_offsets[k], out.vertex_offsets[k + 1]);
        let (n0, n1) = (out.neighbour_offsets[k], out.neighbour_offsets[k + 1]);
        let coords = out.coords.get(2 * v0..2 * v1).ok_or_else(bad)?;
        let neighbours = out.neighbours.get(n0..n1).ok_or_else(bad)?;
        cells.push(ClippedCell {
            seed: out.seeds[k],
            polygon: coords.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            area: out.areas[k],
            neighbours: neighbours.to_vec(),
        });
    }
    Ok(cells)
}

/// The first pair (by sorted position) of seeds that are the same point, smaller index
/// first. Coordinates are finite here; `0.0 == -0.0` counts as coincident.
fn first_coincident_pair(seeds: &[[f64; 2]]) -> Option<(usize, usize)> {
    let cmp = |a: &[f64; 2], b: &[f64; 2]| {
        a[0].partial_cmp(&b[0]).unwrap_or(Ordering::Equal).then(a[1].partial_cmp(&b[1]).unwrap_or(Ordering::Equal))
    };
    let mut order: Vec<usize> = (0..seeds.len()).collect();
    order.sort_by(|&i, &j| cmp(&seeds[i], &seeds[j]).then(i.cmp(&j)));
    order
        .windows(2)
        .find_map(|w| (cmp(&seeds[w[0]], &seeds[w[1]]) == Ordering::Equal).then(|| (w[0].min(w[1]), w[0].max(w[1]))))
}

#[inline]
fn finite(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}
