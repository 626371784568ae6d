//! The Rosin-Rammler fit recovers a known law from a sample drawn from it, and x50 its median.

use fragments::distribution::{RosinRammler, fit_linearised, fit_rosin_rammler, passing_curve};

/// SplitMix64: a tiny seeded generator, the same everywhere.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
}

/// `count` fragments whose mass passing curve follows `law`: the mass-weighted curve of
/// fragments of equal mass is the distribution of their sizes, so each size is drawn by
/// inverse-CDF sampling, `x = xc (-ln(1 - u))^(1/n)`. With `random_mass`, each fragment gets a
/// mass uniform in [0.5, 1.5) drawn independently of its size: the expected mass passing
/// curve is still the law, and the fit's mass weighting is exercised.
fn sample(law: &RosinRammler, count: usize, seed: u64, random_mass: bool) -> Vec<(f64, f64)> {
    let mut rng = Rng(seed);
    (0..count)
        .map(|_| {
            let x = law.size_at(rng.uniform());
            let m = if random_mass { 0.5 + rng.uniform() } else { 1.0 };
            (x, m)
        })
        .collect()
}

fn within(got: f64, want: f64, tol: f64) -> bool {
    (got / want - 1.0).abs() <= tol
}

#[test]
fn the_fit_recovers_known_laws_within_two_percent() {
    let laws =
        [RosinRammler { xc: 0.01, n: 1.5 }, RosinRammler { xc: 0.004, n: 0.8 }, RosinRammler { xc: 0.05, n: 3.0 }];
    for (k, law) in laws.iter().enumerate() {
        for random_mass in [false, true] {
            let pieces = sample(law, 200_000, 7 + k as u64, random_mass);
            let curve = passing_curve(&pieces);
            let fit = fit_rosin_rammler(&curve).expect("a fit");
            assert!(within(fit.xc, law.xc, 0.02), "{law:?} (random mass {random_mass}): xc {}", fit.xc);
            assert!(within(fit.n, law.n, 0.02), "{law:?} (random mass {random_mass}): n {}", fit.n);
            let x50 = curve.x50().unwrap();
            assert!(within(x50, law.x50(), 0.02), "{law:?}: x50 {x50}, law {}", law.x50());
            // The linearised start is close too, and the refinement does not make it worse.
            let start = fit_linearised(&curve).unwrap();
            assert!(within(start.xc, law.xc, 0.05) && within(start.n, law.n, 0.05), "start {start:?}");
        }
    }
}

#[test]
fn a_small_sample_still_gives_a_sensible_fit() {
    // 30 fragments: no 2 % promise, but a fit in the right range and a curve ending at 1.
    let law = RosinRammler { xc: 0.02, n: 1.2 };
    let curve = passing_curve(&sample(&law, 30, 3, true));
    assert_eq!(*curve.passing.last().unwrap(), 1.0);
    assert!(curve.passing.windows(2).all(|w| w[0] < w[1]));
    assert!(curve.position.iter().zip(&curve.passing).all(|(q, p)| q < p));
    let fit = fit_rosin_rammler(&curve).unwrap();
    assert!(within(fit.xc, law.xc, 0.3) && within(fit.n, law.n, 0.5), "{fit:?}");
}

#[test]
fn two_fragments_are_enough_for_a_fit() {
    let curve = passing_curve(&[(0.001, 1.0), (0.01, 3.0)]);
    let fit = fit_rosin_rammler(&curve).unwrap();
    // Two points, two parameters: the law passes through the step middles.
    assert!((fit.passing(0.001) - 0.125).abs() < 1e-9 && (fit.passing(0.01) - 0.625).abs() < 1e-9, "{fit:?}");
    assert!((curve.x50().unwrap() - 0.00775).abs() < 1e-15, "{:?}", curve.x50());
}
