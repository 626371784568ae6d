//! Regularised Coulomb friction over the contacts that the normal passes of one evaluation
//! made active (see the crate documentation, "Friction: viscous regularisation capped at
//! Coulomb"). No history per contact: each evaluation lists its active contacts afresh; only
//! the forces applied are kept, for the second half of their work.

use math::Vector;
use serde::{Deserialize, Serialize};

/// A friction force of the last evaluation: on the contact's nodes with its weights (node
/// `nodes[j]` got `w[j] force`, `j < len`), kept until the next evaluation, which adds the
/// second half of its work (the trapezoid rule over the step between the two).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AppliedFriction {
    /// The contacting node, then the feature's nodes.
    pub nodes: [u32; 3],
    /// Their weights (1, then minus the feature's interpolation weights).
    pub w: [f64; 3],
    /// How many of `nodes` and `w` are used (2 or 3).
    pub len: usize,
    /// The force on the contacting node (N).
    pub force: [f64; 2],
}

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
    /// The forces the last evaluation applied.
    pub last: Vec<AppliedFriction>,
}

impl Friction {
    /// For a model of `n` nodes.
    pub fn new(n: usize) -> Self {
        Friction { active: Vec::new(), touch: vec![0; n], last: Vec::new() }
    }

    /// Forgets the last evaluation's contacts.
    pub fn clear(&mut self) {
        self.active.clear();
    }

    pub fn push(&mut self, a: Active) {
        self.active.push(a);
    }

    pub fn is_empty(&self) -> bool {
        self.active.is_empty() && self.last.is_empty()
    }

    /// Regularised Coulomb friction over the active contacts, with coefficient `mu` and
    /// regularisation `eta`, added to `f`; returns the work dissipated over the step that
    /// just drifted (`dt v`, `v` the half-step velocities that moved the nodes): the
    /// trapezoid rule, half the last evaluation's forces' work and half the new ones', the
    /// form the velocity Verlet kinetic energy follows. (With the new force's work alone a
    /// step misses `(f_last - f_new) . v dt / 2`, which in the stick range, where the force
    /// follows the velocity, adds up: 2.7 % of a crushed column's energy, docs/measurements.md
    /// 3.3.)
    pub fn apply(&mut self, mass: &[f64], mu: f64, eta: f64, v: &[Vector], dt: f64, f: &mut [Vector]) -> f64 {
        let mut work = 0.0;
        for a in &self.last {
            let mut vr = Vector::zeros();
            for j in 0..a.len {
                vr += a.w[j] * v[a.nodes[j] as usize];
            }
            work -= 0.5 * (a.force[0] * vr.x + a.force[1] * vr.y) * dt;
        }
        self.last.clear();
        for a in &self.active {
            for &i in &a.nodes[..a.len] {
                self.touch[i as usize] += 1;
            }
        }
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
            work += 0.5 * ft * s * dt;
            let force = ft * dir;
            self.last.push(AppliedFriction { nodes: a.nodes, w: a.w, len: a.len, force: [force.x, force.y] });
        }
        for a in &self.active {
            for &i in &a.nodes[..a.len] {
                self.touch[i as usize] = 0;
            }
        }
        work
    }
}
