//! The fragment size distribution: the cumulative mass passing curve, its median size x50, and
//! a fitted Rosin-Rammler law `P(x) = 1 - exp(-(x / xc)^n)`. No I/O.
//!
//! # The passing curve
//! `P(x)` is the mass fraction of the fragments of size `<= x` (a sieve's "percent passing"):
//! a staircase that steps up at each distinct fragment size `x_i` by the mass fraction `w_i`
//! there, and reaches 1 exactly at the largest size ([`PassingCurve::passing`]).
//!
//! A finite set of fragments samples the continuous law the fit describes; where on its step
//! a fragment's size sits is the question of a plotting position. The top of the step
//! (`P(x_i)`) puts the largest fragment at `P = 1`, where no law ever is, and reads every size
//! half a fragment too fine. This module uses the middle of the step, Hazen's plotting
//! position `P_i^ = P(x_i-) + w_i / 2` ([`PassingCurve::position`]), for both x50 and the fit,
//! so that the curve drawn through those points, x50 and the fitted law agree with each other.
//!
//! # x50
//! The size at which the line through the points `(x_i, P_i^)` (linear in x) reaches 0.5.
//! Since `P_1^ = w_1 / 2 <= 0.5 <= 1 - w_last / 2 = P_last^`, it is always an interpolation;
//! with one fragment (or one size) it is that size.
//!
//! # The Rosin-Rammler fit
//! A direct, mass-weighted least-squares fit in the plotted quantity:
//! minimise `sum_i w_i (P_i^ - P(x_i; xc, n))^2` over the distinct sizes, where the weight
//! `w_i` is the mass fraction at size `x_i`, so that each kilogram counts the same whether it
//! sits in one big fragment or in many small ones.
//!
//! It starts from the linearised form `ln(-ln(1 - P)) = n ln x - n ln xc`, solved by weighted
//! linear least squares with weights `w_i (dP/dy)^2 = w_i ((1 - P) ln(1 - P))^2` (a residual in
//! `y` times `dP/dy` is the residual in `P`, so this is the same objective to first order and
//! the start is already close; unweighted, the transform would let the few finest and
//! coarsest points, where `y` runs off to infinity, decide the fit), then Gauss-Newton with
//! Levenberg-Marquardt damping on `(ln xc, n)` converges to the minimum of the objective above.
//! A law needs two distinct sizes: with fewer (no fragment broke off) there is no fit.

/// The cumulative mass passing curve.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PassingCurve {
    /// Distinct fragment sizes, ascending (m).
    pub sizes: Vec<f64>,
    /// Mass fraction of the fragments of size `<=` each size, in (0, 1], the last exactly 1:
    /// the top of each step.
    pub passing: Vec<f64>,
    /// Hazen's plotting position of each size, the middle of its step, in (0, 1).
    pub position: Vec<f64>,
}

/// The passing curve of fragments given as `(size, mass)` pairs (m, kg). Fragments of no mass
/// add nothing; no mass at all gives an empty curve.
pub fn passing_curve(fragments: &[(f64, f64)]) -> PassingCurve {
    let mut pieces: Vec<(f64, f64)> = fragments.iter().copied().filter(|(x, m)| *m > 0.0 && x.is_finite()).collect();
    pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut sizes: Vec<f64> = Vec::new();
    let mut cumulative: Vec<f64> = Vec::new();
    let mut sum = 0.0;
    for (x, m) in pieces {
        sum += m;
        if sizes.last() == Some(&x) {
            *cumulative.last_mut().expect("same length") = sum;
        } else {
            sizes.push(x);
            cumulative.push(sum);
        }
    }
    let passing: Vec<f64> = cumulative.iter().map(|c| c / sum).collect();
    let position = (0..passing.len()).map(|i| 0.5 * (passing[i] + if i == 0 { 0.0 } else { passing[i - 1] })).collect();
    PassingCurve { sizes, passing, position }
}

impl PassingCurve {
    /// The size at which the line through the plotting positions reaches `p` (linear in x),
    /// clamped to the first and last sizes; `None` for an empty curve.
    pub fn quantile(&self, p: f64) -> Option<f64> {
        let last = self.sizes.len().checked_sub(1)?;
        let Some(i) = self.position.iter().position(|&q| q >= p) else { return Some(self.sizes[last]) };
        if i == 0 {
            return Some(self.sizes[0]);
        }
        let (x0, x1, p0, p1) = (self.sizes[i - 1], self.sizes[i], self.position[i - 1], self.position[i]);
        Some(x0 + (x1 - x0) * (p - p0) / (p1 - p0))
    }

    /// The median size x50 (m): see the module documentation.
    pub fn x50(&self) -> Option<f64> {
        self.quantile(0.5)
    }

    /// The points the fit uses: `(x_i, P_i^, w_i)`, positive sizes and weights only.
    fn fit_points(&self) -> Vec<(f64, f64, f64)> {
        (0..self.sizes.len())
            .map(|i| {
                let below = if i == 0 { 0.0 } else { self.passing[i - 1] };
                (self.sizes[i], self.position[i], self.passing[i] - below)
            })
            .filter(|(x, p, w)| *x > 0.0 && *w > 0.0 && *p > 0.0 && *p < 1.0)
            .collect()
    }
}

/// A Rosin-Rammler law `P(x) = 1 - exp(-(x / xc)^n)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RosinRammler {
    /// Characteristic size, where `P = 1 - 1/e` (m).
    pub xc: f64,
    /// Uniformity exponent (dimensionless, > 0).
    pub n: f64,
}

impl RosinRammler {
    /// The mass fraction passing size `x` (m).
    pub fn passing(&self, x: f64) -> f64 {
        if x <= 0.0 { 0.0 } else { -(-(x / self.xc).powf(self.n)).exp_m1() }
    }

    /// The size passing fraction `p` (inverse CDF), `p` in [0, 1).
    pub fn size_at(&self, p: f64) -> f64 {
        self.xc * (-(-p).ln_1p()).powf(1.0 / self.n)
    }

    /// The median size `xc (ln 2)^(1/n)` (m).
    pub fn x50(&self) -> f64 {
        self.size_at(0.5)
    }
}

/// The weighted objective `sum w (P^ - P(x))^2` of a law on the fit points.
fn objective(points: &[(f64, f64, f64)], law: &RosinRammler) -> f64 {
    points.iter().map(|(x, p, w)| w * (p - law.passing(*x)).powi(2)).sum()
}

/// The weighted least-squares fit of the linearised form (the start of [`fit_rosin_rammler`]);
/// `None` with fewer than two distinct sizes or a non-positive exponent.
pub fn fit_linearised(curve: &PassingCurve) -> Option<RosinRammler> {
    let points = curve.fit_points();
    if points.len() < 2 {
        return None;
    }
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, p, w) in &points {
        let q = (-p).ln_1p(); // ln(1 - P) < 0
        let (lx, y) = (x.ln(), (-q).ln());
        let wt = w * ((1.0 - p) * q).powi(2);
        sw += wt;
        sx += wt * lx;
        sy += wt * y;
        sxx += wt * lx * lx;
        sxy += wt * lx * y;
    }
    let (mx, my) = (sx / sw, sy / sw);
    let var = sxx / sw - mx * mx;
    if var.is_nan() || var <= 0.0 {
        return None;
    }
    let n = (sxy / sw - mx * my) / var;
    let law = RosinRammler { xc: (mx - my / n).exp(), n };
    (n > 0.0 && n.is_finite() && law.xc > 0.0 && law.xc.is_finite()).then_some(law)
}

/// The Rosin-Rammler law fitted to a passing curve (see the module documentation); `None`
/// with fewer than two distinct sizes.
pub fn fit_rosin_rammler(curve: &PassingCurve) -> Option<RosinRammler> {
    let points = curve.fit_points();
    let mut law = fit_linearised(curve)?;
    let mut s = objective(&points, &law);
    let mut lambda = 1e-3;
    for _ in 0..200 {
        // Normal equations of the Gauss-Newton step in (a = ln xc, n).
        let (a, n) = (law.xc.ln(), law.n);
        let (mut jtj, mut jtr) = ([[0.0f64; 2]; 2], [0.0f64; 2]);
        for &(x, p, w) in &points {
            let lx = x.ln() - a;
            let z = (n * lx).exp();
            let e = (-z).exp();
            let r = p - (1.0 - e);
            // dP/da = e * dz/da = -e n z; dP/dn = e * lx z.
            let j = [-e * n * z, e * lx * z];
            for r_ in 0..2 {
                jtr[r_] += w * j[r_] * r;
                for c in 0..2 {
                    jtj[r_][c] += w * j[r_] * j[c];
                }
            }
        }
        let mut improved = false;
        while lambda < 1e12 {
            let m = [[jtj[0][0] * (1.0 + lambda), jtj[0][1]], [jtj[1][0], jtj[1][1] * (1.0 + lambda)]];
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det == 0.0 || det.is_nan() {
                break;
            }
            let da = (jtr[0] * m[1][1] - jtr[1] * m[0][1]) / det;
            let dn = (m[0][0] * jtr[1] - m[1][0] * jtr[0]) / det;
            let trial = RosinRammler { xc: (a + da).exp(), n: n + dn };
            let st = if trial.n > 0.0 && trial.xc.is_finite() { objective(&points, &trial) } else { f64::INFINITY };
            if st <= s {
                let small = da.abs() < 1e-13 && dn.abs() < 1e-13 * n;
                law = trial;
                s = st;
                lambda = (lambda * 0.3).max(1e-12);
                improved = !small;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    Some(law)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passing_curve_merges_equal_sizes_and_ends_at_one() {
        let c = passing_curve(&[(2.0, 1.0), (1.0, 1.0), (2.0, 2.0), (3.0, 0.0), (4.0, 4.0)]);
        assert_eq!(c.sizes, vec![1.0, 2.0, 4.0]);
        assert_eq!(c.passing, vec![0.125, 0.5, 1.0]);
        assert_eq!(c.position, vec![0.0625, 0.3125, 0.75]);
        assert_eq!(c.x50(), Some(2.0 + 2.0 * 0.1875 / 0.4375));
        assert_eq!(c.quantile(0.3125), Some(2.0));
        assert_eq!(c.quantile(0.01), Some(1.0));
        assert_eq!(c.quantile(0.9), Some(4.0));
    }

    #[test]
    fn one_fragment_has_its_size_as_x50_and_no_fit() {
        let c = passing_curve(&[(0.3, 5.0)]);
        assert_eq!(c.x50(), Some(0.3));
        assert_eq!(fit_rosin_rammler(&c), None);
        assert_eq!(passing_curve(&[]).x50(), None);
    }

    #[test]
    fn an_exact_law_is_recovered_from_its_own_curve() {
        // Steps of equal mass at the law's own quantiles, placed at the step middles: the fit
        // points lie exactly on the law.
        let law = RosinRammler { xc: 0.02, n: 1.7 };
        let k = 50;
        let pieces: Vec<(f64, f64)> = (0..k).map(|i| (law.size_at((i as f64 + 0.5) / k as f64), 1.0)).collect();
        let fit = fit_rosin_rammler(&passing_curve(&pieces)).unwrap();
        assert!((fit.xc / law.xc - 1.0).abs() < 1e-9, "{fit:?}");
        assert!((fit.n / law.n - 1.0).abs() < 1e-9, "{fit:?}");
        assert!((law.passing(law.x50()) - 0.5).abs() < 1e-15);
    }
}
