//! The contact stage: the [`Contact`] type (construction, partition into pieces, queries)
//! and one force evaluation, which runs in order the candidate list (`candidates`), the
//! split clamp and the cut of the guard (`guard`), a normal pass (`penalty`) per nearest
//! feature (`narrow`), and friction (`friction`); and what an evaluation reports.

use math::{Point, Vector};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::candidates::Candidates;
use crate::friction::{Dashpot, Friction, Spin};
use crate::guard::Guard;
use crate::narrow::{grain_diameter, loose_pair, nearest};
use crate::orientation::CellGuard;

mod restart;
mod torn;
use crate::penalty::Penalty;
use crate::topology::{Bonded, Surface, Topology};
use crate::{ContactError, ContactParams};
pub use restart::{ContactState, GuardState};

/// What one force evaluation found. Energies are per unit thickness in the units of the
/// stiffness (J when k_p is in N/m for the whole slab).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactStep {
    /// Penalty energy stored, sum of 0.5 k_p (d_c - g)^2 over the active contacts (J).
    pub energy: f64,
    /// Work dissipated by friction over the step that led to this evaluation (J): the
    /// trapezoid rule, half of the last evaluation's friction forces' work and half of this
    /// one's, over the nodes' motion `dt v`. Positive but for a friction force that outlives
    /// a reversal of the motion by one step.
    pub friction_work: f64,
    /// Work dissipated by the normal dashpots of a restitution below 1 over the same step, by
    /// the same rule (J); 0 with the default restitution 1.
    #[serde(default)]
    pub damping_work: f64,
    /// Number of active contacts (node-edge, node-vertex and pairs of loose nodes).
    pub active: usize,
    /// Largest d_c - g over the active contacts (m); 0 when none is active. A value above
    /// d_c means a node went past a surface (g < 0).
    pub deepest_penetration: f64,
    /// Whether the candidate list was rebuilt in this call (re-read
    /// [`Contact::node_stiffness`] then).
    pub rebuilt: bool,
    /// Number of candidate pairs in the current list.
    pub candidates: usize,
    /// Passes cut in this call because they appeared deeper than motion allows (they start
    /// at zero force; see the crate documentation, "No energy from nothing").
    pub cut: usize,
    /// Candidate pairs skipped as degenerate in this call: a zero-length edge, or a node
    /// exactly on a two-sided edge or on another node (no normal direction).
    pub skipped: usize,
}

/// Counters over the life of a [`Contact`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContactStats {
    /// Grid (broad phase) builds, one per candidate-list rebuild. Stays 0 while there is one piece.
    pub grid_builds: u64,
    /// Surface extractions or updates (one per [`Contact::set_pieces`] that changed the
    /// partition into two or more pieces).
    pub surface_builds: u64,
    /// Force evaluations that did work (two or more pieces).
    pub evaluations: u64,
    /// Cells of zero reference area, ignored as sides of surfaces.
    pub degenerate_cells: usize,
}

/// A surface edge of the current partition, for inspection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SurfaceEdge {
    /// Its nodes. For a one-sided edge the piece's material is on the left of
    /// `nodes[0] -> nodes[1]`, so the outward normal is the right-hand normal.
    pub nodes: [usize; 2],
    /// The piece it belongs to.
    pub piece: u32,
    /// One-sided (one full cell beside it, signed gap) or two-sided (none, unsigned gap).
    pub one_sided: bool,
}

/// Penalty contact with Coulomb friction between the pieces of a 2D model; see the crate
/// documentation for the law, the surfaces, the friction regularisation and the stable-step
/// contribution.
#[derive(Clone, Debug)]
pub struct Contact {
    params: ContactParams,
    /// The normal dashpots of a restitution below 1, their damping ratio solved once.
    dashpot: Option<Dashpot>,
    mass: Arc<[f64]>,
    /// Reference positions (m): they size the grains of loose node pairs that start close.
    reference: Arc<[Point]>,
    topo: Topology,
    /// The pairs joined by a bond of any state ([`Contact::set_bonds`]).
    bonded: Bonded,
    /// Current partition (one label per node); empty until [`Contact::set_pieces`].
    piece: Vec<u32>,
    /// Two or more pieces (and so work to do).
    multi: bool,
    surf: Surface,
    full: Vec<bool>,
    /// The candidate list of the current partition (broad phase).
    cand: Candidates,
    stats: ContactStats,
    /// The active contacts of the current evaluation, for the friction pass.
    friction: Friction,
    /// The nodes the last evaluation wrote to ([`Contact::written_nodes`]).
    written: Vec<u32>,
    /// The nodes the last guard evaluation wrote to ([`Contact::guard_written_nodes`]).
    guard_written: Vec<u32>,
    /// Every node's reach and last penetration (no energy from nothing).
    guard: Guard,
    /// The torn cells of each piece, kept from turning inside out.
    cells_guarded: CellGuard,
}

impl Contact {
    /// A contact stage for a model with the given reference node positions (m), cells (node
    /// indices, any orientation: each is made counter-clockwise by its reference area; at
    /// least 3 nodes, convex, e.g. triangles and quadrilaterals), lumped node masses (kg,
    /// finite and > 0) and parameters. Until [`Contact::set_pieces`] names two or more pieces,
    /// the whole model is one piece and contact costs nothing. An empty model is valid (it
    /// never has contact).
    pub fn new<C: AsRef<[usize]>>(
        reference: &[Point],
        cells: &[C],
        mass: &[f64],
        params: ContactParams,
    ) -> Result<Self, ContactError> {
        Self::from_cells(reference, cells.iter().map(|c| c.as_ref().iter().copied()), mass, params)
    }

    /// [`Contact::new`] from the cells as they come (each its node indices), so that a caller
    /// holding them in another form or node order needs no copy of them all.
    pub fn from_cells<C: IntoIterator<Item = usize>>(
        reference: &[Point],
        cells: impl Iterator<Item = C>,
        mass: &[f64],
        params: ContactParams,
    ) -> Result<Self, ContactError> {
        Self::from_cells_shared(reference.into(), cells, mass.into(), params)
    }

    /// [`Contact::from_cells`] keeping the caller's own reference positions and masses, shared
    /// rather than copied (a solver holds them already).
    pub fn from_cells_shared<C: IntoIterator<Item = usize>>(
        reference: Arc<[Point]>,
        cells: impl Iterator<Item = C>,
        mass: Arc<[f64]>,
        params: ContactParams,
    ) -> Result<Self, ContactError> {
        params.validate()?;
        let n = reference.len();
        if n >= u32::MAX as usize {
            return Err(ContactError::TooManyNodes { n_nodes: n, max: u32::MAX as usize - 1 });
        }
        if mass.len() != n {
            return Err(ContactError::Length { what: "mass", len: mass.len(), expected: n });
        }
        if let Some(i) = mass.iter().position(|m| !(m.is_finite() && *m > 0.0)) {
            return Err(ContactError::Value {
                what: "mass of node",
                index: i,
                value: mass[i],
                expected: "must be finite and > 0 (kg)",
            });
        }
        if let Some(i) = reference.iter().position(|p| !(p.x.is_finite() && p.y.is_finite())) {
            let v = if reference[i].x.is_finite() { reference[i].y } else { reference[i].x };
            return Err(ContactError::Value {
                what: "reference position of node",
                index: i,
                value: v,
                expected: "must be finite (m)",
            });
        }
        let topo = Topology::from_cells(&reference, cells)?;
        let stats = ContactStats { degenerate_cells: topo.degenerate_cells, ..Default::default() };
        let distance = params.distance;
        let xi = params.damping_ratio();
        Ok(Contact {
            params,
            dashpot: (xi > 0.0).then_some(Dashpot { kp: params.stiffness, xi }),
            mass,
            reference,
            topo,
            bonded: Bonded::default(),
            piece: Vec::new(),
            multi: false,
            surf: Surface::default(),
            full: Vec::new(),
            cand: Candidates::new(),
            stats,
            friction: Friction::new(n),
            guard: Guard::new(n, distance),
            cells_guarded: CellGuard::default(),
            written: Vec::new(),
            guard_written: Vec::new(),
        })
    }

    /// The cells turned inside out at `x` (negative signed area, each cell's nodes as they
    /// were given, the same sum as dvib's `CellNodes::inverted`, so the same count).
    pub fn inverted_cells(&self, x: &[Point]) -> usize {
        self.inverted(x).count()
    }

    /// The cells turned inside out at `x` whose nodes all lie in one piece of `piece` (one
    /// label per node): a node that crossed an edge of a cell of its own piece, what the
    /// torn-cell guard and contact are there to prevent. The other inverted cells join nodes of
    /// different pieces: cells of crushed rock that have come apart, whose nodes moved past
    /// each other's lines.
    pub fn inverted_cells_within_a_piece(&self, x: &[Point], piece: &[u32]) -> usize {
        let one_piece = |c: usize| {
            let cell = self.topo.cell(c);
            cell.iter().all(|&i| piece[i as usize] == piece[cell[0] as usize])
        };
        self.inverted(x).filter(|&c| one_piece(c)).count()
    }

    /// The indices of the cells with a negative signed area at `x`, each cell's nodes as
    /// they were given.
    fn inverted<'a>(&'a self, x: &'a [Point]) -> impl Iterator<Item = usize> + 'a {
        let t = &self.topo;
        let mut given: Vec<u32> = Vec::new();
        (0..t.cell_ok.len()).filter(move |&c| {
            given.clear();
            given.extend_from_slice(t.cell(c));
            if t.reversed[c] {
                given.reverse();
            }
            math::twice_signed_area(x, &given) < 0.0
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ContactParams {
        &self.params
    }

    /// The number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.mass.len()
    }

    /// Whether there are two or more pieces (otherwise every call returns at once).
    pub fn is_active(&self) -> bool {
        self.multi
    }

    /// The piece of every node, as last set ([`Contact::set_pieces`] or a restore; empty
    /// before either).
    pub fn pieces(&self) -> &[u32] {
        &self.piece
    }

    /// Counters (grid builds, surface builds, evaluations).
    pub fn stats(&self) -> ContactStats {
        self.stats
    }

    /// The candidate search radius d_c + s (m) of node-edge pairs.
    pub fn search_radius(&self) -> f64 {
        self.params.distance + self.params.skin
    }

    /// The candidate search radius 2 d_c + s (m) of loose node pairs (two grains of radius d_c).
    pub fn grain_search_radius(&self) -> f64 {
        2.0 * self.params.distance + self.params.skin
    }

    /// Names the pairs of nodes joined by a bond, whatever its state (call once, with every
    /// bond of the model): a broken or failed bond is its pair's frictional contact, so two
    /// loose nodes it joins get no contact pass (which would double its stiffness). Errors on
    /// a node index out of range or a bond from a node to itself.
    pub fn set_bonds(&mut self, bonds: impl IntoIterator<Item = [usize; 2]>) -> Result<(), ContactError> {
        let n = self.n_nodes();
        let mut pairs = Vec::new();
        for (k, [a, b]) in bonds.into_iter().enumerate() {
            if a >= n || b >= n || a == b {
                return Err(ContactError::Value {
                    what: "bond",
                    index: k,
                    value: a.max(b) as f64,
                    expected: "two distinct nodes of the model",
                });
            }
            pairs.push([a as u32, b as u32]);
        }
        self.bonded = Bonded::new(n, &pairs);
        self.cand.invalidate();
        Ok(())
    }

    /// Sets the partition into pieces: one label per node (any `u32`; only equality
    /// matters), e.g. from [`crate::pieces`] over the intact bonds. Nodes of different pieces
    /// interact by contact; nodes of one piece never do (no self-contact within a piece). A
    /// partition equal to the current one is a no-op; one that splits pieces of the current
    /// one updates the surfaces at the nodes whose piece is new (linear in the surface and
    /// those nodes' cells); any other extracts them again (linear in nodes + cells + edges).
    /// Either way the candidate list is rebuilt at the next force evaluation. With one piece,
    /// contact is switched off and its lists freed.
    pub fn set_pieces(&mut self, piece_of_node: &[u32]) -> Result<(), ContactError> {
        let n = self.n_nodes();
        if piece_of_node.len() != n {
            return Err(ContactError::Length { what: "piece_of_node", len: piece_of_node.len(), expected: n });
        }
        if self.piece == piece_of_node {
            return Ok(());
        }
        let old = std::mem::replace(&mut self.piece, piece_of_node.to_vec());
        let was_multi = self.multi;
        self.multi = piece_of_node.iter().any(|&p| p != piece_of_node[0]);
        if !self.multi {
            self.guard.partition_changed(old);
            self.surf.clear();
            self.full = Vec::new();
            self.cand.free();
            return Ok(());
        }
        if !(was_multi && self.surf.update(&self.topo, &old, &self.piece, &mut self.full)) {
            self.surf.build(&self.topo, &self.piece, &mut self.full);
        }
        debug_assert!(
            {
                let (mut surf, mut full) = (Surface::default(), Vec::new());
                surf.build(&self.topo, &self.piece, &mut full);
                surf == self.surf && full == self.full
            },
            "the surface updated equals the surface built"
        );
        self.guard.partition_changed(old);
        self.cand.invalidate();
        self.stats.surface_builds += 1;
        Ok(())
    }

    /// The surface nodes of the current partition (global indices, ascending): the nodes
    /// that can touch another piece. Empty with one piece.
    pub fn surface_nodes(&self) -> &[u32] {
        &self.surf.nodes
    }

    /// The surface edges of the current partition.
    pub fn surface_edges(&self) -> Vec<SurfaceEdge> {
        self.surf
            .edges
            .iter()
            .map(|e| SurfaceEdge { nodes: [e.a as usize, e.b as usize], piece: e.piece, one_sided: e.one_sided })
            .collect()
    }

    /// The node-edge candidates of the current list, as (node, index into
    /// [`Contact::surface_edges`]), by node, then the edge's piece, then edge.
    pub fn candidate_edges(&self) -> Vec<[usize; 2]> {
        self.cand.edge_list(&self.surf)
    }

    /// The node-node candidates of the current list (pairs of loose nodes of different
    /// pieces), as (node, other node) with node < other node, by node then other node.
    pub fn candidate_node_pairs(&self) -> Vec<[usize; 2]> {
        self.cand.node_pair_list(&self.surf)
    }

    fn check_len(&self, what: &'static str, len: usize) -> Result<(), ContactError> {
        if len != self.n_nodes() {
            return Err(ContactError::Length { what, len, expected: self.n_nodes() });
        }
        Ok(())
    }

    /// Positions ([`Point`]) or velocities ([`Vector`]) of the surface nodes.
    fn check_finite<P: std::ops::Index<usize, Output = f64>>(
        &self,
        what: &'static str,
        x: &[P],
    ) -> Result<(), ContactError> {
        for &i in &self.surf.nodes {
            let p = &x[i as usize];
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(ContactError::NonFinite { what, node: i as usize, x: p[0], y: p[1] });
            }
        }
        Ok(())
    }

    /// Rebuilds the candidate list now at positions `x` (m), whatever the skin says. Errors
    /// on a wrong length or a non-finite surface-node position.
    pub fn rebuild(&mut self, x: &[Point]) -> Result<(), ContactError> {
        self.check_len("positions", x.len())?;
        if !self.multi {
            return Ok(());
        }
        self.check_finite("position", x)?;
        self.build_list(x);
        Ok(())
    }

    /// Rebuilds the candidate list if it is stale (new partition) or a surface node moved
    /// more than half the skin since the last build; returns whether it did.
    pub fn update(&mut self, x: &[Point]) -> Result<bool, ContactError> {
        self.check_len("positions", x.len())?;
        if !self.multi {
            return Ok(false);
        }
        self.check_finite("position", x)?;
        Ok(self.update_unchecked(x))
    }

    fn update_unchecked(&mut self, x: &[Point]) -> bool {
        let moved = self.cand.needs_rebuild(&self.surf, x, self.params.skin);
        if moved {
            self.build_list(x);
        }
        moved
    }

    /// Broad phase: rebuilds the candidate list at `x`.
    fn build_list(&mut self, x: &[Point]) {
        self.cand.build(&self.surf, &self.bonded, x, (self.search_radius(), self.grain_search_radius()));
        self.stats.grid_builds += 1;
    }

    /// The penalty stiffness (N/m) each node can see until the next rebuild of the
    /// candidate list, written to `out` (one entry per node): k_p for every candidate pair
    /// the node is part of (as the contacting node, an edge end, or either node of a pair of
    /// loose nodes). Every active contact is the pass of one node against one piece, at its
    /// nearest candidate edge of that piece (a vertex contact is at one of that edge's ends),
    /// or a pair of loose nodes: each uses a candidate of its own, and adds at most
    /// 2 k_p |w_i| <= 2 k_p to the Gershgorin row sum of its node i (weights w = 1, 1 - t, t),
    /// so with these values the solver's bound omega^2 <= max_i 2 (sum of k at i) / m_i counts
    /// contact exactly as it counts bonds. It over-counts (a node has 2-3 times more candidate
    /// edges than pieces near it); a smaller skin tightens it. The geometric part of the
    /// contact tangent, of relative size (d_c - s) / g (g the distance to a vertex) or
    /// (d_c - s) / (edge length), is not counted: it stays below about a third while
    /// penetrations stay below d_c / 4. Re-read after every call whose
    /// [`ContactStep::rebuilt`] is true, and after [`Contact::set_torn`]. The guarded cells'
    /// penalty is counted too ([`crate::orientation`]); without them, all zeros with one piece
    /// or before the first build.
    pub fn node_stiffness(&self, out: &mut [f64]) -> Result<(), ContactError> {
        self.check_len("node_stiffness", out.len())?;
        out.fill(0.0);
        if self.multi {
            self.cand.node_stiffness(&self.surf, self.params.stiffness, out);
        }
        self.cells_guarded.node_stiffness(out);
        Ok(())
    }

    /// [`Contact::forces`] on flat arrays `[x0, y0, x1, y1, ...]`.
    pub fn forces_flat(
        &mut self,
        x: &[f64],
        v: &[f64],
        dt: f64,
        forces_out: &mut [f64],
    ) -> Result<ContactStep, ContactError> {
        let n2 = 2 * self.n_nodes();
        for (what, len) in [("positions", x.len()), ("velocities", v.len()), ("forces", forces_out.len())] {
            if len != n2 {
                return Err(ContactError::Length { what, len, expected: n2 });
            }
        }
        let (xc, _) = x.as_chunks::<2>();
        let (vc, _) = v.as_chunks::<2>();
        let (fc, _) = forces_out.as_chunks_mut::<2>();
        self.forces(math::points_of_arrays(xc), math::vectors_of_arrays(vc), dt, math::vectors_of_arrays_mut(fc))
    }

    /// One contact evaluation at positions `x` (m) and velocities `v` (m/s), for a step of
    /// `dt` (s, finite and > 0; it sizes the friction regularisation): **adds** the contact
    /// forces (N) to `forces_out` and returns the energies and counts. Rebuilds the
    /// candidate list when needed (see [`ContactStep::rebuilt`]). With one piece it returns
    /// at once (zero step, nothing added). Errors, before anything is added, on a wrong
    /// length, a bad dt, or a non-finite position or velocity of a surface node (only
    /// surface nodes are checked, to keep the cost proportional to them; a non-finite
    /// interior node next to a surface can only flip the in/out sign of a vertex contact).
    /// Deterministic: contacts are summed in a fixed order (by node, then its edges, then
    /// its node pairs), so the same inputs give bit-identical forces, and a stale candidate list gives
    /// the same bits as a fresh one.
    pub fn forces(
        &mut self,
        x: &[Point],
        v: &[Vector],
        dt: f64,
        forces_out: &mut [Vector],
    ) -> Result<ContactStep, ContactError> {
        self.forces_inner(x, v, None, dt, forces_out)
    }

    /// [`Contact::forces`] with loose grains that spin: friction acts at the contact point,
    /// a lever arm from a spinning node's centre (its gap to a face, or half the distance to
    /// the other grain of a loose pair), so the relative velocity there counts the spin and
    /// the force turns the grain; the torques are **added** to `spin.torque`.
    pub fn forces_with_spin(
        &mut self,
        x: &[Point],
        v: &[Vector],
        spin: Spin,
        dt: f64,
        forces_out: &mut [Vector],
    ) -> Result<ContactStep, ContactError> {
        for (what, len) in
            [("spin.w", spin.w.len()), ("spin.iinv", spin.iinv.len()), ("spin.torque", spin.torque.len())]
        {
            self.check_len(what, len)?;
        }
        let mut spin = spin;
        self.forces_inner(x, v, Some(&mut spin), dt, forces_out)
    }

    /// The nodes the last evaluation ([`Contact::forces`] or [`Contact::forces_with_spin`])
    /// added a force or a torque to: the nodes of its active contacts, each listed once per
    /// contact (so some more than once). It added nothing to any other node, so a caller that
    /// keeps the contact forces apart can clear and rewrite only these instead of the whole
    /// surface. Empty before the first evaluation and while the model is one piece.
    pub fn written_nodes(&self) -> &[u32] {
        &self.written
    }

    fn forces_inner(
        &mut self,
        x: &[Point],
        v: &[Vector],
        spin: Option<&mut Spin>,
        dt: f64,
        forces_out: &mut [Vector],
    ) -> Result<ContactStep, ContactError> {
        self.check_len("positions", x.len())?;
        self.check_len("velocities", v.len())?;
        self.check_len("forces", forces_out.len())?;
        self.written.clear();
        if !self.multi {
            return Ok(ContactStep::default());
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ContactError::Parameter { name: "dt", value: dt, expected: "must be finite and > 0 (s)" });
        }
        self.check_finite("position", x)?;
        let mu = self.params.friction;
        // The friction pass also runs the normal dashpots of a restitution below 1.
        let dashpot = self.dashpot;
        let velocity_pass = mu > 0.0 || dashpot.is_some();
        if velocity_pass {
            self.check_finite("velocity", v)?;
        }
        self.stats.evaluations += 1;
        let rebuilt = self.update_unchecked(x);
        let mut step = ContactStep { rebuilt, candidates: self.cand.len(), ..Default::default() };
        let dc = self.params.distance;
        self.guard.after_split(&self.surf, &self.cand, x, &self.reference);
        self.friction.clear();
        let surf = &self.surf;
        let mut penalty = Penalty {
            kp: self.params.stiffness,
            keep_active: velocity_pass,
            watch: self.guard.watch(v, dt),
            friction: &mut self.friction,
            f: &mut *forces_out,
            written: &mut self.written,
        };
        for (k, &p) in surf.nodes.iter().enumerate() {
            let xp = x[p as usize];
            // One pass per other piece: p against the nearest point of that piece's surface.
            for edges in self.cand.piece_runs(surf, k) {
                let c = nearest(surf, x, edges, p, xp, &mut step.skipped);
                if let Some(c) = c.filter(|c| c.s < dc && c.s > -dc) {
                    penalty.pass(&c, [c.s.max(0.0), 0.0], &mut step);
                }
            }
            // Two loose nodes (no surface edge, so neither is met through an edge), two grains
            // of radius d_c: once per pair, with the lower node's reach.
            for &vk in self.cand.node_pairs(k) {
                let q = surf.nodes[vk as usize];
                let d = grain_diameter(&self.reference, p, q, dc);
                if let Some(c) = loose_pair(x, (p, xp), q, (d, dc), &mut step.skipped) {
                    // The contact point halfway between the two grains' centres.
                    let half = 0.5 * (c.s + d - dc).max(0.0);
                    penalty.pass(&c, [half, half], &mut step);
                }
            }
        }
        step.cut = penalty.watch.cut;
        if velocity_pass && !self.friction.is_empty() {
            // Also with no contact active now: the last forces' second half.
            let eta = self.params.friction_regularisation;
            (step.friction_work, step.damping_work) =
                self.friction.apply(&self.mass, mu, eta, v, spin, dashpot, dt, forces_out);
        }
        self.guard.finish();
        Ok(step)
    }
}
