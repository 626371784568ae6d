//! The explicit solver: velocity Verlet with the lumped mass (PHYSICS.md section 4).
//!
//! # Step
//! With `h = dt / 2`, per step:
//! 1. kick and drift, per node: `v += h F / m`, damping, `x += dt v`;
//! 2. per node, over its bonds: strain `D = l / l0 - 1`, state update
//!    ([`BondPotential::step`]), and `F = F_ext + sum_b (f_b / l_b) (x_other - x_i)` in a fixed
//!    order; then `v += h F / m`, damping.
//!
//! Inside [`ExplicitSolver::run`], step 2 of one step and step 1 of the next are one fused
//! pass over the nodes (double-buffered positions and velocities), with the same operations in
//! the same order, so the result is bit-identical to stepping one at a time.
//!
//! Fixed components have `1 / m = 0` and keep their prescribed velocity (0 for a plain
//! support). Damping acts after each half kick, on free components only, as two exactly
//! accounted velocity maps: mass-proportional damping `C = a M` as `v *= exp(-a h)` (the exact
//! solution of `m v' = -a m v` over the half step), local damping as `|v| -= alpha |F| h / m`
//! clamped at zero (a force `alpha |F|` opposing the velocity that cannot reverse it). Each
//! map is an effective force `m (v - w) / h`; its dissipation is the trapezoid work of that
//! force over the drift of the step, as for every other force in velocity Verlet, so the
//! balance error stays the Verlet error alone.
//!
//! # Determinism
//! Every pass works on fixed chunks of [`NODE_CHUNK`] nodes; each chunk is processed
//! sequentially and per-chunk sums are added in chunk order, so any thread count gives
//! bit-identical results.
//!
//! # Energy accounting
//! Kinetic and strain energy are evaluated at output; the work of the constant loads
//! (gravity, nodal forces) is `sum F . (u - u_start)`, which is what the trapezoid rule on
//! force . displacement increments telescopes to for constant forces; the reactions of
//! prescribed-velocity DOFs are integrated by the trapezoid rule per step. A bond that breaks
//! or fails between `x_n` and `x_{n+1}` releases what the integrator took out of the
//! mechanical energy: `Phi_old(D_n) + (f_old(D_n) + f_new(D_{n+1})) (l_{n+1} - l_n) / 2 -
//! Phi_new(D_{n+1})`, the energy it held at the start of the step plus the trapezoid work
//! done on it during the step, minus what its compressive branch still stores. (Charging
//! `Phi_old(D_{n+1}) - Phi_new(D_{n+1})` instead, the energy at the first strain past the
//! limit, leaves a balance error of first order in dt: about 8 % at 0.9 of the bound in the
//! pull test, 2.3 % at half that; this form leaves a second-order one.)

use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering::Relaxed};

use dvib::{BondKind, BondLaw, BondPotential, BondState, Model};
use rayon::prelude::*;

use crate::contact_stage::ContactStage;
use crate::energy::{Energies, HistoryRecord};
use crate::error::SolveError;
use crate::huge;
use crate::kernel::{self, Damping, ForceData, NodeStats};
use crate::layout::{self, Layout};

/// Nodes per chunk of the node passes (fixed: it sets the summation order).
pub const NODE_CHUNK: usize = 1024;

/// The index into the `laws` vector of [`ExplicitSolver::new`] used by a bond of `material`
/// and `kind`: `2 * material + kind` (0 intra, 1 inter). A material without inter-block bonds
/// still needs a (any) law in its inter slot unless it is the last one.
pub fn law_slot(material: usize, kind: BondKind) -> usize {
    2 * material + kind as usize
}

/// The time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStep {
    /// An explicit step (s).
    Fixed(f64),
    /// `fraction` times the stable bound (an error when no bound exists).
    Auto {
        /// Fraction of the bound, in (0, 1] (default 0.9).
        fraction: f64,
    },
}

/// A fixed displacement component of a node, moving at a prescribed velocity (0 for a plain
/// support or roller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedDof {
    /// Model node index.
    pub node: usize,
    /// 0 for x, 1 for y.
    pub component: usize,
    /// Prescribed velocity (m/s), default 0.
    pub velocity: f64,
}

impl FixedDof {
    /// A support: the component is held at its initial value.
    pub fn fixed(node: usize, component: usize) -> Self {
        Self { node, component, velocity: 0.0 }
    }
}

/// Options of [`ExplicitSolver`]. Node indices are model indices.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitOptions {
    /// Time step (default `Auto { fraction: 0.9 }`).
    pub dt: TimeStep,
    /// Gravity (m/s^2), default 0; acts as `m g` on the lumped masses.
    pub gravity: [f64; 2],
    /// Mass-proportional damping `a` of `C = a M` (1/s), >= 0, default 0.
    pub mass_damping: f64,
    /// Local damping factor alpha, 0 <= alpha < 1, default 0.
    pub local_damping: f64,
    /// Fixed or prescribed-velocity components (default none). One entry per component.
    pub fixed: Vec<FixedDof>,
    /// External nodal forces (N), e.g. pressure loads turned into nodal forces by the caller;
    /// several entries on one node add up. Constant in time.
    pub nodal_forces: Vec<(usize, [f64; 2])>,
    /// Initial velocity per node (m/s); empty for rest. Overridden on prescribed components.
    pub initial_velocity: Vec<[f64; 2]>,
    /// Initial displacement per node (m), e.g. from the static stage; empty for none.
    pub initial_displacement: Vec<[f64; 2]>,
    /// Initial bond states (model order); empty for all intact.
    pub initial_state: Vec<BondState>,
    /// Worker threads; `None` for rayon's default (`RAYON_NUM_THREADS` or all cores).
    pub threads: Option<usize>,
    /// Accept a dt above the stable bound (default false: an error).
    pub allow_unstable_dt: bool,
    /// Watchdog interval in steps (default 100); the watchdog also runs at every record.
    pub check_interval: u64,
    /// Runaway factor (default 10): the run stops when kinetic + strain energy exceeds it times
    /// (initial kinetic + strain + |external work| + floor).
    pub runaway_factor: f64,
    /// Energy floor of the runaway test (J); `None` for `1e-9 * sum k l0^2`.
    pub energy_floor: Option<f64>,
    /// Contact between pieces not joined by an intact bond (PHYSICS.md section 5); `None`
    /// for none. With one piece it costs nothing.
    pub contact: Option<contact::ContactParams>,
}

impl Default for ExplicitOptions {
    fn default() -> Self {
        Self {
            dt: TimeStep::Auto { fraction: 0.9 },
            gravity: [0.0; 2],
            mass_damping: 0.0,
            local_damping: 0.0,
            fixed: Vec::new(),
            nodal_forces: Vec::new(),
            initial_velocity: Vec::new(),
            initial_displacement: Vec::new(),
            initial_state: Vec::new(),
            threads: None,
            allow_unstable_dt: false,
            check_interval: 100,
            runaway_factor: 10.0,
            energy_floor: None,
            contact: None,
        }
    }
}

/// The stable time step bound of PHYSICS.md section 4:
/// `omega_max^2 <= max_i 2 (sum_b k_max_b + extra_i) / m_i`, `dt <= 2 / omega_max`.
#[derive(Clone, Debug, PartialEq)]
pub enum StableDt {
    /// The bound (s) and the model node that sets it (`dt` is infinite without bonds).
    Bounded { dt: f64, node: usize },
    /// No bound: a bond can stiffen without limit (an uncapped exponential law).
    Unbounded { bond: usize, reason: String },
}

impl StableDt {
    /// The bound (s), `None` when unbounded.
    pub fn dt(&self) -> Option<f64> {
        match self {
            StableDt::Bounded { dt, .. } => Some(*dt),
            StableDt::Unbounded { .. } => None,
        }
    }
}

/// One state of the run in model order, as a caller writes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Step index.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Displacement from the reference positions (m), per model node.
    pub displacement: Vec<[f64; 2]>,
    /// Velocity (m/s), per model node.
    pub velocity: Vec<[f64; 2]>,
    /// Bond states, per model bond.
    pub state: Vec<BondState>,
}

/// Accumulated accounts (J) and counters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Accounts {
    damping: f64,
    friction: f64,
    fracture: f64,
    reaction_work: f64,
    broken_intra: u64,
    failed_inter: u64,
}

/// The last state the watchdog accepted (internal order).
#[derive(Clone, Debug)]
struct Snapshot {
    step: u64,
    x: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    /// Incidence state codes.
    state: Vec<u8>,
    accounts: Accounts,
    reactions: Vec<f64>,
}

/// A prescribed non-zero velocity component, whose reaction does work.
#[derive(Clone, Copy, Debug)]
struct Moving {
    node: u32,
    comp: u8,
    velocity: f64,
    /// Reaction at the last force evaluation (N).
    reaction: f64,
}

/// Explicit dynamics of a DVIB model; see the module documentation. Generic over the bond
/// law type (default [`BondLaw`]).
pub struct ExplicitSolver<L = BondLaw> {
    laws: Vec<L>,
    /// Per law slot, [`BondPotential::linear_intact_limit`] or `-inf`.
    linear_limit: Vec<f64>,
    pool: Arc<rayon::ThreadPool>,
    dt: f64,
    bound: StableDt,
    allow_unstable_dt: bool,
    damping: Damping,
    check_interval: u64,
    runaway_factor: f64,
    floor: f64,
    // Nodes, internal order.
    node_of: Vec<u32>,
    node_at: Vec<u32>,
    x0: Vec<[f64; 2]>,
    x: Vec<[f64; 2]>,
    x_next: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    v_next: Vec<[f64; 2]>,
    /// Total nodal force at the current full step (inside a run's fused steps only at nodes
    /// with a fixed component).
    f: Vec<[f64; 2]>,
    /// External force of the current step: the constant loads plus contact (N).
    fext: Vec<[f64; 2]>,
    /// The constant loads (gravity, nodal forces) (N).
    fload: Vec<[f64; 2]>,
    minv: Vec<[f64; 2]>,
    mass: Vec<f64>,
    extra: Vec<f64>,
    // Incidences (CSR).
    adj_off: Vec<u32>,
    other: Vec<u32>,
    l0inv: Vec<f64>,
    kl0: Vec<f64>,
    law: Vec<u16>,
    state: Vec<AtomicU8>,
    // Bonds, model order.
    bond_pos: Vec<u32>,
    bond_node: Vec<u32>,
    bond_cell: Vec<u32>,
    cell_volume: Vec<f64>,
    // Work array for per-chunk sums.
    stats: Vec<NodeStats>,
    // Prescribed velocities.
    moving: Vec<Moving>,
    // Run state and accounts.
    steps: u64,
    accounts: Accounts,
    load_work_offset: f64,
    initial_mechanical: f64,
    history: Vec<HistoryRecord>,
    last_good: Snapshot,
    failure: Option<SolveError>,
    contact: Option<ContactStage>,
    /// The fraction of the bound that an automatic dt keeps when contact lowers the bound.
    auto_fraction: Option<f64>,
    /// Time and step at the last change of dt: time = offset + (steps - at) dt.
    time_offset: f64,
    steps_at_dt: u64,
}

fn opt_err(key: &'static str, what: impl Into<String>) -> SolveError {
    SolveError::InvalidOption { key, what: what.into() }
}

fn finite2(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

fn state_of(code: u8) -> BondState {
    BondState::from_code(code).unwrap_or(BondState::Broken)
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// Builds the solver. `laws[law_slot(material, kind)]` is the law of a bond (see
    /// [`law_slot`]). The model is taken by value so that its memory is released while the
    /// solver's arrays are built; clone it first to keep it.
    ///
    /// Errors: any invalid model entry, law parameter or option; a dt above the stable bound
    /// unless `allow_unstable_dt`; `TimeStep::Auto` without a bound.
    pub fn new(model: Model, laws: Vec<L>, options: ExplicitOptions) -> Result<Self, SolveError> {
        let n = model.nodes.len();
        let nb = model.bonds.len();
        if laws.len() > usize::from(u16::MAX) + 1 {
            return Err(opt_err("laws", format!("{} laws: at most 65536", laws.len())));
        }
        for (i, law) in laws.iter().enumerate() {
            law.validate().map_err(|what| SolveError::InvalidLaw { index: i, what })?;
        }
        Self::check_options(&options, n, nb)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads.unwrap_or(0))
            .build()
            .map_err(|e| SolveError::ThreadPool(e.to_string()))?;

        let cells: Vec<Vec<usize>> =
            if options.contact.is_some() { model.cells.iter().map(|c| c.nodes.clone()).collect() } else { Vec::new() };
        let Layout {
            node_of,
            node_at,
            x0,
            mass,
            adj_off,
            other,
            l0inv,
            kl0,
            law,
            bond_pos,
            bond_mirror,
            bond_node,
            bond_cell,
            cell_volume,
        } = layout::build(model, laws.len())?;

        // Node arrays in internal order.
        let perm = |v: &[[f64; 2]]| -> Vec<[f64; 2]> {
            if v.is_empty() { huge::filled(n, [0.0; 2]) } else { huge::collect(node_of.iter().map(|&i| v[i as usize])) }
        };
        let mut x = perm(&options.initial_displacement);
        for (xi, p) in x.iter_mut().zip(&x0) {
            xi[0] += p[0];
            xi[1] += p[1];
        }
        let mut v = perm(&options.initial_velocity);
        let mut minv: Vec<[f64; 2]> = huge::collect(mass.iter().map(|&m| [1.0 / m, 1.0 / m]));
        let mut moving = Vec::new();
        for dof in &options.fixed {
            let i = node_at[dof.node] as usize;
            minv[i][dof.component] = 0.0;
            v[i][dof.component] = dof.velocity;
            if dof.velocity != 0.0 {
                moving.push(Moving {
                    node: i as u32,
                    comp: dof.component as u8,
                    velocity: dof.velocity,
                    reaction: 0.0,
                });
            }
        }
        let g = options.gravity;
        let mut fext: Vec<[f64; 2]> = huge::collect(mass.iter().map(|&m| [m * g[0], m * g[1]]));
        for &(node, force) in &options.nodal_forces {
            let i = node_at[node] as usize;
            fext[i][0] += force[0];
            fext[i][1] += force[1];
        }
        let state: Vec<AtomicU8> = huge::collect((0..2 * nb).map(|_| AtomicU8::new(0)));
        // Bonds not intact at the start (e.g. broken in the static stage) count as broken or
        // failed from the start: the counts are of bonds not intact, by kind.
        let mut accounts = Accounts::default();
        for (b, s) in options.initial_state.iter().enumerate() {
            state[bond_pos[b] as usize].store(s.code(), Relaxed);
            state[bond_mirror[b] as usize].store(s.code(), Relaxed);
            if *s != BondState::Intact {
                if law[bond_pos[b] as usize] & 1 == 0 {
                    accounts.broken_intra += 1;
                } else {
                    accounts.failed_inter += 1;
                }
            }
        }
        drop(bond_mirror);
        // A bond of zero length at the start has no direction.
        for (b, (&pos, &i)) in bond_pos.iter().zip(&bond_node).enumerate() {
            let (a, c) = (x[i as usize], x[other[pos as usize] as usize]);
            let l2 = (c[0] - a[0]).powi(2) + (c[1] - a[1]).powi(2);
            if !(l2 > 0.0 && l2.is_finite()) {
                return Err(SolveError::InvalidBond {
                    bond: b,
                    what: "its nodes coincide (or are non-finite) at the start".into(),
                });
            }
        }

        let floor = match options.energy_floor {
            Some(f) => f,
            None => 0.5e-9 * kl0.iter().zip(&l0inv).map(|(kl, li)| kl / li).sum::<f64>(),
        };
        let damping = Damping {
            mass: 1.0, // set once dt is known
            local: 0.0,
            active: options.mass_damping > 0.0 || options.local_damping > 0.0,
        };
        let linear_limit = laws.iter().map(|l| l.linear_intact_limit().unwrap_or(f64::NEG_INFINITY)).collect();
        let mut solver = Self {
            linear_limit,
            laws,
            pool: Arc::new(pool),
            dt: 0.0,
            bound: StableDt::Bounded { dt: f64::INFINITY, node: 0 },
            allow_unstable_dt: options.allow_unstable_dt,
            damping,
            check_interval: options.check_interval,
            runaway_factor: options.runaway_factor,
            floor,
            node_of,
            node_at,
            x0,
            x,
            x_next: huge::filled(n, [0.0; 2]),
            v,
            v_next: huge::filled(n, [0.0; 2]),
            f: huge::filled(n, [0.0; 2]),
            fload: fext.clone(),
            fext,
            minv,
            mass,
            extra: Vec::new(),
            adj_off,
            other,
            l0inv,
            kl0,
            law,
            state,
            bond_pos,
            bond_node,
            bond_cell,
            cell_volume,
            stats: vec![NodeStats::default(); n.div_ceil(NODE_CHUNK)],
            moving,
            steps: 0,
            accounts,
            load_work_offset: 0.0,
            initial_mechanical: 0.0,
            history: Vec::new(),
            last_good: Snapshot {
                step: 0,
                x: Vec::new(),
                v: Vec::new(),
                state: Vec::new(),
                accounts: Accounts::default(),
                reactions: Vec::new(),
            },
            failure: None,
            contact: None,
            auto_fraction: match options.dt {
                TimeStep::Auto { fraction } => Some(fraction),
                TimeStep::Fixed(_) => None,
            },
            time_offset: 0.0,
            steps_at_dt: 0,
        };
        if let Some(params) = options.contact {
            let cells: Vec<Vec<usize>> =
                cells.iter().map(|c| c.iter().map(|&i| solver.node_at[i] as usize).collect()).collect();
            let bonds: Vec<[usize; 2]> = solver
                .bond_pos
                .iter()
                .zip(&solver.bond_node)
                .map(|(&pos, &i)| [i as usize, solver.other[pos as usize] as usize])
                .collect();
            let mut stage = ContactStage::new(&solver.x0, &cells, &solver.mass, bonds, params)
                .map_err(|e| opt_err("contact", e.to_string()))?;
            let broken = solver.accounts.broken_intra + solver.accounts.failed_inter;
            stage.set_pieces(&solver.bond_states(), n, broken, 0).map_err(|e| opt_err("contact", e.to_string()))?;
            solver.extra = stage.apriori_extra();
            solver.contact = Some(stage);
        }

        solver.bound = solver.compute_bound();
        let dt = match options.dt {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Auto { fraction } => match &solver.bound {
                StableDt::Bounded { dt, .. } if dt.is_finite() => fraction * dt,
                StableDt::Bounded { .. } => {
                    return Err(SolveError::NoStableBound {
                        reason: "the model has no bonds, so nothing limits the step".into(),
                    });
                }
                StableDt::Unbounded { reason, .. } => {
                    return Err(SolveError::NoStableBound { reason: reason.clone() });
                }
            },
        };
        solver.set_dt_checked(dt)?;
        solver.damping.mass = (-options.mass_damping * 0.5 * dt).exp();
        solver.damping.local = options.local_damping * 0.5 * dt;

        // Initial forces (state updates at the start count as fracture), reactions, energies.
        let pool = solver.pool.clone();
        pool.install(|| solver.force_pass::<{ kernel::FORCES }>(false));
        solver.update_reactions(false);
        solver.load_work_offset = solver.load_work_raw();
        let e = solver.energies();
        solver.initial_mechanical = e.kinetic + e.strain;
        solver.history.push(e.record());
        solver.take_snapshot();
        Ok(solver)
    }

    fn check_options(o: &ExplicitOptions, n: usize, nb: usize) -> Result<(), SolveError> {
        match o.dt {
            TimeStep::Fixed(dt) if !(dt.is_finite() && dt > 0.0) => {
                return Err(opt_err("dt", format!("{dt} s: must be finite and > 0")));
            }
            TimeStep::Auto { fraction } if !(fraction.is_finite() && fraction > 0.0) => {
                return Err(opt_err("dt", format!("auto fraction {fraction}: must be finite and > 0")));
            }
            _ => {}
        }
        if !finite2(o.gravity) {
            return Err(opt_err("gravity", format!("{:?} is not finite", o.gravity)));
        }
        if !(o.mass_damping.is_finite() && o.mass_damping >= 0.0) {
            return Err(opt_err("mass_damping", format!("{}: must be finite and >= 0", o.mass_damping)));
        }
        if !(o.local_damping >= 0.0 && o.local_damping < 1.0) {
            return Err(opt_err("local_damping", format!("{}: must be in [0, 1)", o.local_damping)));
        }
        let mut seen = std::collections::HashSet::new();
        for d in &o.fixed {
            if d.node >= n {
                return Err(opt_err("fixed", format!("node {} does not exist ({n} nodes)", d.node)));
            }
            if d.component > 1 {
                return Err(opt_err(
                    "fixed",
                    format!("component {} of node {}: must be 0 (x) or 1 (y)", d.component, d.node),
                ));
            }
            if !d.velocity.is_finite() {
                return Err(opt_err("fixed", format!("velocity of node {} is not finite", d.node)));
            }
            if !seen.insert((d.node, d.component)) {
                return Err(opt_err("fixed", format!("component {} of node {} is given twice", d.component, d.node)));
            }
        }
        for &(node, f) in &o.nodal_forces {
            if node >= n {
                return Err(opt_err("nodal_forces", format!("node {node} does not exist ({n} nodes)")));
            }
            if !finite2(f) {
                return Err(opt_err("nodal_forces", format!("force {f:?} on node {node} is not finite")));
            }
        }
        for (key, v) in [("initial_velocity", &o.initial_velocity), ("initial_displacement", &o.initial_displacement)] {
            if !v.is_empty() && v.len() != n {
                return Err(opt_err(key, format!("{} entries for {n} nodes", v.len())));
            }
            if let Some(i) = v.iter().position(|p| !finite2(*p)) {
                return Err(opt_err(key, format!("node {i}: {:?} is not finite", v[i])));
            }
        }
        if !o.initial_state.is_empty() && o.initial_state.len() != nb {
            return Err(opt_err("initial_state", format!("{} entries for {nb} bonds", o.initial_state.len())));
        }
        if o.threads == Some(0) {
            return Err(opt_err("threads", "0 threads: give at least 1, or None for the default"));
        }
        if o.check_interval == 0 {
            return Err(opt_err("check_interval", "must be >= 1 step"));
        }
        if !(o.runaway_factor.is_finite() && o.runaway_factor > 1.0) {
            return Err(opt_err("runaway_factor", format!("{}: must be finite and > 1", o.runaway_factor)));
        }
        if let Some(f) = o.energy_floor
            && !(f.is_finite() && f >= 0.0)
        {
            return Err(opt_err("energy_floor", format!("{f} J: must be finite and >= 0")));
        }
        Ok(())
    }

    fn set_dt_checked(&mut self, dt: f64) -> Result<(), SolveError> {
        if let StableDt::Bounded { dt: bound, node } = self.bound
            && dt > bound
            && !self.allow_unstable_dt
        {
            return Err(SolveError::DtAboveBound { dt, bound, node });
        }
        self.dt = dt;
        Ok(())
    }

    /// The bound from the current extra stiffness.
    fn compute_bound(&self) -> StableDt {
        let n = self.x.len();
        let mut w2 = 0.0f64;
        let mut node = 0usize;
        for i in 0..n {
            let mut k = self.extra.get(i).copied().unwrap_or(0.0);
            for p in self.adj_off[i] as usize..self.adj_off[i + 1] as usize {
                match self.laws[self.law[p] as usize].max_tangent(self.kl0[p] * self.l0inv[p]) {
                    Some(t) => k += t,
                    None => {
                        let o = self.other[p] as usize;
                        let (a, b) = (self.node_of[i], self.node_of[o]);
                        return StableDt::Unbounded {
                            bond: self.bond_between(i, p),
                            reason: format!(
                                "the bond between nodes {} and {} has a law whose tangent is \
                                 unbounded (an exponential bond without compression_cap stiffens \
                                 without limit in compression)",
                                a.min(b),
                                a.max(b)
                            ),
                        };
                    }
                }
            }
            let w = 2.0 * k / self.mass[i];
            if w > w2 {
                w2 = w;
                node = self.node_of[i] as usize;
            }
        }
        let dt = if w2 > 0.0 { 2.0 / w2.sqrt() } else { f64::INFINITY };
        StableDt::Bounded { dt, node }
    }

    /// The model bond of incidence `p` at internal node `i` (slow; for messages).
    fn bond_between(&self, i: usize, p: usize) -> usize {
        let o = self.other[p] as usize;
        let (lo, hi) = (i.min(o), i.max(o));
        self.bond_pos
            .iter()
            .zip(&self.bond_node)
            .position(|(&q, &n)| n as usize == lo && self.other[q as usize] as usize == hi)
            .unwrap_or(0)
    }

    /// The stable time step bound (PHYSICS.md section 4), including the extra stiffness.
    pub fn stable_dt(&self) -> &StableDt {
        &self.bound
    }

    /// Sets an extra stiffness per model node (N/m), e.g. a contact stage's penalty stiffness,
    /// that the stable bound counts like a bond's `k_max`; an empty slice clears it. Errors
    /// when the current dt is then above the bound (unless `allow_unstable_dt`); the extra
    /// stiffness stays set either way, so that the bound reported is the true one.
    pub fn set_extra_stiffness(&mut self, per_node: &[f64]) -> Result<&StableDt, SolveError> {
        if !per_node.is_empty() && per_node.len() != self.x.len() {
            return Err(opt_err("extra_stiffness", format!("{} entries for {} nodes", per_node.len(), self.x.len())));
        }
        if let Some(i) = per_node.iter().position(|k| !(k.is_finite() && *k >= 0.0)) {
            return Err(opt_err("extra_stiffness", format!("node {i}: {} N/m must be finite and >= 0", per_node[i])));
        }
        self.extra =
            if per_node.is_empty() { Vec::new() } else { self.node_of.iter().map(|&i| per_node[i as usize]).collect() };
        self.bound = self.compute_bound();
        self.set_dt_checked(self.dt)?;
        Ok(&self.bound)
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
        if let Some(e) = &self.failure {
            return Err(e.clone());
        }
        if n == 0 {
            return Ok(());
        }
        let pool = self.pool.clone();
        pool.install(|| {
            self.kick_drift();
            for k in 1..=n {
                self.contact_forces()?;
                // A smaller dt from a rebuild of the contact list: this step drifted with the
                // old dt, so it ends with the old half kick (a full step), and the next step
                // starts with the new dt.
                let new_dt = self.contact.as_mut().and_then(|c| c.pending_dt.take());
                let full = k == n || (self.steps + 1).is_multiple_of(self.check_interval) || new_dt.is_some();
                if full {
                    self.force_pass::<{ kernel::FINAL }>(true);
                    std::mem::swap(&mut self.v, &mut self.v_next);
                    self.update_reactions(true);
                    self.steps += 1;
                    if let Some(dt) = new_dt {
                        self.change_dt(dt);
                    }
                    if self.steps.is_multiple_of(self.check_interval) {
                        self.check()?;
                    }
                    if k < n {
                        self.kick_drift();
                    }
                } else {
                    self.force_pass::<{ kernel::FUSED }>(true);
                    std::mem::swap(&mut self.v, &mut self.v_next);
                    std::mem::swap(&mut self.x, &mut self.x_next);
                    self.update_reactions(true);
                    self.steps += 1;
                }
            }
            Ok(())
        })
    }

    /// Computes the energies now, runs the watchdog, and appends a history record.
    pub fn record(&mut self) -> Result<HistoryRecord, SolveError> {
        if let Some(e) = &self.failure {
            return Err(e.clone());
        }
        let e = self.check()?;
        let r = e.record();
        self.history.push(r);
        Ok(r)
    }

    /// The history records: one at construction, one per [`ExplicitSolver::record`].
    pub fn history(&self) -> &[HistoryRecord] {
        &self.history
    }

    fn kick_drift(&mut self) {
        let (h, dt, damp) = (0.5 * self.dt, self.dt, self.damping);
        self.x
            .par_chunks_mut(NODE_CHUNK)
            .zip(self.v.par_chunks_mut(NODE_CHUNK))
            .zip(self.f.par_chunks(NODE_CHUNK))
            .zip(self.minv.par_chunks(NODE_CHUNK))
            .zip(self.mass.par_chunks(NODE_CHUNK))
            .zip(self.stats.par_iter_mut())
            .for_each(|(((((x, v), f), minv), mass), st)| {
                st.damping = kernel::kick_drift_chunk(x, v, f, minv, mass, h, dt, damp);
            });
        for st in &self.stats {
            self.accounts.damping += st.damping;
        }
    }

    fn force_data(&self, previous: bool) -> ForceData<'_, L> {
        ForceData {
            laws: &self.laws,
            linear_limit: &self.linear_limit,
            x: &self.x,
            v: &self.v,
            dt: self.dt,
            previous,
            adj_off: &self.adj_off,
            other: &self.other,
            l0inv: &self.l0inv,
            kl0: &self.kl0,
            law: &self.law,
            state: &self.state,
            fext: &self.fext,
            minv: &self.minv,
            mass: &self.mass,
        }
    }

    /// One force pass in `MODE` (see `kernel`); adds the chunks' released energy, damping and
    /// counts to the accounts in chunk order.
    fn force_pass<const MODE: u8>(&mut self, previous: bool) {
        let (h, dt, damp) = (0.5 * self.dt, self.dt, self.damping);
        let data = ForceData {
            laws: &self.laws,
            linear_limit: &self.linear_limit,
            x: &self.x,
            v: &self.v,
            dt,
            previous,
            adj_off: &self.adj_off,
            other: &self.other,
            l0inv: &self.l0inv,
            kl0: &self.kl0,
            law: &self.law,
            state: &self.state,
            fext: &self.fext,
            minv: &self.minv,
            mass: &self.mass,
        };
        self.f
            .par_chunks_mut(NODE_CHUNK)
            .zip(self.v_next.par_chunks_mut(NODE_CHUNK))
            .zip(self.x_next.par_chunks_mut(NODE_CHUNK))
            .zip(self.stats.par_iter_mut())
            .enumerate()
            .for_each(|(c, (((f, vn), xn), st))| {
                *st = kernel::force_chunk::<L, MODE>(data, c * NODE_CHUNK, f, vn, xn, h, dt, damp);
            });
        // In chunk order, and the next step's first half kick after this step's second, as
        // single steps would add them: the accounts are bit-identical either way.
        for st in &self.stats {
            self.accounts.fracture += st.released;
            self.accounts.damping += st.damping;
            self.accounts.broken_intra += u64::from(st.broken_intra);
            self.accounts.failed_inter += u64::from(st.failed_inter);
        }
        if MODE == kernel::FUSED {
            for st in &self.stats {
                self.accounts.damping += st.damping_next;
            }
        }
    }

    /// Reactions at prescribed-velocity DOFs, and their work by the trapezoid rule.
    fn update_reactions(&mut self, integrate: bool) {
        let dt = self.dt;
        for m in &mut self.moving {
            let r = -self.f[m.node as usize][m.comp as usize];
            if integrate {
                self.accounts.reaction_work += 0.5 * (m.reaction + r) * m.velocity * dt;
            }
            m.reaction = r;
        }
    }

    fn load_work_raw(&self) -> f64 {
        self.x
            .par_chunks(NODE_CHUNK)
            .zip(self.x0.par_chunks(NODE_CHUNK))
            .zip(self.fload.par_chunks(NODE_CHUNK))
            .map(|((x, x0), fe)| {
                x.iter().zip(x0).zip(fe).map(|((x, x0), f)| f[0] * (x[0] - x0[0]) + f[1] * (x[1] - x0[1])).sum::<f64>()
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    }

    fn kinetic(&self) -> f64 {
        self.v
            .par_chunks(NODE_CHUNK)
            .zip(self.mass.par_chunks(NODE_CHUNK))
            .map(|(v, m)| v.iter().zip(m).map(|(v, &m)| 0.5 * m * (v[0] * v[0] + v[1] * v[1])).sum::<f64>())
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    }

    fn strain(&self) -> f64 {
        let data = self.force_data(false);
        let n = self.x.len();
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
            step: self.steps,
            kinetic,
            strain,
            contact: self.contact.as_ref().map_or(0.0, |c| c.energy),
            load_work: load - self.load_work_offset,
            reaction_work: self.accounts.reaction_work,
            damping: self.accounts.damping + self.accounts.friction,
            fracture: self.accounts.fracture,
            broken_intra: self.accounts.broken_intra,
            failed_inter: self.accounts.failed_inter,
        }
    }

    fn take_snapshot(&mut self) {
        let snap = &mut self.last_good;
        snap.step = self.steps;
        snap.x.clone_from(&self.x);
        snap.v.clone_from(&self.v);
        snap.state.clear();
        snap.state.extend(self.state.iter().map(|s| s.load(Relaxed)));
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
    fn check(&mut self) -> Result<Energies, SolveError> {
        let e = self.energies();
        let mechanical = e.kinetic + e.strain + e.contact;
        let budget = self.initial_mechanical + e.external_work().abs() + self.floor;
        let what = if !(mechanical.is_finite() && e.load_work.is_finite() && e.reaction_work.is_finite()) {
            Some(format!(
                "non-finite energy (kinetic {:e} J, strain {:e} J, contact {:e} J, external work {:e} J)",
                e.kinetic,
                e.strain,
                e.contact,
                e.external_work()
            ))
        } else if mechanical > self.runaway_factor * budget {
            Some(format!(
                "runaway energy: kinetic + strain + contact = {mechanical:e} J (contact {:e} J) exceeds {} x \
                 (initial {:e} J + |external work| {:e} J + floor {:e} J)",
                e.contact,
                self.runaway_factor,
                self.initial_mechanical,
                e.external_work().abs(),
                self.floor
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
                    step: self.steps,
                    time: self.time(),
                    what,
                    cause: self.likely_cause(Some((e.contact, budget))),
                    last_good_step: self.last_good.step,
                };
                self.failure = Some(err.clone());
                Err(err)
            }
        }
    }

    /// The likely cause of a failure; `contact` is (the contact energy, the run's energy
    /// budget) (J) at a watchdog check.
    fn likely_cause(&self, contact: Option<(f64, f64)>) -> String {
        let distance = self.contact.as_ref().map(|c| c.contact.params().distance);
        match (&self.bound, contact, distance) {
            (StableDt::Bounded { dt, node }, _, _) if self.dt > *dt => format!(
                "dt = {:e} s is above the stable bound {:e} s (set by node {node}); the run was \
                 forced with allow_unstable_dt",
                self.dt, dt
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
                "a bond law stiffening: {reason}; dt = {:e} s is too large for the compression \
                 reached (cap the law or lower dt)",
                self.dt
            ),
            (StableDt::Bounded { .. }, _, _) => "dt is within the bound, so a bond law stiffening beyond \
                 its max_tangent, an extra (contact) stiffness not declared through \
                 set_extra_stiffness, or loads far beyond the model's strength"
                .into(),
        }
    }

    /// The last state the watchdog accepted (step 0 at the least), in model order.
    pub fn last_good(&self) -> Frame {
        let snap = &self.last_good;
        self.frame_of(snap.step, &snap.x, &snap.v, |p| snap.state[p])
    }

    /// Goes back to the last good state (positions, velocities, states, accounts) and clears
    /// a watchdog failure, so that the caller can, e.g., write it or go on differently.
    pub fn restore_last_good(&mut self) {
        let snap = &self.last_good;
        self.steps = snap.step;
        self.x.copy_from_slice(&snap.x);
        self.v.copy_from_slice(&snap.v);
        for (s, &c) in self.state.iter().zip(&snap.state) {
            s.store(c, Relaxed);
        }
        for (m, &r) in self.moving.iter_mut().zip(&snap.reactions) {
            m.reaction = r;
        }
        let accounts = snap.accounts;
        let pool = self.pool.clone();
        // The forces at an accepted state; re-evaluating them changes no state.
        pool.install(|| self.force_pass::<{ kernel::FORCES }>(false));
        self.accounts = accounts;
        self.failure = None;
    }

    /// The watchdog failure that stopped the run, if any.
    pub fn failure(&self) -> Option<&SolveError> {
        self.failure.as_ref()
    }

    fn frame_of(&self, step: u64, x: &[[f64; 2]], v: &[[f64; 2]], state: impl Fn(usize) -> u8) -> Frame {
        let n = self.x.len();
        let mut displacement = vec![[0.0; 2]; n];
        let mut velocity = vec![[0.0; 2]; n];
        for (k, &i) in self.node_of.iter().enumerate() {
            displacement[i as usize] = [x[k][0] - self.x0[k][0], x[k][1] - self.x0[k][1]];
            velocity[i as usize] = v[k];
        }
        let state = self.bond_pos.iter().map(|&p| state_of(state(p as usize))).collect();
        Frame { step, time: step as f64 * self.dt, displacement, velocity, state }
    }

    /// The current state in model order.
    pub fn frame(&self) -> Frame {
        self.frame_of(self.steps, &self.x, &self.v, |p| self.state[p].load(Relaxed))
    }

    /// Displacements from the reference positions (m), per model node.
    pub fn displacements(&self) -> Vec<[f64; 2]> {
        self.node_at
            .iter()
            .map(|&k| {
                let (x, x0) = (self.x[k as usize], self.x0[k as usize]);
                [x[0] - x0[0], x[1] - x0[1]]
            })
            .collect()
    }

    /// Current positions (m), per model node.
    pub fn positions(&self) -> Vec<[f64; 2]> {
        self.node_at.iter().map(|&k| self.x[k as usize]).collect()
    }

    /// Velocities (m/s), per model node.
    pub fn velocities(&self) -> Vec<[f64; 2]> {
        self.node_at.iter().map(|&k| self.v[k as usize]).collect()
    }

    /// Total nodal forces (N): external loads minus bond forces, per model node; at a fixed
    /// component it is minus the reaction.
    pub fn nodal_forces(&self) -> Vec<[f64; 2]> {
        self.node_at.iter().map(|&k| self.f[k as usize]).collect()
    }

    /// Bond states, per model bond.
    pub fn bond_states(&self) -> Vec<BondState> {
        self.bond_pos.iter().map(|&p| state_of(self.state[p as usize].load(Relaxed))).collect()
    }

    /// (vector from the owning node to the other, length, strain, state) of model bond `b`.
    fn bond_geometry(&self, b: usize) -> ([f64; 2], f64, f64, BondState) {
        let (p, i) = (self.bond_pos[b] as usize, self.bond_node[b] as usize);
        let (a, c) = (self.x[i], self.x[self.other[p] as usize]);
        let (dx, dy) = (c[0] - a[0], c[1] - a[1]);
        let l = (dx * dx + dy * dy).sqrt();
        ([dx, dy], l, l * self.l0inv[p] - 1.0, state_of(self.state[p].load(Relaxed)))
    }

    /// Bond forces (N, tension positive), per model bond.
    pub fn bond_forces(&self) -> Vec<f64> {
        (0..self.bond_pos.len())
            .map(|b| {
                let p = self.bond_pos[b] as usize;
                let (_, _, d, st) = self.bond_geometry(b);
                self.kl0[p] * self.laws[self.law[p] as usize].force_factor(d, st)
            })
            .collect()
    }

    /// Bond strains `D = l / l0 - 1`, per model bond.
    pub fn bond_strains(&self) -> Vec<f64> {
        (0..self.bond_pos.len()).map(|b| self.bond_geometry(b).2).collect()
    }

    /// Cell stress (Pa), the virial `sigma_c = (1 / V_c) sum_b f l n (x) n` over the bonds
    /// whose `cell` is the cell, per model cell, as `[[sxx, sxy], [syx, syy]]` (tension
    /// positive). A merged bond (one node pair shared by two cells, stiffness summed) counts
    /// in its first cell only, so the per-cell values of a merged model are not each cell's
    /// own stress; `sum_c V_c sigma_c` over any union of whole bonds is exact.
    pub fn cell_stress(&self) -> Vec<[[f64; 2]; 2]> {
        let mut sigma = vec![[[0.0; 2]; 2]; self.cell_volume.len()];
        for b in 0..self.bond_pos.len() {
            let p = self.bond_pos[b] as usize;
            let ([dx, dy], l, d, st) = self.bond_geometry(b);
            let f = self.kl0[p] * self.laws[self.law[p] as usize].force_factor(d, st);
            let s = f / l;
            let c = &mut sigma[self.bond_cell[b] as usize];
            c[0][0] += s * dx * dx;
            c[0][1] += s * dx * dy;
            c[1][1] += s * dy * dy;
        }
        for (c, &vol) in sigma.iter_mut().zip(&self.cell_volume) {
            c[0][0] /= vol;
            c[0][1] /= vol;
            c[1][1] /= vol;
            c[1][0] = c[0][1];
        }
        sigma
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Time (s): the sum of the steps taken (dt changes only when contact lowers the bound
    /// under an automatic dt).
    pub fn time(&self) -> f64 {
        self.time_offset + (self.steps - self.steps_at_dt) as f64 * self.dt
    }

    /// Contact so far: (whether several pieces exist, deepest penetration (m), friction work
    /// (J)); `None` without contact.
    pub fn contact_summary(&self) -> Option<(bool, f64, f64)> {
        self.contact.as_ref().map(|c| (c.active, c.deepest, c.friction))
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
    fn contact_forces(&mut self) -> Result<(), SolveError> {
        let Some(mut stage) = self.contact.take() else { return Ok(()) };
        let result = self.contact_forces_with(&mut stage);
        self.contact = Some(stage);
        result
    }

    fn contact_forces_with(&mut self, stage: &mut ContactStage) -> Result<(), SolveError> {
        let broken = self.accounts.broken_intra + self.accounts.failed_inter;
        if stage.pieces_due(broken, self.steps) {
            let states = self.bond_states();
            stage
                .set_pieces(&states, self.x.len(), broken, self.steps)
                .map_err(|e| opt_err("contact", e.to_string()))?;
        }
        if !stage.active {
            return Ok(());
        }
        for f in stage.fc.iter_mut() {
            *f = [0.0; 2];
        }
        let step =
            stage.contact.forces(&self.x, &self.v, self.dt, &mut stage.fc).map_err(|e| SolveError::Unstable {
                step: self.steps,
                time: self.time(),
                what: format!("contact: {e}"),
                cause: self.likely_cause(None),
                last_good_step: self.last_good.step,
            })?;
        stage.energy = step.energy;
        stage.friction += step.friction_work;
        self.accounts.friction += step.friction_work;
        stage.deepest = stage.deepest.max(step.deepest_penetration);
        stage.cut += step.cut as u64;
        for ((fe, fl), fc) in self.fext.iter_mut().zip(&self.fload).zip(&stage.fc) {
            fe[0] = fl[0] + fc[0];
            fe[1] = fl[1] + fc[1];
        }
        if step.rebuilt {
            let mut k = vec![0.0; self.x.len()];
            stage.contact.node_stiffness(&mut k).map_err(|e| opt_err("contact", e.to_string()))?;
            for (k, a) in k.iter_mut().zip(&stage.apriori) {
                *k = k.max(*a);
            }
            self.extra = k;
            self.bound = self.compute_bound();
            stage.pending_dt = None;
            match (self.auto_fraction, self.bound.dt()) {
                (Some(fraction), Some(bound)) if self.dt > bound => stage.pending_dt = Some(fraction * bound),
                // A fixed dt above the bound that counts the candidates: the count is an
                // upper bound (a node sees 2-3 times more candidates than contacts), so the
                // run goes on, recorded in the summary, with the watchdog on guard.
                (None, Some(bound)) if self.dt > bound => {
                    stage.above_bound += 1;
                    stage.lowest_bound = stage.lowest_bound.min(bound);
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// A new dt from the next step on (call it between steps: after a step's closing half
    /// kick, before the next one's first): the time so far is kept, and the damping factors
    /// that depend on dt follow.
    fn change_dt(&mut self, dt: f64) {
        self.time_offset = self.time();
        self.steps_at_dt = self.steps;
        let a = -(self.damping.mass.ln()) / (0.5 * self.dt);
        let alpha = self.damping.local / (0.5 * self.dt);
        self.dt = dt;
        self.damping.mass = (-a * 0.5 * dt).exp();
        self.damping.local = alpha * 0.5 * dt;
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.x.len()
    }

    /// Number of bonds.
    pub fn bond_count(&self) -> usize {
        self.bond_pos.len()
    }

    /// Worker threads of the solver's pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}
