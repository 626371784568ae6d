//! What the force pass reports per node chunk ([`NodeStats`]) and per task ([`PartStats`]): a
//! task takes a part of a chunk, so that a small model still has enough tasks to share among
//! the threads evenly, and the chunk's report is made from its parts with the bits of one
//! pass over the chunk (its sums in node order), whatever the parts.

use math::Point;

/// What one node chunk reports.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NodeStats {
    /// Energy released by bonds that broke or failed (J; each end adds half).
    pub released: f64,
    /// Work dissipated by slip of broken and failed bonds (J; each end adds half).
    pub slip: f64,
    /// Energy removed by damping (J): in the second half kick of a step (`FINAL`, `FUSED`) or
    /// by `kick_drift_chunk`.
    pub damping: f64,
    /// Energy removed by damping in the first half kick of the next step (`FUSED`), kept
    /// apart so that the accounts add up in the same order as with single steps.
    pub damping_next: f64,
    /// Intra-block bonds that left the intact state (counted at the lower end).
    pub broken_intra: u32,
    /// Inter-block bonds that left the intact state (counted at the lower end).
    pub failed_inter: u32,
    /// In `FUSED_WALLS` mode, the smallest and largest coordinates of the chunk's nodes after
    /// the drift (a NaN never enters; `+inf` and `-inf` where every one is NaN); the walls'
    /// scan skips a chunk whose box does not reach a wall.
    pub low: Point,
    pub high: Point,
}

/// A sum of a part of a node chunk: the first part of a chunk adds its terms as they come,
/// starting from 0, as the whole chunk's sum would start; a later part keeps its terms in the
/// order they came, for the chunk's sum to add after the parts before it. So the parts add up
/// to the bits of the chunk's one sum in node order, however the chunk was split into tasks,
/// and a chunk that is one part (a large model, one thread) only adds.
#[derive(Clone, Debug, Default)]
pub(crate) struct Terms {
    first: bool,
    sum: f64,
    later: Vec<f64>,
}

impl Terms {
    #[inline(always)]
    pub fn add(&mut self, x: f64) {
        if self.first {
            self.sum += x;
        } else {
            self.later.push(x);
        }
    }

    fn start(&mut self, first: bool) {
        (self.first, self.sum) = (first, 0.0);
        self.later.clear();
    }
}

/// What one task of the force pass reports on its nodes, a part of a node chunk: as
/// [`NodeStats`], with the energies as [`Terms`].
#[derive(Clone, Debug, Default)]
pub(crate) struct PartStats {
    pub released: Terms,
    pub slip: Terms,
    pub damping: Terms,
    pub damping_next: Terms,
    pub broken_intra: u32,
    pub failed_inter: u32,
    pub low: Point,
    pub high: Point,
}

impl PartStats {
    /// Empty for a pass, `first` where the part starts its chunk (keeping the terms' storage).
    pub(crate) fn start(&mut self, first: bool) {
        for t in [&mut self.released, &mut self.slip, &mut self.damping, &mut self.damping_next] {
            t.start(first);
        }
        (self.broken_intra, self.failed_inter) = (0, 0);
    }
}

impl NodeStats {
    /// The report of a node chunk from its parts, in node order (the first part starts the
    /// chunk): each energy the first part's sum, then the later parts' terms added in order
    /// (the bits of one sum over the chunk), the counts added, the box the union of the parts'
    /// boxes (the bits of one box widened node by node over the chunk).
    pub(crate) fn of_parts(parts: &[PartStats]) -> NodeStats {
        debug_assert!(parts[0].released.first && parts[1..].iter().all(|p| !p.released.first));
        let sum = |t: fn(&PartStats) -> &Terms| {
            parts[1..].iter().flat_map(|p| &t(p).later).fold(t(&parts[0]).sum, |s, &x| s + x)
        };
        let (mut low, mut high) = empty_box();
        for p in parts {
            lower(&mut low, p.low);
            raise(&mut high, p.high);
        }
        NodeStats {
            released: sum(|p| &p.released),
            slip: sum(|p| &p.slip),
            damping: sum(|p| &p.damping),
            damping_next: sum(|p| &p.damping_next),
            broken_intra: parts.iter().map(|p| p.broken_intra).sum(),
            failed_inter: parts.iter().map(|p| p.failed_inter).sum(),
            low,
            high,
        }
    }
}

/// The box that holds nothing: `low` at `+inf`, `high` at `-inf`.
pub(crate) fn empty_box() -> (Point, Point) {
    (Point::new(f64::INFINITY, f64::INFINITY), Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY))
}

/// Widens the box `low, high` to hold `p`; a NaN coordinate leaves it as it is (the walls'
/// scan pushes no NaN node).
#[inline(always)]
pub(crate) fn widen(low: &mut Point, high: &mut Point, p: Point) {
    lower(low, p);
    raise(high, p);
}

/// Each coordinate of `low` lowered to `p`'s where `p`'s is below (not where it is NaN).
#[inline(always)]
fn lower(low: &mut Point, p: Point) {
    low.x = if p.x < low.x { p.x } else { low.x };
    low.y = if p.y < low.y { p.y } else { low.y };
}

/// Each coordinate of `high` raised to `p`'s where `p`'s is above (not where it is NaN).
#[inline(always)]
fn raise(high: &mut Point, p: Point) {
    high.x = if p.x > high.x { p.x } else { high.x };
    high.y = if p.y > high.y { p.y } else { high.y };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Terms of very different sizes and signs, so that any other order of the additions
    /// (a sum per part, then the parts' sums) gives other bits.
    fn terms(n: usize) -> Vec<f64> {
        (0..n).map(|k| ((k * 7919 % 1000) as f64 - 500.0) * 10f64.powi((k % 13) as i32 - 6) + 0.1).collect()
    }

    #[test]
    fn a_chunk_from_its_parts_has_the_bits_of_one_sum_and_one_box() {
        let t = terms(1000);
        let points: Vec<Point> = t.iter().map(|&x| Point::new(x, -x)).collect();
        let (mut whole, (mut low, mut high)) = (0.0, empty_box());
        for (&x, &p) in t.iter().zip(&points) {
            whole += x;
            widen(&mut low, &mut high, p);
        }
        for parts_of in [1, 2, 3, 4, 7] {
            let len = t.len().div_ceil(parts_of);
            let parts: Vec<PartStats> = t
                .chunks(len)
                .zip(points.chunks(len))
                .enumerate()
                .map(|(k, (t, p))| {
                    let mut st = PartStats::default();
                    st.start(k == 0);
                    let (mut lo, mut hi) = empty_box();
                    for (&x, &q) in t.iter().zip(p) {
                        st.damping.add(x);
                        widen(&mut lo, &mut hi, q);
                    }
                    (st.low, st.high, st.broken_intra) = (lo, hi, 1);
                    st
                })
                .collect();
            let chunk = NodeStats::of_parts(&parts);
            assert_eq!(chunk.damping.to_bits(), whole.to_bits(), "{parts_of} parts");
            assert_eq!((chunk.low, chunk.high, chunk.broken_intra), (low, high, parts.len() as u32));
            assert_eq!(chunk.released.to_bits(), 0f64.to_bits());
        }
        // The other order does give other bits here, so the test can fail.
        let half: f64 = t[..500].iter().sum::<f64>() + t[500..].iter().sum::<f64>();
        assert_ne!(half.to_bits(), whole.to_bits());
    }
}
