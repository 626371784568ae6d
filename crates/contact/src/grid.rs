//! Uniform-grid broad phase over a hashed cell list: points are binned by cell, the cells
//! hashed into a table of about twice as many buckets as points, and sorted into buckets by a
//! stable counting sort. Building is linear in the points; a query visits the cells of a box
//! and, in each, only the points whose cell is that cell (a bucket shared by two cells is
//! filtered, so no point is reported twice for one query).

use math::Point;

#[derive(Clone, Debug, Default)]
pub(crate) struct Grid {
    inv_h: f64,
    mask: u64,
    /// Bucket -> range in `items` (CSR).
    start: Vec<u32>,
    /// Point indices, by bucket, ascending within a bucket.
    items: Vec<u32>,
    /// Cell and position of every item, in the order of `items` (so that a bucket is read
    /// from contiguous memory).
    item_cell: Vec<[i64; 2]>,
    item_pos: Vec<Point>,
    /// Cell of every point (scratch of the build).
    cell: Vec<[i64; 2]>,
}

#[inline]
fn hash(c: [i64; 2]) -> u64 {
    let mut h = (c[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (c[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    h ^= h >> 32;
    h = h.wrapping_mul(0xD6E8_FEB8_6659_FD93);
    h ^ (h >> 29)
}

impl Grid {
    /// The cell of a coordinate pair (saturating for huge or infinite values).
    #[inline]
    pub fn cell_of(&self, p: Point) -> [i64; 2] {
        [(p.x * self.inv_h).floor() as i64, (p.y * self.inv_h).floor() as i64]
    }

    /// Bins `points` in square cells of side `h` (m, > 0).
    pub fn build(&mut self, h: f64, points: impl ExactSizeIterator<Item = Point>) {
        self.inv_h = 1.0 / h;
        let n = points.len();
        let buckets = (2 * n).next_power_of_two().max(16);
        self.mask = buckets as u64 - 1;
        self.cell.clear();
        self.item_pos.clear();
        self.item_pos.resize(n, Point::origin());
        let mut pos = std::mem::take(&mut self.item_pos);
        for (k, p) in points.enumerate() {
            let c = self.cell_of(p);
            self.cell.push(c);
            pos[k] = p;
        }
        self.start.clear();
        self.start.resize(buckets + 1, 0);
        for &c in &self.cell {
            self.start[(hash(c) & self.mask) as usize + 1] += 1;
        }
        for b in 0..buckets {
            self.start[b + 1] += self.start[b];
        }
        self.items.clear();
        self.items.resize(n, 0);
        self.item_cell.clear();
        self.item_cell.resize(n, [0; 2]);
        let mut sorted = vec![Point::origin(); n];
        let mut fill = self.start.clone();
        for (k, &c) in self.cell.iter().enumerate() {
            let b = (hash(c) & self.mask) as usize;
            let slot = fill[b] as usize;
            self.items[slot] = k as u32;
            self.item_cell[slot] = c;
            sorted[slot] = pos[k];
            fill[b] += 1;
        }
        self.item_pos = sorted;
    }

    /// The number of cells of the box [lo, hi] (as f64, so that it cannot overflow).
    pub fn cells_in_box(&self, lo: Point, hi: Point) -> f64 {
        let (a, b) = (self.cell_of(lo), self.cell_of(hi));
        ((b[0] as i128 - a[0] as i128 + 1) as f64) * ((b[1] as i128 - a[1] as i128 + 1) as f64)
    }

    /// Calls `f(k, position)` for every point `k` whose cell lies in the box [lo, hi], each
    /// once, in cell-major order (x outer, y inner), ascending within a cell.
    pub fn query(&self, lo: Point, hi: Point, mut f: impl FnMut(usize, Point)) {
        let (a, b) = (self.cell_of(lo), self.cell_of(hi));
        let mut ix = a[0];
        loop {
            let mut iy = a[1];
            loop {
                let c = [ix, iy];
                let bk = (hash(c) & self.mask) as usize;
                for s in self.start[bk] as usize..self.start[bk + 1] as usize {
                    if self.item_cell[s] == c {
                        f(self.items[s] as usize, self.item_pos[s]);
                    }
                }
                if iy >= b[1] {
                    break;
                }
                iy += 1;
            }
            if ix >= b[0] {
                break;
            }
            ix += 1;
        }
    }
}
