//! Loose grains that roll (docs/physics.md, section 8.9). A node none of whose bonds is intact
//! is a grain: it gets a rotational degree of freedom with a moment of inertia `I = m L^2`
//! (`L` its longest bond's `l0`), turned by the tangential forces of its broken bonds acting at
//! the bonds' midpoints; the tangential displacement of a broken bond then counts the spin of
//! both ends, `l / 2 (w_i + w_o)`. Nodes with an intact bond do not rotate: their rotation is
//! the continuum's, which the central bonds carry. Grains only come loose (bonds do not heal),
//! so the set only grows.
//!
//! The stable bound: the tangential spring of a broken bond in compression (length below l0)
//! acts on `t . (u_o - u_i) - a (theta_i + theta_o)`, `a = l / 2 <= l0 / 2`; with the mass
//! scaling of the solver's bound it counts `k (1 / m_i + 1 / m_o + a^2 / I_i + a^2 / I_o)` where
//! a bond without rotation counts `k (1 / m_i + 1 / m_o)`. In the bound's form
//! `2 (sum k + extra) / m_i` the difference is an extra `m_i k a^2 (1 / I_i + 1 / I_o) / 2` per
//! broken bond; with `I >= 4 m a^2` it is at most `k (1 + m_i / m_o) / 8` (about a quarter of the
//! bond's own share: the step shrinks by at most about 6 % in a fully crushed zone).

use dvib::BondPotential;
use rayon::prelude::*;

use crate::kernel::history_at;
use crate::solver::{ExplicitSolver, NODE_CHUNK};

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// Allocates the rotation arrays: every node at rest and not loose, with the moment of
    /// inertia it gets when it comes loose.
    pub(crate) fn start_rotation(&mut self) {
        let (n, inc) = (&mut self.nodes, &self.inc);
        let count = n.x.len();
        n.w = vec![0.0; count];
        n.w_next = vec![0.0; count];
        n.tq = vec![0.0; count];
        n.text = vec![0.0; count];
        n.roll = vec![0.0; count];
        n.iinv = vec![0.0; count];
        n.inertia = (0..count)
            .map(|i| {
                let r = inc.adj_off[i] as usize..inc.adj_off[i + 1] as usize;
                let longest = inc.l0inv[r].iter().map(|li| 1.0 / li).fold(0.0, f64::max);
                n.mass[i] * longest * longest
            })
            .collect();
    }

    /// Makes the nodes `loose` says (internal order) rotate; returns whether any came loose.
    /// A node without bonds never rotates (nothing can turn it).
    pub(crate) fn update_loose(&mut self, loose: &[bool]) -> bool {
        let n = &mut self.nodes;
        if n.iinv.is_empty() {
            return false;
        }
        let mut changed = false;
        for ((ii, &inertia), &l) in n.iinv.iter_mut().zip(&n.inertia).zip(loose) {
            if l && *ii == 0.0 && inertia > 0.0 {
                *ii = 1.0 / inertia;
                changed = true;
            }
        }
        changed
    }

    /// The grains' rotational kinetic energy, sum of `I w^2 / 2` (J).
    pub(crate) fn spin_kinetic(&self) -> f64 {
        let n = &self.nodes;
        n.w.par_chunks(NODE_CHUNK)
            .zip(n.iinv.par_chunks(NODE_CHUNK))
            .map(|(w, ii)| w.iter().zip(ii).filter(|(_, ii)| **ii > 0.0).map(|(w, ii)| 0.5 * w * w / ii).sum::<f64>())
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    }

    /// What rotation adds to node `i`'s stiffness in the stable bound (N/m): see the module
    /// documentation. 0 without rotation.
    pub(crate) fn spin_stiffness(&self, i: usize) -> f64 {
        let (n, inc) = (&self.nodes, &self.inc);
        if n.iinv.is_empty() {
            return 0.0;
        }
        let mut extra = 0.0;
        for p in inc.adj_off[i] as usize..inc.adj_off[i + 1] as usize {
            let o = inc.other[p] as usize;
            let spin = n.iinv[i] + n.iinv[o];
            if spin > 0.0
                && !history_at(inc.state[p].load(std::sync::atomic::Ordering::Relaxed), &inc.value, p).state.is_intact()
            {
                let a = 0.5 / inc.l0inv[p];
                extra += 0.5 * n.mass[i] * inc.kl0[p] * inc.l0inv[p] * a * a * spin;
            }
        }
        extra
    }
}
