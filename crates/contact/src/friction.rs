//! Regularised Coulomb friction over the contacts that the normal passes of one evaluation
//! made active (see the crate documentation, "Friction: viscous regularisation capped at
//! Coulomb"). No history per contact: each evaluation lists its active contacts afresh.

use math::Vector;

/// One active contact, kept for the friction pass.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Active {
    /// The contacting node, then the feature's nodes, with the weights that carry the
    /// reaction (as in [`crate::narrow::Nearest`]).
    pub nodes: [u32; 3],
    pub w: [f64; 3],
    pub len: usize,
    /// The normal of the pass, and its normal force (N).
    pub n: Vector,
    pub f_n: f64,
}

/// The active contacts of the current evaluation, and a per-node counter (all zero between
/// evaluations) of how many of them each node is in.
#[derive(Clone, Debug)]
pub(crate) struct Friction {
    active: Vec<Active>,
    touch: Vec<u32>,
}

impl Friction {
    /// For a model of `n` nodes.
    pub fn new(n: usize) -> Self {
        Friction { active: Vec::new(), touch: vec![0; n] }
    }

    /// Forgets the last evaluation's contacts.
    pub fn clear(&mut self) {
        self.active.clear();
    }

    pub fn push(&mut self, a: Active) {
        self.active.push(a);
    }

    pub fn is_empty(&self) -> bool {
        self.active.is_empty()
    }

    /// Regularised Coulomb friction over the active contacts, with coefficient `mu` and
    /// regularisation `eta`, added to `f`; returns the work dissipated.
    pub fn apply(&mut self, mass: &[f64], mu: f64, eta: f64, v: &[Vector], dt: f64, f: &mut [Vector]) -> f64 {
        for a in &self.active {
            for &i in &a.nodes[..a.len] {
                self.touch[i as usize] += 1;
            }
        }
        let mut work = 0.0;
        for a in &self.active {
            let nodes = &a.nodes[..a.len];
            let mut vr = Vector::zeros();
            let mut inv_m = 0.0;
            let mut count = 0;
            for (j, &i) in nodes.iter().enumerate() {
                vr += a.w[j] * v[i as usize];
                inv_m += a.w[j] * a.w[j] / mass[i as usize];
                count = count.max(self.touch[i as usize]);
            }
            let vn = vr.dot(&a.n);
            let vt = vr - vn * a.n;
            let s = vt.dot(&vt).sqrt();
            if !(s > 0.0) {
                continue;
            }
            // Viscous in the stick range, c = eta m_eff / (count dt), capped at mu f_n.
            let c = eta / (inv_m * dt * count as f64);
            let ft = (mu * a.f_n).min(c * s);
            let dir = -vt / s;
            for (j, &i) in nodes.iter().enumerate() {
                f[i as usize] += ft * a.w[j] * dir;
            }
            work += ft * s * dt;
        }
        for a in &self.active {
            for &i in &a.nodes[..a.len] {
                self.touch[i as usize] = 0;
            }
        }
        work
    }
}
