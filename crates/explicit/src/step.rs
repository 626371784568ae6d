//! Stepping: velocity Verlet over fixed node chunks (see the crate documentation, "Step").

use dvib::BondPotential;
use rayon::iter::Either;
use rayon::prelude::*;
use std::time::Instant;

use crate::error::SolveError;
use crate::kernel::{self, ForceData, NodeStats};
use crate::kicks;
use crate::solver::{ExplicitSolver, NODE_CHUNK};
use crate::stats::PartStats;

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// Where the stepping's time went so far (see [`crate::StepTimes`]).
    pub fn step_times(&self) -> crate::StepTimes {
        self.times
    }

    /// Advances one step; see [`ExplicitSolver::run`].
    pub fn step(&mut self) -> Result<(), SolveError> {
        self.run(1)
    }

    /// Advances `n` steps. The watchdog runs every `check_interval` steps (counted from step
    /// 0); on a non-finite value or a runaway energy it returns [`SolveError::Unstable`],
    /// keeps the last good state ([`ExplicitSolver::last_good`]) and refuses to go on until
    /// [`ExplicitSolver::restore_last_good`].
    pub fn run(&mut self, n: u64) -> Result<(), SolveError> {
        if let Some(e) = &self.watch.failure {
            return Err(e.clone());
        }
        if n == 0 {
            return Ok(());
        }
        let pool = self.pool.clone();
        let clock = |t: &mut Instant| {
            let now = Instant::now();
            let s = (now - *t).as_secs_f64();
            *t = now;
            s
        };
        pool.install(|| {
            let mut t = Instant::now();
            self.kick_drift();
            self.times.forces += clock(&mut t);
            for k in 1..=n {
                let (pieces, bound) = (self.times.pieces, self.times.bound);
                self.contact_forces()?;
                self.release_forces();
                // Contact's own share, less the pieces and the bound it timed itself.
                self.times.contact += clock(&mut t) - (self.times.pieces - pieces) - (self.times.bound - bound);
                // A smaller dt from a rebuild of the contact list: this step drifted with the
                // old dt, so it ends with the old half kick (a full step), and the next step
                // starts with the new dt.
                let new_dt = self.contact.as_mut().and_then(|c| c.pending_dt.take());
                let interval = self.watch.check_interval;
                let full = k == n || (self.clock.steps + 1).is_multiple_of(interval) || new_dt.is_some();
                if full {
                    self.force_pass::<{ kernel::FINAL }>(true);
                    std::mem::swap(&mut self.nodes.v, &mut self.nodes.v_next);
                    std::mem::swap(&mut self.nodes.w, &mut self.nodes.w_next);
                    self.update_reactions(true);
                    self.clock.steps += 1;
                    if let Some(dt) = new_dt {
                        self.change_dt(dt);
                    }
                    self.times.forces += clock(&mut t);
                    if self.clock.steps.is_multiple_of(interval) {
                        self.check()?;
                    }
                    self.times.checks += clock(&mut t);
                    if k < n {
                        self.kick_drift();
                    }
                } else {
                    let walls = self.contact.as_ref().is_some_and(|c| !c.walls.is_empty());
                    if walls {
                        self.force_pass::<{ kernel::FUSED_WALLS }>(true);
                    } else {
                        self.force_pass::<{ kernel::FUSED }>(true);
                    }
                    std::mem::swap(&mut self.nodes.v, &mut self.nodes.v_next);
                    std::mem::swap(&mut self.nodes.w, &mut self.nodes.w_next);
                    std::mem::swap(&mut self.nodes.x, &mut self.nodes.x_next);
                    self.update_reactions(true);
                    self.clock.steps += 1;
                    self.chunk_boxes_at = walls.then_some(self.clock.steps);
                }
                self.times.forces += clock(&mut t);
            }
            Ok(())
        })
    }

    fn kick_drift(&mut self) {
        self.chunk_boxes_at = None;
        let (h, dt, damp) = (0.5 * self.clock.dt, self.clock.dt, self.damping);
        let n = &mut self.nodes;
        let (quiet, tq, iinv) = (&n.quiet, &n.tq, &n.iinv);
        let chunks = n.x.len().div_ceil(NODE_CHUNK);
        n.x.par_chunks_mut(NODE_CHUNK)
            .zip(n.v.par_chunks_mut(NODE_CHUNK))
            .zip(n.f.par_chunks(NODE_CHUNK))
            .zip(n.minv.par_chunks(NODE_CHUNK))
            .zip(n.mass.par_chunks(NODE_CHUNK))
            .zip(chunks_or_empty(&mut n.w, chunks, NODE_CHUNK))
            .zip(self.stats.par_iter_mut())
            .enumerate()
            .for_each(|(c, ((((((x, v), f), minv), mass), w), st))| {
                let r = c * NODE_CHUNK..(c * NODE_CHUNK + x.len());
                let q = if quiet.is_empty() { &[][..] } else { &quiet[r.clone()] };
                let spin = if w.is_empty() { (w, &[][..], &[][..]) } else { (w, &tq[r.clone()], &iinv[r]) };
                st.damping = kicks::kick_drift_chunk(x, v, f, (minv, mass, q), spin, h, dt, damp);
            });
        for st in &self.stats {
            self.accounts.damping += st.damping;
        }
    }

    /// What the force pass reads; `previous`: whether the positions of the step before are
    /// `x - dt v` (inside a run), for the energy a bond releases when its history changes.
    pub(crate) fn force_data(&self, previous: bool) -> ForceData<'_, L> {
        let (n, inc) = (&self.nodes, &self.inc);
        ForceData {
            laws: &self.laws,
            fast: &self.fast_line,
            pair: &self.pair_table,
            linear_limit: &self.linear_limit,
            lines: self.lines,
            steady_limit: &self.steady_limit,
            line: &self.intact_line,
            free_apart: &self.free_apart,
            x: &n.x,
            v: &n.v,
            dt: self.clock.dt,
            previous,
            adj_off: &inc.adj_off,
            other: &inc.other,
            l0inv: &inc.l0inv,
            kl0: &inc.kl0,
            law: &inc.law,
            state: &inc.state,
            value: &inc.value,
            fext: &n.fext,
            minv: &n.minv,
            mass: &n.mass,
            quiet: &n.quiet,
            friction: self.bond_friction,
            rotation: !n.w.is_empty(),
            w: &n.w,
            iinv: &n.iinv,
            text: &n.text,
            rolling: self.rolling_resistance,
        }
    }

    /// One force pass in `MODE` (see `kernel`); adds the chunks' released energy, damping and
    /// counts to the accounts in chunk order.
    pub(crate) fn force_pass<const MODE: u8>(&mut self, previous: bool) {
        let (h, dt, damp) = (0.5 * self.clock.dt, self.clock.dt, self.damping);
        // The outputs are moved out (no copy) so that the pass can read the rest of `self`.
        let mut f = std::mem::take(&mut self.nodes.f);
        let mut v_next = std::mem::take(&mut self.nodes.v_next);
        let mut x_next = std::mem::take(&mut self.nodes.x_next);
        let mut tq = std::mem::take(&mut self.nodes.tq);
        let mut w_next = std::mem::take(&mut self.nodes.w_next);
        let mut roll = std::mem::take(&mut self.nodes.roll);
        let mut parts = std::mem::take(&mut self.parts);
        let part = part_len(f.len(), rayon::current_num_threads());
        let tasks = f.len().div_ceil(part);
        parts.resize_with(tasks, PartStats::default);
        let data = self.force_data(previous);
        f.par_chunks_mut(part)
            .zip(v_next.par_chunks_mut(part))
            .zip(x_next.par_chunks_mut(part))
            .zip(chunks_or_empty(&mut tq, tasks, part))
            .zip(chunks_or_empty(&mut w_next, tasks, part))
            .zip(chunks_or_empty(&mut roll, tasks, part))
            .zip(parts.par_iter_mut())
            .enumerate()
            // A task per part, so that the threads share uneven parts evenly (the tunnel's
            // chunks at its opening cost up to 1.6 times those of its far field).
            .with_max_len(1)
            .for_each(|(c, ((((((f, vn), xn), tq), wn), rl), st))| {
                kernel::force_chunk::<L, MODE>(data, c * part, f, vn, xn, (tq, wn, rl), h, dt, damp, st);
            });
        self.nodes.f = f;
        self.nodes.v_next = v_next;
        self.nodes.x_next = x_next;
        self.nodes.tq = tq;
        self.nodes.w_next = w_next;
        self.nodes.roll = roll;
        for (st, parts) in self.stats.iter_mut().zip(parts.chunks(NODE_CHUNK / part)) {
            *st = NodeStats::of_parts(parts);
        }
        self.parts = parts;
        // In chunk order, and the next step's first half kick after this step's second, as
        // single steps would add them: the accounts are bit-identical either way.
        for (st, torn) in self.stats.iter().zip(&mut self.torn_chunks) {
            self.accounts.fracture += st.released;
            self.accounts.friction += st.slip;
            self.accounts.damping += st.damping;
            self.accounts.broken_intra += u64::from(st.broken_intra);
            self.accounts.failed_inter += u64::from(st.failed_inter);
            *torn |= st.broken_intra + st.failed_inter > 0;
        }
        if MODE == kernel::FUSED || MODE == kernel::FUSED_WALLS {
            for st in &self.stats {
                self.accounts.damping += st.damping_next;
            }
        }
    }

    /// Reactions at prescribed-velocity DOFs, and their work by the trapezoid rule.
    pub(crate) fn update_reactions(&mut self, integrate: bool) {
        let dt = self.clock.dt;
        for m in &mut self.moving {
            let r = -self.nodes.f[m.node as usize][m.comp as usize];
            if integrate {
                self.accounts.reaction_work += 0.5 * (m.reaction + r) * m.velocity * dt;
            }
            m.reaction = r;
        }
    }
}

/// The parts of `len` nodes of `v`, or `parts` empty slices where `v` is empty (an array a
/// model without that feature does not allocate), so that it zips with the other part iterators.
fn chunks_or_empty(v: &mut [f64], parts: usize, len: usize) -> impl IndexedParallelIterator<Item = &mut [f64]> {
    if v.is_empty() {
        Either::Left((0..parts).into_par_iter().map(|_| -> &mut [f64] { &mut [] }))
    } else {
        Either::Right(v.par_chunks_mut(len))
    }
}

/// Nodes per task of the force pass on `threads` threads: [`NODE_CHUNK`], halved down to a
/// quarter of it while a model of `nodes` nodes has fewer than 16 tasks a thread, so that two
/// threads share a small model's uneven chunks evenly; a chunk's report is then made from its
/// parts with the same bits (`stats`), so the results do not depend on it.
fn part_len(nodes: usize, threads: usize) -> usize {
    let mut part = NODE_CHUNK;
    while threads > 1 && part > NODE_CHUNK / 4 && nodes.div_ceil(part) < 16 * threads {
        part /= 2;
    }
    part
}
