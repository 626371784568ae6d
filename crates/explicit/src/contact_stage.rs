//! Contact between pieces (docs/physics.md, section 5) inside the explicit loop: the `contact`
//! crate's penalty forces are added to the external force array before each force pass, the
//! pieces are recomputed when bonds have broken, and the contact stiffness is counted in the
//! stable bound after every rebuild of the candidate list. With one piece nothing is done.

use contact::{Contact, ContactParams};
use dvib::BondPotential;

use crate::error::SolveError;
use crate::kernel::NodeStats;
use crate::options::opt_err;
use crate::solver::{ExplicitSolver, NODE_CHUNK};
use crate::split::{IntactGraph, split_pieces};

/// Steps between two recomputations of the pieces while bonds keep breaking: a new piece
/// only needs contact once it comes back towards its neighbours, so a short delay is harmless.
const PIECE_INTERVAL: u64 = 10;

/// Contacts a surface node is assumed to have before any is seen, for the stable bound printed
/// at the start (each counts the penalty stiffness once, as `Contact::node_stiffness` does per
/// candidate): a node against a face, with a neighbour's corner besides.
pub const A_PRIORI_CONTACTS: f64 = 3.0;

pub(crate) struct ContactStage {
    pub contact: Contact,
    /// The a-priori contact stiffness per node (N/m), internal order: A_PRIORI_CONTACTS k_p on
    /// the initial surface nodes, so that the bound printed at the start already counts
    /// contact; the bound after a rebuild counts the larger of this and the candidates'.
    pub apriori: Vec<f64>,
    /// Contact forces of the last evaluation (N), internal order.
    pub fc: Vec<math::Vector>,
    /// Penalty energy at the last evaluation (J).
    pub energy: f64,
    /// Friction work dissipated so far (J).
    pub friction: f64,
    /// The normal dashpots' work so far (J; contact's restitution below 1).
    pub normal_damping: f64,
    /// Deepest penetration seen (m).
    pub deepest: f64,
    /// Contact passes cut so far because they appeared deeper than motion explains.
    pub cut: u64,
    /// Broken + failed bonds when the pieces were last computed.
    pub broken_seen: u64,
    /// The bonds (by their lower end's incidence, ascending) not intact when the pieces were
    /// last computed; `None` before the first computation and after a restore.
    pub torn_seen: Option<Vec<u32>>,
    /// Step of the last piece computation.
    pub pieces_step: u64,
    /// Whether more than one piece exists.
    pub active: bool,
    /// Per node (internal order): in a piece of its own, i.e. none of its bonds intact.
    pub loose: Vec<bool>,
    /// Rebuilds whose bound fell below a fixed dt, and the lowest such bound (s).
    pub above_bound: u64,
    pub lowest_bound: f64,
    /// Rigid walls (roller sides) every free node meets.
    pub walls: Vec<crate::options::Wall>,
    /// The nodes a wall pushed at the last evaluation (their external force holds the push
    /// until the next, which clears and rewrites it).
    pub wall_pushed: Vec<usize>,
    /// Whether the next evaluation clears and rewrites every node's contact and external
    /// force (after a new partition or a restart), or only those of the nodes it can touch:
    /// the nodes the contact passes and the guarded cells wrote at the last evaluation
    /// ([`ContactStage::touched`]) or write at this one and the nodes a wall pushes or pushed
    /// at the last evaluation (the others' contact force is zero since the last full
    /// evaluation, their external force their load).
    pub full_rewrite: bool,
    /// The nodes the contact passes and the guarded cells wrote at the last evaluation
    /// (`Contact::written_nodes`, `Contact::guard_written_nodes`; some listed twice; more
    /// after an evaluation cut short by an error, which is safe): outside them and the pushed
    /// nodes, the contact force is zero. Clearing and rewriting these, not the whole surface
    /// and every guarded node, keeps that part of contact's cost per step to its active
    /// contacts and pushing cells, which are few where the surface (the pieces' boundaries,
    /// every crack's faces) is long and the torn cells many.
    pub touched: Vec<u32>,
    /// A smaller automatic dt asked for by the last rebuild of the candidate list, to take
    /// effect once the step in progress is complete (its drift used the old dt, so its
    /// closing half kick must too).
    pub pending_dt: Option<f64>,
    /// The nodes of the torn cells guarded against inversion (internal order, ascending):
    /// with the surface nodes, the only ones whose contact force an evaluation can write.
    pub guard_nodes: Vec<usize>,
    /// The guarded cells changed at the last recomputation of the pieces: their stiffness
    /// is due in the bound.
    pub guard_changed: bool,
}

impl ContactStage {
    /// Over the solver's own reference positions and masses, shared, not copied.
    pub fn new<C: IntoIterator<Item = usize>>(
        reference: std::sync::Arc<[math::Point]>,
        cells: impl Iterator<Item = C>,
        mass: std::sync::Arc<[f64]>,
        bonds: impl IntoIterator<Item = [usize; 2]>,
        params: ContactParams,
    ) -> Result<Self, contact::ContactError> {
        let n = reference.len();
        let mut contact = Contact::from_cells_shared(reference, cells, mass, params)?;
        contact.set_bonds(bonds)?;
        Ok(ContactStage {
            apriori: vec![0.0; n],
            contact,
            fc: vec![math::Vector::zeros(); n],
            energy: 0.0,
            friction: 0.0,
            normal_damping: 0.0,
            deepest: 0.0,
            cut: 0,
            broken_seen: u64::MAX,
            torn_seen: None,
            pieces_step: 0,
            active: false,
            loose: Vec::new(),
            pending_dt: None,
            walls: Vec::new(),
            wall_pushed: Vec::new(),
            full_rewrite: true,
            touched: Vec::new(),
            guard_nodes: Vec::new(),
            guard_changed: false,
            above_bound: 0,
            lowest_bound: f64::INFINITY,
        })
    }

    /// Recompute the pieces from the bonds' states in the kernel's incidences: from the last
    /// partition and the bonds torn since ([`crate::split`]) where there is one, else from
    /// every bond. `torn_chunks`: per node chunk, whether a bond whose lower end is in it may
    /// have left the intact state since the last call (the kernel's counts); only those
    /// chunks are scanned for new torn bonds when the last call's are known.
    pub fn set_pieces(
        &mut self,
        graph: &IntactGraph<'_>,
        torn_chunks: &[bool],
        broken: u64,
        step: u64,
    ) -> Result<(), contact::ContactError> {
        let n = graph.adj_off.len() - 1;
        // A bond by its incidence at its lower end, ascending. Bonds never heal, so the torn
        // are the last call's and those found in the chunks where bonds tore since.
        let torn = match self.torn_seen.as_ref() {
            Some(seen) => {
                let chunks = torn_chunks.iter().enumerate().filter(|(_, d)| **d);
                let ranges = chunks.map(|(c, _)| c * NODE_CHUNK..((c + 1) * NODE_CHUNK).min(n));
                // Both ascending: merged, each bond once.
                let found = graph.torn_in(ranges);
                let torn = contact::sorted_union(seen, &found);
                debug_assert_eq!(torn, graph.torn(), "the torn bonds carried over");
                torn
            }
            None => graph.torn(),
        };
        let pair = |p: u32| graph.bond(p as usize);
        let mut pieces = Vec::new();
        let mut split = true;
        // The bonds torn since the last call, where it is known: the guard then grows by theirs.
        let mut newly = None;
        if let Some(seen) = self.torn_seen.as_ref().filter(|_| self.contact.pieces().len() == n) {
            // Bonds never heal, so the newly torn are those of `torn` not in `seen` (both ascending).
            let mut seen = seen.iter().peekable();
            let cut: Vec<[usize; 2]> = torn
                .iter()
                .filter(|&&b| {
                    while seen.next_if(|&&s| s < b).is_some() {}
                    seen.next_if_eq(&&b).is_none()
                })
                .map(|&b| pair(b))
                .collect();
            pieces.extend_from_slice(self.contact.pieces());
            // An even split visits about every incidence once; past twice that, start over.
            match split_pieces(&mut pieces, &cut, graph, 2 * graph.other.len()) {
                Some(s) => split = s,
                None => pieces.clear(),
            }
            newly = Some(cut);
        }
        if pieces.is_empty() {
            pieces = contact::pieces(n, graph.intact_bonds())?;
        } else {
            debug_assert_eq!(pieces, contact::pieces(n, graph.intact_bonds())?, "the pieces carried over");
        }
        // A crack inside a piece changes no partition: then only the torn cells change.
        if split {
            self.active = pieces.iter().any(|&p| p != pieces[0]);
            // The surface changes with the partition: nodes that leave it keep stale forces.
            self.full_rewrite = true;
            // Labels are 0, 1, 2, ... (contact::pieces).
            let mut size = vec![0u32; n];
            for &p in &pieces {
                size[p as usize] += 1;
            }
            self.loose = pieces.iter().map(|&p| size[p as usize] == 1).collect();
            self.contact.set_pieces(&pieces)?;
        }
        let before = self.contact.guarded_cells().to_vec();
        match newly {
            Some(cut) => self.contact.add_torn(cut)?,
            None => self.contact.set_torn(torn.iter().map(|&b| pair(b)))?,
        }
        self.torn_seen = Some(torn);
        self.guard_changed = self.contact.guarded_cells() != before;
        if self.guard_changed {
            // A node that leaves the guard with a guard force is in the touched list (the
            // guard's written nodes), which the next evaluation clears.
            self.guard_nodes = self.contact.guarded_nodes().into_iter().map(|i| i as usize).collect();
        }
        if self.broken_seen == u64::MAX {
            for &i in self.contact.surface_nodes() {
                self.apriori[i as usize] = A_PRIORI_CONTACTS * kp_of(&self.contact);
            }
        }
        self.broken_seen = broken;
        self.pieces_step = step;
        Ok(())
    }

    /// The a-priori stiffness plus the guarded cells' where either is set, else nothing (an
    /// empty vector).
    pub fn apriori_extra(&self) -> Vec<f64> {
        let mut k = vec![0.0; self.apriori.len()];
        // Before the candidate list is built this is the guarded cells' stiffness alone.
        if self.contact.node_stiffness(&mut k).is_err() {
            k.fill(0.0);
        }
        for (k, a) in k.iter_mut().zip(&self.apriori) {
            *k += a;
        }
        if k.iter().any(|k| *k > 0.0) { k } else { Vec::new() }
    }

    /// Whether the contact forces `fc` are part of the external forces now: with several
    /// pieces, or with one where a wall pushes or a torn cell is guarded.
    pub fn fc_in_use(&self) -> bool {
        self.active || !self.wall_pushed.is_empty() || !self.guard_nodes.is_empty()
    }

    /// Whether the pieces are due for recomputation.
    pub fn pieces_due(&self, broken: u64, step: u64) -> bool {
        broken != self.broken_seen && (self.broken_seen == u64::MAX || step >= self.pieces_step + PIECE_INTERVAL)
    }
}

/// The walls' penalty on every free component beyond them, added to the contact forces, the
/// nodes pushed listed in `wall_pushed` (a node at a corner twice); returns the walls'
/// penalty energy (J). `boxes`: each node chunk's bounding box, from the fused pass that
/// moved the nodes there (`None` where none did): a chunk whose box does not reach a wall is
/// skipped, the others scanned node by node in the same order as a scan of every node. The
/// box's depth is its deepest node's exactly (`inward (position - x)` is monotone in `x`).
fn walls_push(stage: &mut ContactStage, nodes: &crate::solver::Nodes, boxes: Option<&[NodeStats]>) -> f64 {
    let kp = kp_of(&stage.contact);
    let mut energy = 0.0;
    for w in &stage.walls {
        for c in 0..nodes.x.len().div_ceil(NODE_CHUNK) {
            if let Some(b) = boxes {
                let extreme = if w.inward > 0.0 { b[c].low[w.axis] } else { b[c].high[w.axis] };
                if !(w.inward * (w.position - extreme) > 0.0) {
                    continue;
                }
            }
            let r = c * NODE_CHUNK..((c + 1) * NODE_CHUNK).min(nodes.x.len());
            let (fc, x, minv) = (&mut stage.fc[r.clone()], &nodes.x[r.clone()], &nodes.minv[r.clone()]);
            for (i, ((f, x), mi)) in r.zip(fc.iter_mut().zip(x).zip(minv)) {
                let depth = w.inward * (w.position - x[w.axis]);
                if depth > 0.0 && mi[w.axis] > 0.0 {
                    f[w.axis] += w.inward * kp * depth;
                    energy += 0.5 * kp * depth * depth;
                    stage.wall_pushed.push(i);
                }
            }
        }
    }
    energy
}

/// The node chunks' bounding boxes in `stats` where a fused pass left them at this step's
/// positions (`boxes_at`, the solver's `chunk_boxes_at`, is the current step), else `None`.
fn chunk_boxes(boxes_at: Option<u64>, steps: u64, stats: &[NodeStats]) -> Option<&[NodeStats]> {
    (boxes_at == Some(steps)).then_some(stats)
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// The walls and the guarded torn cells while the model is one piece (no contact pass
    /// runs): a node that reached a wall is pushed back with the contact penalty, as contact
    /// would push it, and a torn cell turning inside out is pushed back by its area penalty.
    /// The forces are kept in the contact forces (zero elsewhere while the model is one
    /// piece), and only the nodes pushed now or at the last evaluation, by a wall or a
    /// guarded cell, have their external force rewritten (all of them after a new partition;
    /// a gradual excavation's relaxed force is added after, as with contact). A node's first
    /// push adds the penalty to its stiffness in the stable bound, as do newly guarded cells,
    /// which an automatic dt follows from the next step (the contact list's rebuilds count
    /// the walls' reach instead, once there are pieces).
    fn one_piece(&mut self, stage: &mut ContactStage) -> Result<(), SolveError> {
        let n = &mut self.nodes;
        if stage.full_rewrite {
            stage.fc.fill(math::Vector::zeros());
            n.fext.clone_from(&n.fload);
            stage.full_rewrite = false;
        } else {
            for &i in &stage.wall_pushed {
                stage.fc[i] = math::Vector::zeros();
                n.fext[i] = n.fload[i];
            }
            for &i in &stage.touched {
                stage.fc[i as usize] = math::Vector::zeros();
                n.fext[i as usize] = n.fload[i as usize];
            }
        }
        stage.touched.clear();
        stage.wall_pushed.clear();
        let guard = stage.contact.guard_forces(&n.x, &mut stage.fc).map_err(|e| opt_err("contact", e.to_string()))?;
        stage.touched.extend_from_slice(stage.contact.guard_written_nodes());
        let boxes = chunk_boxes(self.chunk_boxes_at, self.clock.steps, &self.stats);
        stage.energy = walls_push(stage, n, boxes) + guard;
        let written = stage.touched.iter().map(|&i| i as usize);
        for i in stage.wall_pushed.iter().copied().chain(written) {
            n.fext[i] = n.fload[i] + stage.fc[i];
        }
        if n.extra.is_empty() && (!stage.wall_pushed.is_empty() || stage.guard_changed) {
            n.extra = vec![0.0; n.x.len()];
        }
        let kp = kp_of(&stage.contact);
        // The node chunks whose extra stiffness grew.
        let mut stiffer = vec![false; n.x.len().div_ceil(NODE_CHUNK)];
        for &i in &stage.wall_pushed {
            if n.extra[i] < kp {
                n.extra[i] += kp;
                stiffer[i / NODE_CHUNK] = true;
            }
        }
        if std::mem::take(&mut stage.guard_changed) {
            // Stiffness only grows here: a cell that left the guard keeps its share until
            // the next rebuild, which errs on the safe side.
            let mut k = vec![0.0; n.x.len()];
            stage.contact.node_stiffness(&mut k).map_err(|e| opt_err("contact", e.to_string()))?;
            for &i in &stage.guard_nodes {
                if n.extra[i] < k[i] {
                    n.extra[i] = k[i];
                    stiffer[i / NODE_CHUNK] = true;
                }
            }
        }
        if stiffer.contains(&true) {
            let t = std::time::Instant::now();
            self.bound = self.compute_bound_in(&stiffer);
            self.times.bound += t.elapsed().as_secs_f64();
            if let (Some(fraction), Some(bound)) = (self.auto_fraction, self.bound.dt())
                && self.clock.dt > bound
            {
                stage.pending_dt = Some(fraction * bound);
            }
        }
        Ok(())
    }
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// The kernel's incidences as the graph of intact bonds.
    pub(crate) fn intact_graph(&self) -> IntactGraph<'_> {
        IntactGraph { adj_off: &self.inc.adj_off, other: &self.inc.other, state: &self.inc.state }
    }

    /// The cells turned inside out (negative signed area, each cell's nodes as the model gives
    /// them): a measure of nodes that crossed the edges of their own cells. From the contact
    /// stage's cells (`None` without contact), so that no copy of the cells is kept for it.
    pub fn inverted_cells(&self) -> Option<usize> {
        self.contact.as_ref().map(|c| c.contact.inverted_cells(&self.nodes.x))
    }

    /// Of [`ExplicitSolver::inverted_cells`], those whose nodes all lie in one piece of the
    /// intact bonds now (not the contact stage's partition, which may lag them by a few
    /// steps): nodes that crossed an edge of a cell of their own piece.
    pub fn inverted_cells_within_a_piece(&self) -> Option<usize> {
        let c = self.contact.as_ref()?;
        let graph = self.intact_graph();
        // Cannot fail: the bonds are the model's, their nodes in range.
        let piece = contact::pieces(self.nodes.x.len(), graph.intact_bonds()).ok()?;
        Some(c.contact.inverted_cells_within_a_piece(&self.nodes.x, &piece))
    }
}

fn kp_of(c: &Contact) -> f64 {
    c.params().stiffness
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// Contact so far: (whether several pieces exist, deepest penetration (m), friction work
    /// (J), the normal dashpots' work (J)); `None` without contact.
    pub fn contact_summary(&self) -> Option<(bool, f64, f64, f64)> {
        self.contact.as_ref().map(|c| (c.active, c.deepest, c.friction, c.normal_damping))
    }

    /// Contact passes cut so far because they appeared deeper than the motion since the
    /// last evaluation explains (they start at zero force; see the contact crate, "No energy
    /// from nothing"); `None` without contact.
    pub fn contact_passes_cut(&self) -> Option<u64> {
        self.contact.as_ref().map(|c| c.cut)
    }

    /// For a fixed dt: how many rebuilds of the contact list put the bound (counting every
    /// candidate) below dt, and the lowest such bound (s); `None` without contact.
    pub fn contact_bound_exceeded(&self) -> Option<(u64, f64)> {
        self.contact.as_ref().map(|c| (c.above_bound, c.lowest_bound))
    }

    /// Contact before a force pass: recompute the pieces when bonds have broken, evaluate the
    /// penalty and friction forces at the current positions and half-step velocities, and
    /// set the step's external force to the loads plus contact. After a rebuild of the
    /// candidate list the contact stiffness enters the stable bound: an automatic dt follows
    /// it down (from the next step on: the step in progress has drifted with the old dt and
    /// ends with the old half kick, see `run`), a fixed dt above it is an error (unless
    /// allowed).
    pub(crate) fn contact_forces(&mut self) -> Result<(), SolveError> {
        let Some(mut stage) = self.contact.take() else { return Ok(()) };
        let result = self.contact_forces_with(&mut stage);
        self.contact = Some(stage);
        result
    }

    fn contact_forces_with(&mut self, stage: &mut ContactStage) -> Result<(), SolveError> {
        let broken = self.accounts.broken_intra + self.accounts.failed_inter;
        let steps = self.clock.steps;
        let mut came_loose = false;
        if stage.pieces_due(broken, steps) {
            let t = std::time::Instant::now();
            let graph = self.intact_graph();
            stage
                .set_pieces(&graph, &self.torn_chunks, broken, steps)
                .map_err(|e| opt_err("contact", e.to_string()))?;
            self.torn_chunks.fill(false);
            came_loose = self.update_loose(&stage.loose);
            self.times.pieces += t.elapsed().as_secs_f64();
        }
        if !stage.active {
            if !stage.walls.is_empty()
                || !stage.guard_nodes.is_empty()
                || !stage.touched.is_empty()
                || stage.full_rewrite
            {
                self.one_piece(stage)?;
            }
            return Ok(());
        }
        // Contact's forces replace the external force of every node they can touch: those the
        // contact passes and the guarded cells wrote at the last evaluation or write at this
        // one and the nodes a wall pushed at the last evaluation (every node after a new
        // partition). Elsewhere the contact force stays zero.
        let full = stage.full_rewrite;
        let last_pushed = std::mem::take(&mut stage.wall_pushed);
        if full {
            stage.fc.fill(math::Vector::zeros());
        } else {
            for &i in &stage.touched {
                stage.fc[i as usize] = math::Vector::zeros();
            }
            for &i in &last_pushed {
                stage.fc[i] = math::Vector::zeros();
            }
        }
        let n = &mut self.nodes;
        let evaluated = if n.w.is_empty() {
            stage.contact.forces(&n.x, &n.v, self.clock.dt, &mut stage.fc)
        } else {
            // As the contact forces: only the touched nodes' torques change (all after a new
            // partition).
            if full {
                n.text.fill(0.0);
            } else {
                for &i in &stage.touched {
                    n.text[i as usize] = 0.0;
                }
            }
            let spin =
                contact::Spin { w: &n.w, iinv: &n.iinv, torque: &mut n.text, resistance: self.rolling_resistance };
            stage.contact.forces_with_spin(&n.x, &n.v, spin, self.clock.dt, &mut stage.fc)
        };
        let step = evaluated.map_err(|e| SolveError::Unstable {
            step: steps,
            time: self.time(),
            what: format!("contact: {e}"),
            cause: self.likely_cause(None),
            last_good_step: self.last_good_step(),
        })?;
        // Both evaluations' nodes until their external forces are rewritten below, so that an
        // error in between leaves a list that covers every nonzero contact force.
        stage.touched.extend_from_slice(stage.contact.written_nodes());
        let guard =
            stage.contact.guard_forces(&self.nodes.x, &mut stage.fc).map_err(|e| opt_err("contact", e.to_string()))?;
        stage.touched.extend_from_slice(stage.contact.guard_written_nodes());
        let boxes = chunk_boxes(self.chunk_boxes_at, self.clock.steps, &self.stats);
        stage.energy = step.energy + walls_push(stage, &self.nodes, boxes) + guard;
        stage.friction += step.friction_work;
        stage.normal_damping += step.damping_work;
        // Both are contact's dissipation, the `friction` account of `dissipated`.
        self.accounts.friction += step.friction_work + step.damping_work;
        stage.deepest = stage.deepest.max(step.deepest_penetration);
        stage.cut += step.cut as u64;
        let n = &mut self.nodes;
        if full {
            for ((fe, fl), fc) in n.fext.iter_mut().zip(&n.fload).zip(&stage.fc) {
                *fe = fl + fc;
            }
            stage.full_rewrite = false;
        } else {
            for &i in &stage.touched {
                let i = i as usize;
                n.fext[i] = n.fload[i] + stage.fc[i];
            }
            for &i in last_pushed.iter().chain(&stage.wall_pushed) {
                n.fext[i] = n.fload[i] + stage.fc[i];
            }
        }
        stage.touched.clear();
        stage.touched.extend_from_slice(stage.contact.written_nodes());
        stage.touched.extend_from_slice(stage.contact.guard_written_nodes());
        let stiffness_due = step.rebuilt || std::mem::take(&mut stage.guard_changed);
        let mut changed = vec![false; n.x.len().div_ceil(NODE_CHUNK)];
        if stiffness_due {
            let mut k = vec![0.0; n.x.len()];
            stage.contact.node_stiffness(&mut k).map_err(|e| opt_err("contact", e.to_string()))?;
            for (k, a) in k.iter_mut().zip(&stage.apriori) {
                *k = k.max(*a);
            }
            // A node within reach of a wall until the next rebuild may press on it.
            let (kp, reach) = (kp_of(&stage.contact), stage.contact.params().distance + stage.contact.params().skin);
            for w in &stage.walls {
                for ((k, x), mi) in k.iter_mut().zip(&n.x).zip(&n.minv) {
                    if mi[w.axis] > 0.0 && w.inward * (x[w.axis] - w.position) < reach {
                        *k += kp;
                    }
                }
            }
            // The node chunks whose extra stiffness changed (all where there was none).
            changed = if n.extra.len() == k.len() {
                let same = |(a, b): (&[f64], &[f64])| a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits());
                n.extra.chunks(NODE_CHUNK).zip(k.chunks(NODE_CHUNK)).map(|c| !same(c)).collect()
            } else {
                Vec::new()
            };
            n.extra = k;
        }
        if stiffness_due || came_loose {
            let t = std::time::Instant::now();
            self.bound = self.compute_bound_in(&changed);
            self.times.bound += t.elapsed().as_secs_f64();
            stage.pending_dt = None;
            let dt = self.clock.dt;
            match (self.auto_fraction, self.bound.dt()) {
                (Some(fraction), Some(bound)) if dt > bound => stage.pending_dt = Some(fraction * bound),
                // A fixed dt above the bound that counts the candidates: the count is an
                // upper bound (a node sees 2-3 times more candidates than contacts), so the
                // run goes on, recorded in the summary, with the watchdog on guard.
                (None, Some(bound)) if dt > bound => {
                    stage.above_bound += 1;
                    stage.lowest_bound = stage.lowest_bound.min(bound);
                }
                _ => {}
            }
        }
        Ok(())
    }
}
