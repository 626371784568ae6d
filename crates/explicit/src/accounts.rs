//! Energy accounts, the history records and the watchdog (docs/physics.md, sections 4 and 6).
//!
//! Kinetic and strain energy are evaluated at each record; the work of the constant loads
//! (gravity, nodal forces) is `sum F . (u - u_start)`, which is what the trapezoid rule on
//! force . displacement increments telescopes to for constant forces; the reactions of
//! prescribed-velocity DOFs are integrated by the trapezoid rule per step. Damping, friction
//! and fracture are accumulated by the passes that cause them. The watchdog checks the
//! balance every `check_interval` steps and keeps the last state it accepted.

use std::sync::atomic::Ordering::Relaxed;

use dvib::BondPotential;
use rayon::prelude::*;

use crate::energy::{Energies, HistoryRecord};
use crate::error::SolveError;
use crate::kernel;
use crate::kicks::Damping;
use crate::options::StableDt;
use crate::solver::{Clock, ExplicitSolver, NODE_CHUNK};

/// Accumulated accounts (J) and counters; as they are, the accounts of a restart file.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Accounts {
    pub damping: f64,
    pub friction: f64,
    pub fracture: f64,
    pub reaction_work: f64,
    pub release_work: f64,
    pub broken_intra: u64,
    pub failed_inter: u64,
}

/// The last state the watchdog accepted (internal order): everything a restore needs to
/// stand exactly where the run stood then.
#[derive(Clone, Debug, Default)]
pub(crate) struct Snapshot {
    pub clock: Option<Clock>,
    pub damping: Option<Damping>,
    pub x: Vec<math::Point>,
    pub v: Vec<math::Vector>,
    /// Grains' angular velocities and inverse moments of inertia (empty without rotation).
    pub w: Vec<f64>,
    pub iinv: Vec<f64>,
    /// Incidence history bytes, and the values of those whose byte says they have one
    /// (incidence, value bits; ascending): the others' values are never read.
    pub state: Vec<u8>,
    pub value: Vec<(u32, u64)>,
    pub accounts: Accounts,
    pub reactions: Vec<f64>,
    /// Freed at the end of a run ([`ExplicitSolver::free_last_good`]): the current state
    /// stands for it.
    pub freed: bool,
}

/// The watchdog's limits, its reference energies, the records and the last good state.
pub(crate) struct Watch {
    /// Steps between checks.
    pub check_interval: u64,
    /// The run stops when kinetic + strain + contact exceeds this times the budget.
    pub runaway_factor: f64,
    /// Energy floor of the budget (J).
    pub floor: f64,
    /// The largest balance error and node speed (m/s) accepted, if limited.
    pub balance_limit: Option<f64>,
    pub speed_limit: Option<f64>,
    /// The conserved total at the start (J), and the largest kinetic, strain or |external
    /// work| seen at a check (J): the balance error's reference.
    pub total_start: f64,
    pub scale: f64,
    /// The fastest node seen at a check: model index, speed (m/s), time (s).
    pub fastest: Option<(usize, f64, f64)>,
    /// `load_work_raw` at the start (J).
    pub load_work_offset: f64,
    /// Kinetic + strain energy at the start (J).
    pub initial_mechanical: f64,
    pub history: Vec<HistoryRecord>,
    pub last_good: Snapshot,
    pub failure: Option<SolveError>,
}

impl Watch {
    pub fn new(o: &crate::ExplicitOptions, floor: f64) -> Self {
        Watch {
            check_interval: o.check_interval,
            runaway_factor: o.runaway_factor,
            floor,
            balance_limit: o.balance_limit,
            speed_limit: o.speed_limit,
            total_start: 0.0,
            scale: 0.0,
            fastest: None,
            load_work_offset: 0.0,
            initial_mechanical: 0.0,
            history: Vec::new(),
            last_good: Snapshot::default(),
            failure: None,
        }
    }
}

/// The likely cause of a speed or balance limit passed within the stable bound.
const LOOSE_CAUSE: &str = "a load doing work on rock that has come loose (a pressure side of dead loads: make it \
    quiet), crushed rock without friction, or contact energy from nodes deep inside another piece; the energy \
    history in dynamic.json shows which account grows";

/// What the balance error is measured against: the largest of kinetic, strain and |external
/// work| (J).
fn balance_scale(e: &Energies) -> f64 {
    e.kinetic.abs().max(e.strain.abs()).max(e.external_work().abs())
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// At the end of construction: the reference energies, the first record (with the
    /// fastest node at the start, as a check there would see it), the first snapshot.
    pub(crate) fn start_accounts(&mut self) {
        self.watch.load_work_offset = self.load_work_raw();
        let e = self.energies();
        self.watch.fastest = self.fastest_node().map(|(node, speed)| (node, speed, e.time));
        self.watch.initial_mechanical = e.kinetic + e.strain;
        self.watch.total_start = e.total();
        self.watch.scale = balance_scale(&e);
        self.watch.history.push(e.record());
        self.take_snapshot();
    }

    /// Computes the energies now, runs the watchdog, and appends a history record.
    pub fn record(&mut self) -> Result<HistoryRecord, SolveError> {
        if let Some(e) = &self.watch.failure {
            return Err(e.clone());
        }
        let e = self.check()?;
        let r = e.record();
        self.watch.history.push(r);
        Ok(r)
    }

    /// The history records: one at construction, one per [`ExplicitSolver::record`].
    pub fn history(&self) -> &[HistoryRecord] {
        &self.watch.history
    }

    pub(crate) fn load_work_raw(&self) -> f64 {
        let n = &self.nodes;
        n.x.par_chunks(NODE_CHUNK)
            .zip(n.x0.par_chunks(NODE_CHUNK))
            .zip(n.fload.par_chunks(NODE_CHUNK))
            .map(|((x, x0), fe)| x.iter().zip(x0).zip(fe).map(|((x, x0), f)| f.dot(&(x - x0))).sum::<f64>())
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    }

    fn kinetic(&self) -> f64 {
        let n = &self.nodes;
        let translation: f64 =
            n.v.par_chunks(NODE_CHUNK)
                .zip(n.mass.par_chunks(NODE_CHUNK))
                .map(|(v, m)| v.iter().zip(m).map(|(v, &m)| 0.5 * m * v.norm_squared()).sum::<f64>())
                .collect::<Vec<f64>>()
                .iter()
                .sum();
        if n.w.is_empty() { translation } else { translation + self.spin_kinetic() }
    }

    fn strain(&self) -> f64 {
        let data = self.force_data(false);
        let n = self.nodes.x.len();
        (0..n.div_ceil(NODE_CHUNK))
            .into_par_iter()
            .map(|c| kernel::strain_chunk(data, c * NODE_CHUNK, NODE_CHUNK.min(n - c * NODE_CHUNK)))
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    }

    /// The energy account now (J).
    pub fn energies(&self) -> Energies {
        let (kinetic, strain, load) = self.pool.install(|| (self.kinetic(), self.strain(), self.load_work_raw()));
        Energies {
            time: self.time(),
            step: self.clock.steps,
            kinetic,
            strain,
            contact: self.contact.as_ref().map_or(0.0, |c| c.energy),
            load_work: load - self.watch.load_work_offset,
            reaction_work: self.accounts.reaction_work + self.accounts.release_work,
            damping: self.accounts.damping + self.accounts.friction,
            fracture: self.accounts.fracture,
            broken_intra: self.accounts.broken_intra,
            failed_inter: self.accounts.failed_inter,
        }
    }

    pub(crate) fn take_snapshot(&mut self) {
        let snap = &mut self.watch.last_good;
        snap.freed = false;
        snap.clock = Some(self.clock);
        snap.damping = Some(self.damping);
        snap.x.clone_from(&self.nodes.x);
        snap.v.clone_from(&self.nodes.v);
        snap.w.clone_from(&self.nodes.w);
        snap.iinv.clone_from(&self.nodes.iinv);
        snap.state.clear();
        snap.state.extend(self.inc.state.iter().map(|s| s.load(Relaxed)));
        snap.value.clear();
        let valued = snap.state.iter().enumerate().filter(|(_, c)| **c & kernel::VALUE_BIT != 0);
        snap.value.extend(valued.map(|(p, _)| (p as u32, self.inc.value[p].load(Relaxed))));
        snap.accounts = self.accounts;
        snap.reactions = self.moving.iter().map(|m| m.reaction).collect();
    }

    /// The watchdog: energies now; an error on a non-finite value or a runaway, else a
    /// snapshot as the last good state.
    ///
    /// The runaway test counts the contact (penalty) energy with kinetic and strain energy:
    /// it is mechanical energy too, and the one that can appear from nothing, when nodes get
    /// deep inside the contact distance of another piece at once (pieces split off from cells
    /// thinner than d_c, a struck piece thinner than d_c). Regression (issue 6, a 0.01 degree
    /// spike): with kinetic + strain alone, about 1e5 J of penalty energy, 200 times the
    /// impact's, went unnoticed until it had become kinetic energy, and the message blamed
    /// the bond laws.
    pub(crate) fn check(&mut self) -> Result<Energies, SolveError> {
        let e = self.energies();
        let mechanical = e.kinetic + e.strain + e.contact;
        self.watch.scale = self.watch.scale.max(balance_scale(&e));
        let w = &self.watch;
        let balance = (e.total() - w.total_start).abs() / (w.scale + w.floor);
        let fastest = self.fastest_node();
        if let Some((node, speed)) = fastest
            && self.watch.fastest.is_none_or(|(_, v, _)| speed > v)
        {
            self.watch.fastest = Some((node, speed, e.time));
        }
        let w = &self.watch;
        let budget = w.initial_mechanical + e.external_work().abs() + w.floor;
        // A limit the run passed without an energy runaway: its own cause.
        let mut loose = false;
        let what = if !(mechanical.is_finite() && e.load_work.is_finite() && e.reaction_work.is_finite()) {
            Some(format!(
                "non-finite energy (kinetic {:e} J, strain {:e} J, contact {:e} J, external work {:e} J)",
                e.kinetic,
                e.strain,
                e.contact,
                e.external_work()
            ))
        } else if mechanical > w.runaway_factor * budget {
            Some(format!(
                "runaway energy: kinetic + strain + contact = {mechanical:e} J (contact {:e} J) exceeds {} x \
                 (initial {:e} J + |external work| {:e} J + floor {:e} J)",
                e.contact,
                w.runaway_factor,
                w.initial_mechanical,
                e.external_work().abs(),
                w.floor
            ))
        } else if let Some(limit) = w.balance_limit
            && balance > limit
        {
            loose = true;
            Some(format!(
                "energy balance error {balance:.3e} exceeds the limit {limit:e}: kinetic + strain + contact + \
                 dissipated - external work has drifted by {:e} J since the start, against {:e} J held or \
                 received",
                e.total() - w.total_start,
                w.scale
            ))
        } else if let (Some(limit), Some((node, speed))) = (w.speed_limit, fastest)
            && speed > limit
        {
            loose = true;
            Some(format!(
                "node {node} moves at {speed:.4e} m/s, faster than the limit {limit:e} m/s that the loads and \
                 initial velocities explain (rock under a high stress that fails at once, a burst, can pass it: \
                 its own material moves at up to about 2 sigma / (rho c_p), and dynamic.watchdog.speed sets the \
                 limit)"
            ))
        } else {
            None
        };
        match what {
            None => {
                self.take_snapshot();
                Ok(e)
            }
            Some(what) => {
                let err = SolveError::Unstable {
                    step: self.clock.steps,
                    time: self.time(),
                    what,
                    cause: if loose && matches!(self.bound, StableDt::Bounded { dt, .. } if self.clock.dt <= dt) {
                        LOOSE_CAUSE.into()
                    } else {
                        self.likely_cause(Some((e.contact, budget)))
                    },
                    last_good_step: self.last_good_step(),
                };
                self.watch.failure = Some(err.clone());
                Err(err)
            }
        }
    }

    /// The fastest node (model index) and its speed (m/s); `None` without nodes.
    pub(crate) fn fastest_node(&self) -> Option<(usize, f64)> {
        let n = &self.nodes;
        let (i, s2) = n.v.iter().map(|v| v.norm_squared()).enumerate().max_by(|a, b| a.1.total_cmp(&b.1))?;
        Some((n.node_of[i] as usize, s2.sqrt()))
    }

    /// The step of the last good state.
    pub(crate) fn last_good_step(&self) -> u64 {
        self.watch.last_good.clock.map_or(0, |c| c.steps)
    }

    /// The likely cause of a failure; `contact` is (the contact energy, the run's energy
    /// budget) (J) at a watchdog check.
    pub(crate) fn likely_cause(&self, contact: Option<(f64, f64)>) -> String {
        let distance = self.contact.as_ref().map(|c| c.contact.params().distance);
        let dt = self.clock.dt;
        match (&self.bound, contact, distance) {
            (StableDt::Bounded { dt: bound, node }, _, _) if dt > *bound => format!(
                "dt = {dt:e} s is above the stable bound {bound:e} s (set by node {node}); the run was \
                 forced with allow_unstable_dt"
            ),
            // A conservative run never holds more penalty energy than it started with and
            // received: this much appeared from nothing.
            (_, Some((energy, budget)), Some(d)) if energy > budget => format!(
                "the contact energy ({energy:e} J) exceeds all the energy the run started with and \
                 received ({budget:e} J): nodes got deep inside the contact distance d_c = {d:e} m \
                 of another piece at once, as when a piece splits off from cells thinner than d_c \
                 or a piece thinner than d_c is struck (a mesh with very small angles); refine the \
                 mesh there or give a smaller contact.distance"
            ),
            (StableDt::Unbounded { reason, .. }, _, _) => format!(
                "a bond law stiffening: {reason}; dt = {dt:e} s is too large for the compression \
                 reached (cap the law or lower dt)"
            ),
            (StableDt::Bounded { .. }, _, _) => "dt is within the bound, so a bond law stiffening beyond \
                 its max_tangent, an extra (contact) stiffness not declared through \
                 set_extra_stiffness, or loads far beyond the model's strength"
                .into(),
        }
    }

    /// Frees the watchdog's copy of the last good state (positions, velocities, bond states:
    /// at 1e6 bonds 13 MB), for the end of a run, before its restart state is gathered: from
    /// here on the current state stands for the last good one ([`ExplicitSolver::last_good`]
    /// gives it and [`ExplicitSolver::restore_last_good`] keeps it) until the next check.
    pub fn free_last_good(&mut self) {
        self.watch.last_good = Snapshot { freed: true, ..Snapshot::default() };
    }

    /// Goes back to the last good state (positions, velocities, bond histories, accounts, and
    /// the clock: step, time and dt as they were) and clears a watchdog failure, so that the
    /// caller can, e.g., write it or go on differently.
    pub fn restore_last_good(&mut self) {
        let snap = &self.watch.last_good;
        if snap.freed {
            return;
        }
        self.chunk_boxes_at = None;
        if let Some(clock) = snap.clock {
            self.clock = clock;
        }
        if let Some(damping) = snap.damping {
            self.damping = damping;
        }
        self.nodes.x.copy_from_slice(&snap.x);
        self.nodes.v.copy_from_slice(&snap.v);
        self.nodes.w.copy_from_slice(&snap.w);
        self.nodes.iinv.copy_from_slice(&snap.iinv);
        for (s, &c) in self.inc.state.iter().zip(&snap.state) {
            s.store(c, Relaxed);
        }
        for &(p, bits) in &snap.value {
            self.inc.value[p as usize].store(bits, Relaxed);
        }
        if let Some(stage) = self.contact.as_mut() {
            // Bonds torn since the snapshot are intact again: the pieces are recomputed from
            // every bond.
            stage.torn_seen = None;
        }
        for (m, &r) in self.moving.iter_mut().zip(&snap.reactions) {
            m.reaction = r;
        }
        let accounts = snap.accounts;
        self.restore_release();
        let pool = self.pool.clone();
        // The forces at an accepted state; re-evaluating them changes no state.
        pool.install(|| self.force_pass::<{ kernel::FORCES }>(false));
        self.accounts = accounts;
        self.set_quiet_factors();
        self.watch.failure = None;
    }

    /// The fastest node any check of the watchdog saw (at the start, every `check_interval`
    /// steps and at every record): model index, speed (m/s), time (s).
    pub fn fastest_seen(&self) -> Option<(usize, f64, f64)> {
        self.watch.fastest
    }

    /// The watchdog failure that stopped the run, if any.
    pub fn failure(&self) -> Option<&SolveError> {
        self.watch.failure.as_ref()
    }
}
