//! Load stepping, Newton-Raphson with a backtracking line search, and the breakage rounds.

use crate::error::StaticError;
use crate::linear::{LinearSolver, LinearTimes, Method};
use crate::supports::check_supports;
use crate::system::{Bonds, FIXED, System, reference_lengths};
use crate::{FixedDof, law_slot};
use dvib::{BondPotential, BondState, History, Model};
use math::{DIM, Matrix, Point, Vector};
use std::time::Instant;

/// Backtracking on the residual norm: the step `alpha du` is accepted when
/// `||r(u + alpha du)|| <= (1 - c alpha) ||r(u)||`, halving alpha from 1 otherwise.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LineSearch {
    /// Most halvings of the step (default 10, down to alpha = 1/1024). When none gives a
    /// decrease, the trial with the smallest residual is taken.
    pub max_halvings: u32,
    /// Sufficient-decrease constant c (default 1e-4).
    pub sufficient_decrease: f64,
}

impl Default for LineSearch {
    fn default() -> Self {
        LineSearch { max_halvings: 10, sufficient_decrease: 1e-4 }
    }
}

/// Options of a static solve (the scenario's `static` section and the line search).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticOptions {
    /// Number of equal load increments (>= 1); step s solves at load factor s / load_steps.
    pub load_steps: usize,
    /// Convergence on the residual relative to the load (0 < tolerance < 1).
    pub tolerance: f64,
    /// Most Newton iterations (linear solves) per round; a round is one Newton solve at one
    /// load level with the bond states frozen, and breakage starts a new round.
    pub max_iterations: usize,
    pub line_search: LineSearch,
}

/// Time spent in one load step (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct StepTimes {
    /// Internal forces and tangent values assembled into the sparse pattern.
    pub assemble: f64,
    /// Internal forces alone (line-search trials, convergence checks, breakage checks).
    pub residual: f64,
    /// Symbolic factorisation (only when first needed: step 1, or the first LU).
    pub symbolic: f64,
    /// Numeric factorisations, failed Cholesky attempts included.
    pub factorize: f64,
    /// Triangular solves.
    pub solve: f64,
    /// Wall time of the whole step.
    pub total: f64,
}

impl std::ops::AddAssign for StepTimes {
    fn add_assign(&mut self, o: Self) {
        self.assemble += o.assemble;
        self.residual += o.residual;
        self.symbolic += o.symbolic;
        self.factorize += o.factorize;
        self.solve += o.solve;
        self.total += o.total;
    }
}

/// One Newton solve at a load level with the bond states frozen.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Round {
    /// Residual norm `||lambda R - F_int||` over the free components (N): before the first
    /// iteration, then after each one.
    pub residuals: Vec<f64>,
    /// The same relative to the load norm `||lambda R||`.
    pub relative_residuals: Vec<f64>,
    /// Line-search step length of each iteration (1 = full Newton step).
    pub step_lengths: Vec<f64>,
    /// Factorisation that solved each iteration's system.
    pub solvers: Vec<Method>,
    /// Intra-block bonds that broke when the states were updated after this round.
    pub broken_intra: usize,
    /// Inter-block bonds that failed when the states were updated after this round.
    pub failed_inter: usize,
}

/// What one load step did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct StepRecord {
    /// 1-based step index.
    pub step: usize,
    /// Load factor lambda = step / load_steps.
    pub load_factor: f64,
    /// `||lambda R||` (N), the scale of the convergence test.
    pub load_norm: f64,
    /// Newton iterations (linear solves) over all rounds.
    pub newton_iterations: usize,
    /// Intra-block bonds broken in this step.
    pub broken_intra: usize,
    /// Inter-block bonds failed in this step.
    pub failed_inter: usize,
    /// The first round, then one per breakage re-solve.
    pub rounds: Vec<Round>,
    pub times: StepTimes,
}

/// A tangent matrix in compressed columns over the free components (both triangles).
#[derive(Clone, Debug, PartialEq)]
pub struct Tangent {
    /// Number of free components (rows and columns).
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
    /// Entries (N/m), aligned with `row_idx`.
    pub values: Vec<f64>,
    /// Equation of each global component `2 * node + c`, `None` where fixed.
    pub equation: Vec<Option<usize>>,
}

/// The static solver of one model with its laws, supports and reference load.
pub struct StaticSolver<L: BondPotential> {
    model: Model,
    laws: Vec<L>,
    law: Vec<u32>,
    ref_len: Vec<f64>,
    fixed: Vec<bool>,
    /// Reference load R at load factor 1, per global dof (N).
    load: Vec<f64>,
    u: Vec<f64>,
    states: Vec<History>,
    sys: System,
    lin: LinearSolver,
    values: Vec<f64>,
    f_int: Vec<f64>,
    load_factor: f64,
    /// Largest model dimension (m), the runaway guard's scale.
    size: f64,
}

fn norm_free(v: &[f64], eq: &[u32]) -> f64 {
    v.iter().zip(eq).filter(|(_, e)| **e != FIXED).map(|(x, _)| x * x).sum::<f64>().sqrt()
}

impl<L: BondPotential> StaticSolver<L> {
    /// A solver for `model`. `laws[law_slot(material, kind)]` is each bond's law; `fixed`
    /// lists the components held at zero; `load` is the reference load per node (N) at load
    /// factor 1 (gravity and pressures, already turned into nodal forces). Refuses a model
    /// whose supports leave a rigid-body motion free ([`StaticError::Mechanism`]).
    pub fn new(model: Model, laws: Vec<L>, fixed: &[FixedDof], load: Vec<Vector>) -> Result<Self, StaticError> {
        let n = model.nodes.len();
        for (i, l) in laws.iter().enumerate() {
            l.validate().map_err(|m| StaticError::Input(format!("law {i}: {m}")))?;
        }
        let mut law = Vec::with_capacity(model.bonds.len());
        for (b, bond) in model.bonds.iter().enumerate() {
            let s = law_slot(bond.material, bond.kind);
            if s >= laws.len() {
                return Err(StaticError::Input(format!(
                    "bond {b} needs law slot {s} (material {}, kind {:?}), but only {} laws are given",
                    bond.material,
                    bond.kind,
                    laws.len()
                )));
            }
            if bond.nodes[0] >= n || bond.nodes[1] >= n {
                return Err(StaticError::Input(format!("bond {b} names a node past the {n} nodes")));
            }
            law.push(s as u32);
        }
        if load.len() != n {
            return Err(StaticError::Input(format!("{} nodal loads for {n} nodes", load.len())));
        }
        if let Some(i) = load.iter().position(|f| !(f.x.is_finite() && f.y.is_finite())) {
            return Err(StaticError::Input(format!("the load on node {i} is not finite")));
        }
        let mut fixed_mask = vec![false; 2 * n];
        for d in fixed {
            if d.node >= n || d.component > 1 {
                return Err(StaticError::Input(format!("fixed component {d:?} is not in the model")));
            }
            fixed_mask[2 * d.node + d.component] = true;
        }
        check_supports(&model, fixed)?;
        let sys = System::new(&model, &fixed_mask)?;
        let lin = LinearSolver::new(sys.free, sys.col_ptr.clone(), sys.row_idx.clone());
        let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
        for p in &model.nodes {
            for k in 0..DIM {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let diagonal = hi - lo;
        let size = diagonal.x.hypot(diagonal.y);
        let nnz = sys.nonzeros();
        Ok(StaticSolver {
            states: vec![History::default(); model.bonds.len()],
            u: vec![0.0; 2 * n],
            f_int: vec![0.0; 2 * n],
            values: vec![0.0; nnz],
            load: load.iter().flat_map(|f| [f.x, f.y]).collect(),
            fixed: fixed_mask,
            ref_len: reference_lengths(&model),
            model,
            laws,
            law,
            sys,
            lin,
            load_factor: 0.0,
            size,
        })
    }

    fn bonds(&self) -> Bonds<'_, L> {
        Bonds { model: &self.model, laws: &self.laws, law: &self.law, ref_len: &self.ref_len }
    }

    /// Run every load step; `observer` sees each step's record as it completes.
    pub fn run(
        &mut self,
        options: &StaticOptions,
        mut observer: impl FnMut(&StepRecord),
    ) -> Result<Vec<StepRecord>, StaticError> {
        if options.load_steps == 0 || options.max_iterations == 0 || !(options.tolerance > 0.0) {
            return Err(StaticError::Input("load_steps and max_iterations must be >= 1, tolerance > 0".into()));
        }
        let mut out = Vec::with_capacity(options.load_steps);
        for s in 1..=options.load_steps {
            let factor = s as f64 / options.load_steps as f64;
            let rec = self.solve_level(s, factor, options)?;
            observer(&rec);
            out.push(rec);
        }
        Ok(out)
    }

    /// Solve at one load factor from the current state (step index `step` for messages),
    /// with breakage rounds until no bond breaks.
    pub fn solve_level(
        &mut self,
        step: usize,
        factor: f64,
        options: &StaticOptions,
    ) -> Result<StepRecord, StaticError> {
        let started = Instant::now();
        let lin_before = self.lin.times;
        let mut rec = StepRecord { step, load_factor: factor, ..StepRecord::default() };
        self.load_factor = factor;
        let target: Vec<f64> = self.load.iter().map(|r| factor * r).collect();
        let load_norm = target.iter().map(|x| x * x).sum::<f64>().sqrt();
        rec.load_norm = load_norm;
        let mut times = StepTimes::default();
        loop {
            let round = self.newton(step, &target, load_norm, options, &mut times, &rec)?;
            rec.newton_iterations += round.solvers.len();
            rec.rounds.push(round);
            // Breakage: irreversible state updates at the converged displacements.
            let t = Instant::now();
            let (mut broken, mut failed) = (0, 0);
            {
                let bonds = Bonds { model: &self.model, laws: &self.laws, law: &self.law, ref_len: &self.ref_len };
                for b in 0..self.states.len() {
                    let (old, l0) = (self.states[b], self.model.bonds[b].l0);
                    let d = bonds.eval(b, &self.u, old).d;
                    let new = self.laws[self.law[b] as usize].update(d, l0, old);
                    // A new round only when a bond leaves the intact state: a history value
                    // that grows (a joint past its peak) changes no force at this strain.
                    if new.state != old.state {
                        match new.state {
                            BondState::Failed => failed += 1,
                            _ => broken += 1,
                        }
                    }
                    self.states[b] = new;
                }
            }
            times.residual += t.elapsed().as_secs_f64();
            let last = rec.rounds.last_mut().expect("a round was pushed");
            last.broken_intra = broken;
            last.failed_inter = failed;
            rec.broken_intra += broken;
            rec.failed_inter += failed;
            if broken + failed == 0 {
                break;
            }
        }
        let lin = self.lin.times;
        times.symbolic = lin.symbolic - lin_before.symbolic;
        times.factorize = lin.factorize - lin_before.factorize;
        times.solve = lin.solve - lin_before.solve;
        times.total = started.elapsed().as_secs_f64();
        rec.times = times;
        Ok(rec)
    }

    /// Residual `target - F_int(u)` (all dofs; only the free ones matter) and its free norm.
    fn residual(&mut self, target: &[f64], step: usize, iteration: usize) -> Result<(Vec<f64>, f64), StaticError> {
        let mut f = std::mem::take(&mut self.f_int);
        let r = self.bonds().internal_forces(&self.u, &self.states, &mut f);
        self.f_int = f;
        r.map_err(|b| self.bond_error(b, step, iteration))?;
        let r: Vec<f64> = target.iter().zip(&self.f_int).map(|(t, f)| t - f).collect();
        let n = norm_free(&r, &self.sys.eq);
        Ok((r, n))
    }

    fn bond_error(&self, b: usize, step: usize, iteration: usize) -> StaticError {
        let e = self.bonds().eval(b, &self.u, self.states[b]);
        if !(e.l > 0.0) {
            StaticError::Collapsed { step, iteration, bond: b }
        } else {
            StaticError::NonFinite { step, iteration, what: format!("force of bond {b} at strain {:e}", e.d) }
        }
    }

    fn broken_so_far(&self) -> usize {
        self.states.iter().filter(|s| !s.state.is_intact()).count()
    }

    fn newton(
        &mut self,
        step: usize,
        target: &[f64],
        load_norm: f64,
        options: &StaticOptions,
        times: &mut StepTimes,
        rec: &StepRecord,
    ) -> Result<Round, StaticError> {
        let mut round = Round::default();
        let rel = |r: f64| if load_norm > 0.0 { r / load_norm } else { r };
        let t = Instant::now();
        let (_, mut rnorm) = self.residual(target, step, 0)?;
        times.residual += t.elapsed().as_secs_f64();
        round.residuals.push(rnorm);
        round.relative_residuals.push(rel(rnorm));
        let mut method = Method::Cholesky;
        let free = self.sys.free;
        let mut iteration = 0;
        let mut u_trial = vec![0.0; self.u.len()];
        loop {
            if rnorm <= options.tolerance * load_norm || rnorm == 0.0 {
                return Ok(round);
            }
            if iteration == options.max_iterations {
                return Err(StaticError::NotConverged {
                    step,
                    load_factor: rec.load_factor,
                    iterations: iteration,
                    residual: rnorm,
                    relative: rel(rnorm),
                    tolerance: options.tolerance,
                    context: match (rec.broken_intra + rec.failed_inter, self.broken_so_far()) {
                        (_, 0) => String::new(),
                        (k, all) => format!("; {all} bonds broken or failed so far, {k} of them in this step"),
                    },
                });
            }
            iteration += 1;
            // Tangent and residual at u.
            let t = Instant::now();
            let mut f = std::mem::take(&mut self.f_int);
            let mut values = std::mem::take(&mut self.values);
            let a = self.bonds().assemble(&self.sys, &self.u, &self.states, &mut f, &mut values);
            self.f_int = f;
            self.values = values;
            a.map_err(|b| self.bond_error(b, step, iteration))?;
            times.assemble += t.elapsed().as_secs_f64();
            let mut rhs = vec![0.0; free];
            for (g, &e) in self.sys.eq.iter().enumerate() {
                if e != FIXED {
                    rhs[e as usize] = target[g] - self.f_int[g];
                }
            }
            let used = self.lin.solve(&self.values, &mut rhs, method).map_err(|why| {
                let broken = self.broken_so_far();
                StaticError::Singular {
                    step,
                    iteration,
                    why: why.to_string(),
                    hint: if broken == 0 {
                        "nothing has broken yet: the supports or the mesh leave part of the model free".into()
                    } else {
                        format!("{broken} bonds have broken or failed; broken bonds carry no tension, so a piece held only by them is free")
                    },
                    broken,
                }
            })?;
            // Stay with LU for the rest of the round once Cholesky has failed.
            method = used;
            // Backtracking line search on the residual norm.
            let t = Instant::now();
            let u0 = self.u.clone();
            let mut alpha = 1.0;
            let mut best: Option<(f64, f64)> = None; // (alpha, residual)
            for _ in 0..=options.line_search.max_halvings {
                for (g, &e) in self.sys.eq.iter().enumerate() {
                    u_trial[g] = if e == FIXED { u0[g] } else { u0[g] + alpha * rhs[e as usize] };
                }
                std::mem::swap(&mut self.u, &mut u_trial);
                let trial = self.residual(target, step, iteration);
                std::mem::swap(&mut self.u, &mut u_trial);
                let tn = match trial {
                    Ok((_, n)) if n.is_finite() => n,
                    _ => f64::INFINITY,
                };
                if best.is_none_or(|(_, b)| tn < b) {
                    best = Some((alpha, tn));
                }
                if tn <= (1.0 - options.line_search.sufficient_decrease * alpha) * rnorm {
                    break;
                }
                alpha *= 0.5;
            }
            let (alpha, tn) = best.expect("at least one trial");
            if !tn.is_finite() {
                return Err(StaticError::NonFinite {
                    step,
                    iteration,
                    what: "every line-search trial gave a non-finite or collapsed state".into(),
                });
            }
            for (g, &e) in self.sys.eq.iter().enumerate() {
                if e != FIXED {
                    self.u[g] = u0[g] + alpha * rhs[e as usize];
                }
            }
            let (_, n) = self.residual(target, step, iteration)?;
            times.residual += t.elapsed().as_secs_f64();
            rnorm = n;
            round.residuals.push(rnorm);
            round.relative_residuals.push(rel(rnorm));
            round.step_lengths.push(alpha);
            round.solvers.push(used);
            let umax = self.u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if umax > self.size {
                return Err(StaticError::Singular {
                    step,
                    iteration,
                    why: format!("displacements reached {umax:.3e} m, more than the model's size {:.3e} m", self.size),
                    hint: "a piece is free to move, or the load exceeds what the model can carry".into(),
                    broken: self.broken_so_far(),
                });
            }
        }
    }

    /// The model being solved.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The current load factor.
    pub fn load_factor(&self) -> f64 {
        self.load_factor
    }

    /// Displacement per node (m).
    pub fn displacements(&self) -> Vec<Vector> {
        self.u.chunks_exact(2).map(|c| Vector::new(c[0], c[1])).collect()
    }

    /// Bond histories (state and law value), in model order.
    pub fn bond_histories(&self) -> &[History] {
        &self.states
    }

    /// Bond states, in model order.
    pub fn bond_states(&self) -> Vec<BondState> {
        self.states.iter().map(|h| h.state).collect()
    }

    /// Bond forces (N, tension positive), in model order.
    pub fn bond_forces(&self) -> Vec<f64> {
        let b = self.bonds();
        (0..self.model.bonds.len()).map(|i| b.eval(i, &self.u, self.states[i]).f).collect()
    }

    /// Internal force per node (N) at the current displacements.
    pub fn internal_forces(&self) -> Vec<Vector> {
        let mut f = vec![0.0; self.u.len()];
        let _ = self.bonds().internal_forces(&self.u, &self.states, &mut f);
        f.chunks_exact(2).map(|c| Vector::new(c[0], c[1])).collect()
    }

    /// Applied load per node (N) at the current load factor.
    pub fn applied(&self) -> Vec<Vector> {
        self.load.chunks_exact(2).map(|c| Vector::new(self.load_factor * c[0], self.load_factor * c[1])).collect()
    }

    /// Support reaction per node (N): the force the supports exert on the body at each fixed
    /// component, `F_int - lambda R` there; zero on free components.
    pub fn reactions(&self) -> Vec<Vector> {
        let f = self.internal_forces();
        let r = self.applied();
        (0..f.len())
            .map(|i| {
                let mut out = Vector::zeros();
                for c in 0..DIM {
                    if self.fixed[2 * i + c] {
                        out[c] = f[i][c] - r[i][c];
                    }
                }
                out
            })
            .collect()
    }

    /// The virial stress of every cell (Pa) in the current configuration, merged bonds shared
    /// by their cells ([`dvib::CellStress`]).
    pub fn cell_stress(&self) -> Vec<Matrix> {
        let ev = self.bonds();
        dvib::CellStress::new(&self.model).compute(|b| {
            let e = ev.eval(b, &self.u, self.states[b]);
            (e.dx, e.l, e.f)
        })
    }

    /// Set the displacements (m) of every node; fixed components are set to zero.
    pub fn set_displacements(&mut self, u: &[Vector]) -> Result<(), StaticError> {
        if u.len() != self.model.nodes.len() {
            return Err(StaticError::Input(format!("{} displacements for {} nodes", u.len(), self.model.nodes.len())));
        }
        for (i, d) in u.iter().enumerate() {
            for c in 0..2 {
                self.u[2 * i + c] = if self.fixed[2 * i + c] { 0.0 } else { d[c] };
            }
        }
        Ok(())
    }

    /// The consistent tangent over the free components at the current displacements and
    /// states (for tests and benchmarks).
    pub fn tangent(&self) -> Result<Tangent, StaticError> {
        let mut f = vec![0.0; self.u.len()];
        let mut values = vec![0.0; self.sys.nonzeros()];
        self.bonds()
            .assemble(&self.sys, &self.u, &self.states, &mut f, &mut values)
            .map_err(|b| self.bond_error(b, 0, 0))?;
        Ok(Tangent {
            n: self.sys.free,
            col_ptr: self.sys.col_ptr.clone(),
            row_idx: self.sys.row_idx.clone(),
            values,
            equation: self.sys.eq.iter().map(|&e| if e == FIXED { None } else { Some(e as usize) }).collect(),
        })
    }

    /// Free dofs and stored nonzeros of the tangent.
    pub fn system_size(&self) -> (usize, usize) {
        (self.sys.free, self.sys.nonzeros())
    }

    /// Linear-algebra times accumulated so far.
    pub fn linear_times(&self) -> LinearTimes {
        self.lin.times
    }
}
