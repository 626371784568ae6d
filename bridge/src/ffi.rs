//! The raw `cxx` bridge: flat arrays of doubles in, flat arrays out.
//!
//! Kept alone in this file on purpose: `build.rs` regenerates and recompiles the C++ side
//! (one costly CGAL translation unit) only when this file or the C++ sources change, so
//! edits to the safe API in `lib.rs` rebuild Rust only. Nothing here is public: the safe
//! wrappers in `lib.rs` validate the input and own the conventions.

#[cxx::bridge(namespace = "cgal_bridge")]
pub(crate) mod sys {
    /// The clipped Voronoi cells as flat arrays (see `cgal_bridge::clipped_voronoi`).
    struct CellsOut {
        /// Seed index of each cell (piece).
        seeds: Vec<usize>,
        /// Start of each cell's vertices in `coords` (in vertices, not doubles); one more
        /// entry than there are cells.
        vertex_offsets: Vec<usize>,
        /// All vertices, x then y, cell after cell.
        coords: Vec<f64>,
        /// Exact area of each cell, rounded once to the nearest double.
        areas: Vec<f64>,
        /// Start of each cell's neighbours in `neighbours`; one more entry than cells.
        neighbour_offsets: Vec<usize>,
        /// Neighbour cell indices, cell after cell, each run sorted ascending.
        neighbours: Vec<usize>,
    }

    unsafe extern "C++" {
        include!("cgal-bridge/include/cgal_bridge.h");

        /// Exact orientation of (a, b, c): 1 counter-clockwise, 0 collinear, -1 clockwise.
        /// The caller guarantees finite coordinates.
        fn orientation(ax: f64, ay: f64, bx: f64, by: f64, cx: f64, cy: f64) -> i32;

        /// Exact location of (px, py) against the closed polygon `polygon` (x, y pairs):
        /// 1 inside, 0 on the boundary, -1 outside. The caller guarantees finite values.
        fn locate(px: f64, py: f64, polygon: &[f64]) -> i32;

        /// `locate` for many points (x, y pairs); `out` has one slot per point.
        fn locate_many(points: &[f64], polygon: &[f64], out: &mut [i32]);

        /// Exact simplicity test of the polygon (x, y pairs); false on fewer than 3 vertices.
        fn is_simple(polygon: &[f64]) -> bool;

        /// Exact signed area of the polygon (x, y pairs), rounded once to nearest.
        fn signed_area(polygon: &[f64]) -> f64;

        /// Voronoi cells of `seeds` clipped exactly to `outline` (both x, y pairs). The
        /// caller has validated the input; a CGAL failure comes back as an exception.
        fn clipped_voronoi(seeds: &[f64], outline: &[f64]) -> Result<CellsOut>;
    }
}
