//! A spread of bond strengths (docs/physics.md, section 9.5): each bond of a material with
//! `strength_scatter` falls in one of [`STRENGTH_CLASSES`] classes, whose strengths are the
//! material's tensile strength times the class's factor, the factors being the quantiles of a
//! Weibull distribution at the classes' midpoints, scaled to a mean of 1. A bond's class is a
//! hash of the scatter's seed and the tags of its two nodes, so that every stage, a restart
//! and an excavated model give each bond the same class, whatever the bonds' order.

/// How many strength classes a scattered material has: each is one law, so the scatter costs
/// no memory per bond (the bond's law index names its class).
pub const STRENGTH_CLASSES: usize = 32;

/// The strength factors of the classes, ascending, mean 1: `x_c = (-ln(1 - p_c))^(1/m)` at
/// `p_c = (c + 1/2) / STRENGTH_CLASSES`, divided by their mean. `m` (the Weibull modulus) > 0.
pub fn weibull_factors(modulus: f64) -> [f64; STRENGTH_CLASSES] {
    let mut x = [0.0; STRENGTH_CLASSES];
    for (c, x) in x.iter_mut().enumerate() {
        let p = (c as f64 + 0.5) / STRENGTH_CLASSES as f64;
        *x = (-(1.0 - p).ln()).powf(1.0 / modulus);
    }
    let mean = x.iter().sum::<f64>() / STRENGTH_CLASSES as f64;
    x.map(|v| v / mean)
}

/// The class of the bond between the nodes tagged `a` and `b` (either order) for `seed`.
pub fn strength_class(seed: u64, a: usize, b: usize) -> usize {
    let (lo, hi) = (a.min(b) as u64, a.max(b) as u64);
    let h = splitmix(splitmix(seed ^ splitmix(lo)) ^ hi);
    (h % STRENGTH_CLASSES as u64) as usize
}

/// SplitMix64's finaliser: a well-mixed 64-bit hash of `x`.
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The factors of modulus 10: mean 1, ascending, and the coefficient of variation of the
    /// Weibull distribution, `sqrt(Gamma(1 + 2/m) / Gamma(1 + 1/m)^2 - 1)` = 0.1203 for m = 10
    /// (Gamma(1.1) = 0.951351, Gamma(1.2) = 0.918169), within 5 %: 32 quantiles miss the
    /// tails beyond the outer midpoints, which lowers it a little.
    #[test]
    fn weibull_factors_have_mean_one_and_the_weibull_spread() {
        let f = weibull_factors(10.0);
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        assert!((mean - 1.0).abs() < 1e-12);
        assert!(f.windows(2).all(|w| w[0] < w[1]));
        let cov = (f.iter().map(|x| (x - 1.0).powi(2)).sum::<f64>() / f.len() as f64).sqrt();
        let want = (0.918169 / (0.951351f64 * 0.951351) - 1.0).sqrt();
        assert!((cov - want).abs() <= 0.05 * want, "coefficient of variation {cov}, Weibull {want}");
        // A large modulus is nearly no scatter.
        assert!(weibull_factors(1000.0).iter().all(|x| (x - 1.0).abs() < 0.01));
    }

    /// Classes are symmetric in the nodes, depend on the seed, and fill all classes evenly
    /// (10000 bonds: each class within 25 % of 10000 / 32).
    #[test]
    fn classes_are_symmetric_seeded_and_even() {
        assert_eq!(strength_class(3, 17, 40), strength_class(3, 40, 17));
        let n = 10000;
        let mut count = [0usize; STRENGTH_CLASSES];
        let mut differ = 0;
        for i in 0..n {
            count[strength_class(1, i, i + 1)] += 1;
            differ += (strength_class(1, i, i + 1) != strength_class(2, i, i + 1)) as usize;
        }
        let even = n as f64 / STRENGTH_CLASSES as f64;
        assert!(count.iter().all(|&c| (c as f64 - even).abs() <= 0.25 * even), "{count:?}");
        assert!(differ > n * 9 / 10, "the seed changes the classes: {differ} of {n}");
    }
}
