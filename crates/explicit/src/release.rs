//! Gradual release of an excavation (docs/physics.md, section 8.5): forces on the nodes the
//! excavation touched, equal at the start to what the removed cells exerted on them, relaxed
//! linearly to zero over a time. Their work is integrated by the trapezoid rule per step.

use dvib::BondPotential;
use math::Vector;

use crate::error::SolveError;
use crate::kernel;
use crate::options::opt_err;
use crate::solver::ExplicitSolver;

/// The relaxed forces: internal node indices, their full amplitude (N), the time (s) over
/// which they go to zero, and the forces of the last evaluation (N).
#[derive(Clone, Debug)]
pub(crate) struct Release {
    pub nodes: Vec<u32>,
    pub amplitude: Vec<Vector>,
    pub time: f64,
    pub current: Vec<Vector>,
}

impl Release {
    /// The factor `(1 - t / T)+` at time `t`.
    fn factor(&self, t: f64) -> f64 {
        (1.0 - t / self.time).max(0.0)
    }
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// Relaxes the unbalanced force at the start on `nodes` (model indices) to zero over
    /// `time` (s): each gets the opposite of its total force now as an external force, scaled
    /// by `(1 - t / time)+`. Called before the first step, it makes the start an equilibrium at
    /// those nodes (what an excavation's removed cells held) and releases it gradually; the
    /// accounts and the first history record start again from the new forces.
    pub fn relax_unbalanced_forces(&mut self, nodes: &[usize], time: f64) -> Result<(), SolveError> {
        if self.clock.steps != 0 {
            return Err(opt_err("release", "the forces are released from the start only"));
        }
        if !(time.is_finite() && time > 0.0) {
            return Err(opt_err("release", format!("{time} s: must be finite and > 0")));
        }
        let n = self.nodes.x.len();
        let mut internal: Vec<u32> = Vec::with_capacity(nodes.len());
        for &i in nodes {
            if i >= n {
                return Err(opt_err("release", format!("node {i} does not exist ({n} nodes)")));
            }
            internal.push(self.nodes.node_at[i]);
        }
        internal.sort_unstable();
        internal.dedup();
        let amplitude: Vec<Vector> = internal
            .iter()
            .map(|&i| {
                let (f, mi) = (self.nodes.f[i as usize], self.nodes.minv[i as usize]);
                // A held component's force is its reaction: nothing to release there.
                Vector::new(if mi.x > 0.0 { -f.x } else { 0.0 }, if mi.y > 0.0 { -f.y } else { 0.0 })
            })
            .collect();
        for (&i, a) in internal.iter().zip(&amplitude) {
            self.nodes.fext[i as usize] += a;
        }
        self.release = Some(Release { current: amplitude.clone(), nodes: internal, amplitude, time });
        let pool = self.pool.clone();
        pool.install(|| self.force_pass::<{ kernel::FORCES }>(false));
        self.update_reactions(false);
        self.watch.history.clear();
        self.start_accounts();
        Ok(())
    }

    /// Before a force pass inside a run: the relaxed forces at the pass's time, added to the
    /// external force of their nodes, and their work over the step that led there.
    pub(crate) fn release_forces(&mut self) {
        let Some(r) = self.release.as_mut() else { return };
        let t = self.clock.time() + self.clock.dt;
        let s = r.factor(t);
        let fc = self.contact.as_ref().filter(|c| c.fc_in_use()).map(|c| &c.fc);
        let dt = self.clock.dt;
        for (k, &i) in r.nodes.iter().enumerate() {
            let i = i as usize;
            let new = s * r.amplitude[k];
            // The positions before the drift were x - dt v (v is the drift's velocity).
            self.accounts.release_work += 0.5 * (r.current[k] + new).dot(&(dt * self.nodes.v[i]));
            r.current[k] = new;
            self.nodes.fext[i] = self.nodes.fload[i] + fc.map_or(Vector::zeros(), |fc| fc[i]) + new;
        }
    }

    /// The relaxed forces at the clock's time, after a restore.
    pub(crate) fn restore_release(&mut self) {
        let Some(r) = self.release.as_mut() else { return };
        let s = r.factor(self.clock.time());
        let fc = self.contact.as_ref().filter(|c| c.fc_in_use()).map(|c| &c.fc);
        for (k, &i) in r.nodes.iter().enumerate() {
            let i = i as usize;
            r.current[k] = s * r.amplitude[k];
            self.nodes.fext[i] = self.nodes.fload[i] + fc.map_or(Vector::zeros(), |fc| fc[i]) + r.current[k];
        }
    }
}
