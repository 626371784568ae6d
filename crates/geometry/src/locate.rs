//! Which block each mesh node lies in (docs/physics.md, section 2), by exact point location over the
//! block polygons of blocks.json, so that a hand-edited file is honoured.

use crate::{BodyBlocks, GeometryError, err};
use cgal_bridge::Side;
use scenario::polygon::{self, Point};

/// A uniform grid over the blocks' bounding boxes: candidate blocks per grid cell.
struct Grid {
    lo: Point,
    size: f64,
    dims: [usize; 2],
    cells: Vec<Vec<usize>>,
}

impl Grid {
    fn new(blocks: &BodyBlocks) -> Grid {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut bboxes = Vec::with_capacity(blocks.blocks.len());
        for b in &blocks.blocks {
            let (mut blo, mut bhi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in &b.polygon {
                for k in 0..2 {
                    blo[k] = blo[k].min(p[k]);
                    bhi[k] = bhi[k].max(p[k]);
                }
            }
            for k in 0..2 {
                lo[k] = lo[k].min(blo[k]);
                hi[k] = hi[k].max(bhi[k]);
            }
            bboxes.push((blo, bhi));
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
        let per_side = (blocks.blocks.len() as f64).sqrt().ceil().max(1.0);
        let size = extent / per_side;
        let dims = [
            (((hi[0] - lo[0]) / size).floor() as usize + 1).min(4096),
            (((hi[1] - lo[1]) / size).floor() as usize + 1).min(4096),
        ];
        let mut grid = Grid { lo, size, dims, cells: vec![Vec::new(); dims[0] * dims[1]] };
        for (i, (blo, bhi)) in bboxes.iter().enumerate() {
            // Every point of the box maps into these cells (floor is monotonic); nodes that
            // rounding put just outside every block take the nearest-block fallback below.
            let (a, b) = (grid.index(*blo), grid.index(*bhi));
            for y in a[1]..=b[1] {
                for x in a[0]..=b[0] {
                    grid.cells[y * dims[0] + x].push(i);
                }
            }
        }
        grid
    }

    fn index(&self, p: Point) -> [usize; 2] {
        let f = |k: usize| {
            let v = ((p[k] - self.lo[k]) / self.size).floor();
            if v.is_nan() || v < 0.0 { 0 } else { (v as usize).min(self.dims[k] - 1) }
        };
        [f(0), f(1)]
    }

    fn candidates(&self, p: Point) -> &[usize] {
        let [x, y] = self.index(p);
        &self.cells[y * self.dims[0] + x]
    }
}

/// The global block id of each node of one body, given the body's blocks (in id order).
///
/// A node strictly inside one block goes to it; a node on the edges of several goes to the
/// lowest id; a node that rounding put just outside every block (on the body outline) goes to
/// the nearest block within `tol` (m). A node inside one block and inside or on another means
/// the blocks overlap; a node in no block within `tol` means they leave a gap: both errors.
pub fn assign(nodes: &[Point], blocks: &BodyBlocks, key: &str, tol: f64) -> Result<Vec<i64>, GeometryError> {
    if blocks.blocks.is_empty() {
        return Ok(vec![-1; nodes.len()]);
    }
    let grid = Grid::new(blocks);
    let mut out = Vec::with_capacity(nodes.len());
    for p in nodes {
        let mut inside: Option<usize> = None;
        let mut boundary: Option<usize> = None;
        for &i in grid.candidates(*p) {
            match cgal_bridge::locate(*p, &blocks.blocks[i].polygon) {
                Side::Outside => continue,
                Side::Inside => {
                    if let Some(j) = inside.or(boundary) {
                        return Err(overlap(key, blocks, i, j, *p));
                    }
                    inside = Some(i);
                }
                Side::Boundary => {
                    if let Some(j) = inside {
                        return Err(overlap(key, blocks, i, j, *p));
                    }
                    boundary = Some(boundary.map_or(i, |b| b.min(i)));
                }
            }
        }
        let found = match inside.or(boundary) {
            Some(i) => i,
            None => {
                let (best, d) = blocks
                    .blocks
                    .iter()
                    .enumerate()
                    .map(|(i, b)| (i, polygon::distance_to_outline(*p, &b.polygon)))
                    .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
                if d > tol {
                    return Err(err(
                        key,
                        format!("node at {p:?} lies in no block of body '{}': the blocks leave a gap", blocks.name),
                    ));
                }
                best
            }
        };
        out.push(blocks.blocks[found].id as i64);
    }
    Ok(out)
}

fn overlap(key: &str, blocks: &BodyBlocks, i: usize, j: usize, p: Point) -> GeometryError {
    let (a, b) = (blocks.blocks[i.min(j)].id, blocks.blocks[i.max(j)].id);
    err(key, format!("blocks {a} and {b} of body '{}' overlap (both hold the node at {p:?})", blocks.name))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Block;

    fn two_halves() -> BodyBlocks {
        let block = |id, poly: Vec<Point>| Block { id, seed: poly[0], area: 0.5, neighbours: vec![], polygon: poly };
        BodyBlocks {
            name: "b".into(),
            seeds: 2,
            outline_pieces: 0,
            blocks: vec![
                block(0, vec![[0.0, 0.0], [0.5, 0.0], [0.5, 1.0], [0.0, 1.0]]),
                block(1, vec![[0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 1.0]]),
            ],
        }
    }

    #[test]
    fn ties_go_to_the_lowest_id_and_rounding_to_the_nearest() {
        let b = two_halves();
        let nodes = [[0.25, 0.5], [0.75, 0.5], [0.5, 0.5], [1.0 + 1e-17, 0.3], [0.5, 1.0]];
        assert_eq!(assign(&nodes, &b, "k", 1e-9).unwrap(), vec![0, 1, 0, 1, 0]);
    }

    #[test]
    fn overlaps_and_gaps_are_errors() {
        let mut b = two_halves();
        b.blocks[1].polygon[0] = [0.4, 0.0];
        let e = assign(&[[0.45, 0.1]], &b, "k", 1e-9).unwrap_err();
        assert!(e.message.contains("overlap"), "{e}");
        let mut b = two_halves();
        b.blocks[1].polygon = vec![[0.6, 0.0], [1.0, 0.0], [1.0, 1.0], [0.6, 1.0]];
        let e = assign(&[[0.55, 0.5]], &b, "k", 1e-9).unwrap_err();
        assert!(e.message.contains("gap"), "{e}");
    }
}
