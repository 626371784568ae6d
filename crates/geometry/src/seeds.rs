//! Block seeds: drawn with a portable seeded generator, or given, optionally Lloyd-relaxed.

use crate::GeometryError;
use crate::err;
use cgal_bridge::Side;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use scenario::polygon::{self, Point};

/// A uniform double in [0, 1) from 53 random bits: the same on every machine, unlike
/// distribution code that may change between crate versions.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// `count` distinct seeds strictly inside `outline`, drawn by rejection from its bounding box
/// with ChaCha8 seeded by `seed`.
pub fn draw(outline: &[Point], count: usize, seed: u64) -> Vec<Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in outline {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let mut seeds: Vec<Point> = Vec::with_capacity(count);
    while seeds.len() < count {
        let p = [lo[0] + unit(&mut rng) * (hi[0] - lo[0]), lo[1] + unit(&mut rng) * (hi[1] - lo[1])];
        if cgal_bridge::locate(p, outline) == Side::Inside && !seeds.contains(&p) {
            seeds.push(p);
        }
    }
    seeds
}

/// Lloyd relaxation: each seed moves to the centroid of its clipped cell (all its pieces),
/// `iterations` times. A centroid that falls outside a non-convex outline leaves its seed put.
pub fn relax(outline: &[Point], seeds: &mut [Point], iterations: u32, key: &str) -> Result<(), GeometryError> {
    for _ in 0..iterations {
        let cells = cgal_bridge::clipped_voronoi(seeds, outline)
            .map_err(|e| err(key, format!("Voronoi diagram failed: {e}")))?;
        let mut moment = vec![[0.0f64; 3]; seeds.len()];
        for c in &cells {
            let g = polygon::centroid(&c.polygon);
            let m = &mut moment[c.seed];
            m[0] += c.area * g[0];
            m[1] += c.area * g[1];
            m[2] += c.area;
        }
        for (s, m) in seeds.iter_mut().zip(&moment) {
            let g = [m[0] / m[2], m[1] / m[2]];
            if m[2] > 0.0 && cgal_bridge::locate(g, outline) == Side::Inside {
                *s = g;
            }
        }
        // Two seeds moved onto one point would make the next diagram fail: stop here.
        let mut sorted: Vec<Point> = seeds.to_vec();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        if sorted.windows(2).any(|w| w[0] == w[1]) {
            return Err(err(key, "Lloyd relaxation moved two seeds onto one point; use fewer iterations"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [Point; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    const PINNED: Point = [0.07343100714417772, 0.7483052955797201];

    #[test]
    fn the_generator_is_portable() {
        let s = draw(&SQUARE, 3, 2020);
        assert_eq!(s, draw(&SQUARE, 3, 2020));
        assert_ne!(s, draw(&SQUARE, 3, 2021));
        // Pinned bits: if a crate update changed the ChaCha8 stream, every blocks.json made
        // from a `seed` would change; this catches it.
        assert_eq!(s[0], PINNED, "the seed stream changed: {:?}", s[0]);
    }

    #[test]
    fn lloyd_makes_cells_more_even() {
        let mut seeds = draw(&SQUARE, 30, 7);
        let spread = |seeds: &[Point]| {
            let cells = cgal_bridge::clipped_voronoi(seeds, &SQUARE).unwrap();
            let a: Vec<f64> = cells.iter().map(|c| c.area).collect();
            let mean = a.iter().sum::<f64>() / a.len() as f64;
            (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt() / mean
        };
        let before = spread(&seeds);
        relax(&SQUARE, &mut seeds, 20, "k").unwrap();
        let after = spread(&seeds);
        assert!(after < 0.5 * before, "coefficient of variation {before} -> {after}");
    }
}
