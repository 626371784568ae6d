//! The solver's state and its construction from a model and options.

use std::sync::Arc;
use std::sync::atomic::Ordering::Relaxed;

use dvib::{BondLaw, BondPotential, BondState, Model};
use math::{Point, Vector};

use crate::accounts::{Accounts, Watch};
use crate::contact_stage::ContactStage;
use crate::error::SolveError;
use crate::huge;
use crate::kernel::{self, NodeStats};
use crate::kicks::Damping;
use crate::layout::{self, BondIndex, Incidences, Layout};
use crate::options::{self, ExplicitOptions, StableDt, TimeStep, opt_err};
use crate::stats::PartStats;
use crate::straight;

/// Nodes per chunk of the node passes (fixed: it sets the summation order).
pub const NODE_CHUNK: usize = 1024;

/// The node arrays, in internal order (see `layout`).
pub(crate) struct Nodes {
    /// Internal node -> model node, and back.
    pub node_of: Vec<u32>,
    pub node_at: Vec<u32>,
    /// Reference positions (shared with contact), positions and the next step's (m).
    pub x0: Arc<[Point]>,
    pub x: Vec<Point>,
    pub x_next: Vec<Point>,
    /// Velocities and the next step's (m/s).
    pub v: Vec<Vector>,
    pub v_next: Vec<Vector>,
    /// Total nodal force at the current full step (inside a run's fused steps only at nodes
    /// with a fixed component) (N).
    pub f: Vec<Vector>,
    /// External force of the current step: the constant loads plus contact (N).
    pub fext: Vec<Vector>,
    /// The constant loads (gravity, nodal forces) (N).
    pub fload: Vec<Vector>,
    /// Inverse mass per component, 0 on a fixed component (1/kg).
    pub minv: Vec<Vector>,
    /// Lumped mass (kg; shared with contact).
    pub mass: Arc<[f64]>,
    /// Extra stiffness per node for the stable bound, e.g. contact (N/m); empty for none.
    pub extra: Vec<f64>,
    /// Dashpot rates `c / m` per component (1/s), and their half-kick factors
    /// `exp(-c / m dt / 2)` at the current dt; both empty without dashpots.
    pub quiet_rate: Vec<Vector>,
    pub quiet: Vec<Vector>,
    /// The rotation of loose grains (docs/physics.md, section 8.9; `rotation`): angular
    /// velocity at the half step and the next step's (rad/s), torque of the current full step
    /// (N m), inverse moment of inertia (0 where a node is not loose), and the moment of
    /// inertia a node gets when it comes loose (kg m^2). All empty when grains do not rotate.
    pub w: Vec<f64>,
    pub w_next: Vec<f64>,
    pub tq: Vec<f64>,
    /// The contact friction's torque of the current step on each grain (N m).
    pub text: Vec<f64>,
    /// The broken bonds' rolling resistance torque of the last force pass (N m), for the
    /// second half of its work.
    pub roll: Vec<f64>,
    pub iinv: Vec<f64>,
    pub inertia: Vec<f64>,
}

/// The time step and the clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Clock {
    /// The step (s).
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Time and step at the last change of dt: time = offset + (steps - at) dt.
    pub time_offset: f64,
    pub steps_at_dt: u64,
}

impl Clock {
    /// Time (s): the sum of the steps taken.
    pub fn time(&self) -> f64 {
        self.time_offset + (self.steps - self.steps_at_dt) as f64 * self.dt
    }
}

/// A prescribed non-zero velocity component, whose reaction does work.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Moving {
    pub node: u32,
    pub comp: u8,
    pub velocity: f64,
    /// Reaction at the last force evaluation (N).
    pub reaction: f64,
}

/// Explicit dynamics of a DVIB model; see the crate documentation. Generic over the bond law
/// type (default [`BondLaw`]).
pub struct ExplicitSolver<L = BondLaw> {
    pub(crate) laws: Vec<L>,
    /// Per law slot, [`BondPotential::linear_intact_limit`] or `-inf`.
    pub(crate) linear_limit: Vec<f64>,
    /// Per law slot, the fast path's straight intact branch.
    pub(crate) fast_line: Vec<straight::FastLine>,
    /// The same per pair of slots.
    pub(crate) pair_table: straight::PairTable,
    /// Whether the force pass reads `pair_table` ([`straight::lines_pay`]).
    pub(crate) lines: bool,
    /// Per law slot, [`BondPotential::steady_intact_limit`] or `-inf`.
    pub(crate) steady_limit: Vec<f64>,
    /// Per law slot, [`BondPotential::intact_line_below`] or `IntactLine::NONE`.
    pub(crate) intact_line: Vec<dvib::IntactLine>,
    /// Per law slot, whether a broken or failed bond apart gets the law's `+0` without the
    /// law: [`BondPotential::free_apart`], and no bond friction (whose tangential account the
    /// slow path keeps).
    pub(crate) free_apart: Vec<bool>,
    /// Per internal node, its bonds' largest tangents summed (see `bound`).
    pub(crate) bond_stiffness: Vec<f64>,
    pub(crate) pool: Arc<rayon::ThreadPool>,
    pub(crate) nodes: Nodes,
    pub(crate) inc: Incidences,
    pub(crate) bonds: BondIndex,
    pub(crate) clock: Clock,
    pub(crate) damping: Damping,
    /// The stable bound, and what may exceed it.
    pub(crate) bound: StableDt,
    /// Per node chunk, its largest `omega^2` and the first node at it: the parts of `bound`,
    /// kept so that a change of extra stiffness at a few nodes redoes only their chunks
    /// (empty until the first bound, and after anything else sets `nodes.extra`).
    pub(crate) bound_parts: Vec<(f64, usize)>,
    pub(crate) allow_unstable_dt: bool,
    /// The fraction of the bound an automatic dt keeps when contact lowers the bound.
    pub(crate) auto_fraction: Option<f64>,
    pub(crate) moving: Vec<Moving>,
    /// Work array for per-chunk sums.
    pub(crate) stats: Vec<NodeStats>,
    /// Per task of the last force pass, its report (see `stats`).
    pub(crate) parts: Vec<PartStats>,
    /// Per node chunk: a bond with its lower end there left the intact state since the pieces
    /// were last computed (`contact_stage`; set by the force passes).
    pub(crate) torn_chunks: Vec<bool>,
    pub(crate) accounts: Accounts,
    pub(crate) watch: Watch,
    pub(crate) contact: Option<ContactStage>,
    /// Coulomb coefficient of broken and failed bonds in compression (docs/physics.md, 8).
    pub(crate) bond_friction: f64,
    /// Rolling resistance coefficient of loose grains (0 when they do not rotate).
    pub(crate) rolling_resistance: f64,
    /// Forces relaxed to zero over a time (a gradual excavation), if any.
    pub(crate) release: Option<crate::release::Release>,
    /// Where the stepping's time went so far.
    pub(crate) times: StepTimes,
    /// The step count at which `stats` hold the node chunks' bounding boxes of the positions
    /// (a `FUSED_WALLS` pass the last thing that moved the nodes); `None` when they do not.
    pub(crate) chunk_boxes_at: Option<u64>,
}

/// Wall time (s) of the parts of [`ExplicitSolver::run`], summed over the runs so far: what
/// `solve-dynamic` reports as the stepping's shares. A timing, not state: a restart starts
/// it again at zero.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StepTimes {
    /// The force passes and the kicks and drifts (the kernel).
    pub forces: f64,
    /// Contact: the penalty and friction forces, the walls, the torn cells' guard, the
    /// candidate list's rebuilds, and a gradual excavation's relaxed forces (the pieces and
    /// the bound not included).
    pub contact: f64,
    /// Recomputing the pieces after bonds broke.
    pub pieces: f64,
    /// Recomputing the stable bound after the contact list or the loose grains changed.
    pub bound: f64,
    /// The watchdog's checks (energies every `check_interval` steps).
    pub checks: f64,
}

impl<L: BondPotential + Send + Sync> ExplicitSolver<L> {
    /// Builds the solver. `laws[dvib::law_slot(material, kind)]` is the law of a bond. The
    /// model is taken by value so that its memory is released while the solver's arrays are
    /// built; clone it first to keep it.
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
        options::check(&options, n, nb)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads.unwrap_or(0))
            .build()
            .map_err(|e| SolveError::ThreadPool(e.to_string()))?;

        // The cells, compact, for contact's topology: the model's own go with the layout.
        let cells = if options.contact.is_some() { dvib::CellNodes::of(&model.cells) } else { Default::default() };
        let Layout { node_of, node_at, x0, mass, inc, bonds } = layout::build(model, laws.len())?;
        let nodes = Self::nodes(node_of, node_at, x0, mass, &options);
        let moving = options
            .fixed
            .iter()
            .filter(|d| d.velocity != 0.0)
            .map(|d| Moving {
                node: nodes.node_at[d.node],
                comp: d.component as u8,
                velocity: d.velocity,
                reaction: 0.0,
            })
            .collect();
        // Bonds not intact at the start (e.g. broken in the static stage) count as broken or
        // failed from the start: the counts are of bonds not intact, by kind.
        let mut accounts = Accounts::default();
        for (b, h) in options.initial_history.iter().enumerate() {
            let code = kernel::code_of(*h);
            for p in [bonds.pos[b] as usize, bonds.mirror[b] as usize] {
                inc.state[p].store(code, Relaxed);
                // A value of 0 is the array's own: its pages stay untouched (see `layout`).
                if code & kernel::VALUE_BIT != 0 {
                    inc.value[p].store(h.value.to_bits(), Relaxed);
                }
            }
            if h.state != BondState::Intact {
                if inc.law[bonds.pos[b] as usize] & 1 == 0 {
                    accounts.broken_intra += 1;
                } else {
                    accounts.failed_inter += 1;
                }
            }
        }
        // A bond of zero length at the start has no direction.
        for (b, &pos) in bonds.pos.iter().enumerate() {
            let d = nodes.x[inc.other[pos as usize] as usize] - nodes.x[bonds.lower(&inc, b)];
            let l2 = d.x.powi(2) + d.y.powi(2);
            if !(l2 > 0.0 && l2.is_finite()) {
                return Err(SolveError::InvalidBond {
                    bond: b,
                    what: "its nodes coincide (or are non-finite) at the start".into(),
                });
            }
        }
        let floor = match options.energy_floor {
            Some(f) => f,
            None => 0.5e-9 * inc.kl0.iter().zip(&inc.l0inv).map(|(kl, li)| kl / li).sum::<f64>(),
        };
        let damping = Damping {
            mass: 1.0, // set once dt is known
            local: 0.0,
            active: options.mass_damping > 0.0 || options.local_damping > 0.0 || !options.dashpots.is_empty(),
            global: options.mass_damping > 0.0 || options.local_damping > 0.0,
        };
        let linear_limit = laws.iter().map(|l| l.linear_intact_limit().unwrap_or(f64::NEG_INFINITY)).collect();
        let fast_line: Vec<_> = laws.iter().map(straight::FastLine::of).collect();
        let pair_table = straight::PairTable::new(&fast_line);
        let steady_limit = laws.iter().map(|l| l.steady_intact_limit().unwrap_or(f64::NEG_INFINITY)).collect();
        let intact_line = laws.iter().map(|l| l.intact_line_below().unwrap_or(dvib::IntactLine::NONE)).collect();
        let free_apart = laws.iter().map(|l| l.free_apart() && options.bond_friction == 0.0).collect();
        let bond_stiffness = Self::bond_stiffness(&laws, &inc);
        let mut solver = Self {
            linear_limit,
            fast_line,
            pair_table,
            lines: false, // chosen below, at the initial positions
            steady_limit,
            intact_line,
            free_apart,
            bond_stiffness,
            laws,
            pool: Arc::new(pool),
            nodes,
            inc,
            bonds,
            clock: Clock { dt: 0.0, steps: 0, time_offset: 0.0, steps_at_dt: 0 },
            damping,
            bound: StableDt::Bounded { dt: f64::INFINITY, node: 0 },
            bound_parts: Vec::new(),
            allow_unstable_dt: options.allow_unstable_dt,
            auto_fraction: match options.dt {
                TimeStep::Auto { fraction } => Some(fraction),
                TimeStep::Fixed(_) => None,
            },
            stats: vec![NodeStats::default(); n.div_ceil(NODE_CHUNK)],
            parts: Vec::new(),
            torn_chunks: vec![false; n.div_ceil(NODE_CHUNK)],
            moving,
            accounts,
            watch: Watch::new(&options, floor),
            contact: None,
            bond_friction: options.bond_friction,
            rolling_resistance: options.rolling_resistance.unwrap_or(0.0),
            release: None,
            times: StepTimes::default(),
            chunk_boxes_at: None,
        };
        if options.rolling_resistance.is_some() && options.bond_friction > 0.0 && options.contact.is_some() {
            solver.start_rotation();
        }
        if let Some(params) = options.contact {
            solver.start_contact(&cells, params)?;
            if let Some(stage) = solver.contact.as_mut() {
                stage.walls = options.walls.clone();
            }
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
        solver.set_quiet_factors();

        let (n, inc) = (&solver.nodes, &solver.inc);
        solver.lines = !solver.pair_table.pairs.is_empty()
            && options.pair_lines.unwrap_or_else(|| {
                straight::lines_pay(&solver.fast_line, &inc.adj_off, &inc.other, &inc.l0inv, &inc.law, &inc.state, &n.x)
            });
        // Initial forces (state updates at the start count as fracture), reactions, energies.
        let pool = solver.pool.clone();
        pool.install(|| solver.force_pass::<{ kernel::FORCES }>(false));
        solver.update_reactions(false);
        solver.start_accounts();
        Ok(solver)
    }

    /// The node arrays in internal order: positions from the initial displacements, the
    /// prescribed velocities on fixed components, the constant loads.
    fn nodes(node_of: Vec<u32>, node_at: Vec<u32>, x0: Arc<[Point]>, mass: Arc<[f64]>, o: &ExplicitOptions) -> Nodes {
        let n = node_of.len();
        let perm = |v: &[Vector]| -> Vec<Vector> {
            if v.is_empty() {
                huge::filled(n, Vector::zeros())
            } else {
                huge::collect(node_of.iter().map(|&i| v[i as usize]))
            }
        };
        let u = perm(&o.initial_displacement);
        let x: Vec<Point> = huge::collect(u.iter().zip(x0.iter()).map(|(&u, &p)| p + u));
        drop(u);
        let mut v = perm(&o.initial_velocity);
        let mut minv: Vec<Vector> = huge::collect(mass.iter().map(|&m| Vector::repeat(1.0 / m)));
        for dof in &o.fixed {
            let i = node_at[dof.node] as usize;
            minv[i][dof.component] = 0.0;
            v[i][dof.component] = dof.velocity;
        }
        let mut quiet_rate = Vec::new();
        if !o.dashpots.is_empty() {
            quiet_rate = vec![Vector::zeros(); n];
            for &(node, c) in &o.dashpots {
                let i = node_at[node] as usize;
                quiet_rate[i] += c / mass[i];
            }
        }
        let g = o.gravity;
        let mut fext: Vec<Vector> = huge::collect(mass.iter().map(|&m| m * g));
        for &(node, force) in &o.nodal_forces {
            fext[node_at[node] as usize] += force;
        }
        Nodes {
            node_of,
            node_at,
            x0,
            x,
            x_next: huge::filled(n, Point::origin()),
            v,
            v_next: huge::filled(n, Vector::zeros()),
            f: huge::filled(n, Vector::zeros()),
            fload: fext.clone(),
            fext,
            minv,
            mass,
            extra: Vec::new(),
            quiet: quiet_rate.clone(),
            quiet_rate,
            w: Vec::new(),
            w_next: Vec::new(),
            tq: Vec::new(),
            text: Vec::new(),
            roll: Vec::new(),
            iinv: Vec::new(),
            inertia: Vec::new(),
        }
    }

    /// The dashpots' half-kick factors at the current dt.
    pub(crate) fn set_quiet_factors(&mut self) {
        let h = 0.5 * self.clock.dt;
        let n = &mut self.nodes;
        for (q, r) in n.quiet.iter_mut().zip(&n.quiet_rate) {
            *q = r.map(|r| (-r * h).exp());
        }
    }

    /// The contact stage over the model's cells (model node indices), its pieces from the
    /// initial bond states, and its a-priori stiffness in the bound.
    fn start_contact(&mut self, cells: &dvib::CellNodes, params: contact::ContactParams) -> Result<(), SolveError> {
        let node_at = &self.nodes.node_at;
        let cells = cells.iter().map(|c| c.iter().map(|&i| node_at[i as usize] as usize));
        let (index, inc) = (&self.bonds, &self.inc);
        let bonds = (0..index.pos.len()).map(|b| [index.lower(inc, b), inc.other[index.pos[b] as usize] as usize]);
        let mut stage = ContactStage::new(self.nodes.x0.clone(), cells, self.nodes.mass.clone(), bonds, params)
            .map_err(|e| opt_err("contact", e.to_string()))?;
        let broken = self.accounts.broken_intra + self.accounts.failed_inter;
        stage
            .set_pieces(&self.intact_graph(), &self.torn_chunks, broken, 0)
            .map_err(|e| opt_err("contact", e.to_string()))?;
        self.nodes.extra = stage.apriori_extra();
        self.update_loose(&stage.loose);
        self.contact = Some(stage);
        Ok(())
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.clock.dt
    }

    /// Time (s): the sum of the steps taken (dt changes only when contact lowers the bound
    /// under an automatic dt).
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.clock.steps
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.x.len()
    }

    /// Number of bonds.
    pub fn bond_count(&self) -> usize {
        self.bonds.pos.len()
    }

    /// Whether the force pass reads a pair of incidences as one packed line
    /// ([`ExplicitOptions::pair_lines`]).
    pub fn pair_lines(&self) -> bool {
        self.lines
    }

    /// Worker threads of the solver's pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// `f` run in the solver's pool, so that a caller's parallel work on the solver's state
    /// (rayon's, such as a frame's cell stress) takes the run's threads, not all the cores.
    pub fn in_pool<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.install(f)
    }
}
