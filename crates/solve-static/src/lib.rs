//! The static stage as a library call (the binary parses arguments, reads, calls [`solve`],
//! writes): the loads of the scenario ramped over its load steps on a model, each level solved
//! by `statics`, with the boundary rules' forces after each step.

pub mod output;

use clap::ValueEnum;
use dvib::{BondLaw, Model};
use scenario::Scenario;
use stage::StageError;
use statics::{StaticError, StaticSolver, StepRecord};

/// The stress component drawn in the picture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Component {
    /// Mean in-plane stress (sigma_xx + sigma_yy) / 2.
    Mean,
    /// sigma_xx.
    Xx,
    /// sigma_yy.
    Yy,
    /// sigma_xy.
    Xy,
}

/// A solved static stage: the solver at load factor 1, the loads, and per load step its
/// record and the boundary rules' forces.
pub struct Solved {
    pub solver: StaticSolver<BondLaw>,
    pub loads: setup::Loads,
    pub options: statics::StaticOptions,
    pub steps: Vec<(StepRecord, Vec<serde_json::Value>)>,
}

/// Solves the scenario's static stage on `model`; `scenario` names the scenario file in input
/// errors (a mechanism, a singular first solve), `model_file` the model.
pub fn solve(
    s: &Scenario,
    model: Model,
    scenario: &std::path::Path,
    model_file: &std::path::Path,
    quiet: bool,
) -> Result<Solved, StageError> {
    let options = setup::static_options(s)
        .ok_or_else(|| StageError::input(scenario, "static: this stage needs a `static` section"))?;
    let loads = setup::loads(s, &model);
    let mut model = model;
    let laws = setup::bond_laws(s, &mut model);
    let mut solver = StaticSolver::new(model, laws, &loads.fixed, loads.load.clone()).map_err(|e| match e {
        StaticError::Mechanism { body, nodes, free, fixed } => StageError::input(
            scenario,
            format!(
                "boundary: a mechanism — body '{}' ({nodes} nodes) is free to {free}: its supports fix {fixed} displacement \
                 components, so the stiffness matrix is singular; add `boundary` rules with `fix` that hold it",
                s.bodies.get(body).map_or("?", |b| b.name.as_str())
            ),
        ),
        other => StageError::input(model_file, other),
    })?;
    let (free, nnz) = solver.system_size();
    let n = options.load_steps;
    if !quiet {
        println!(
            "solve-static: {} nodes, {} bonds, {free} free dofs, {nnz} nonzeros; {n} load steps",
            solver.model().nodes.len(),
            solver.model().bonds.len(),
        );
    }
    let mut steps = Vec::with_capacity(n);
    for k in 1..=n {
        let factor = k as f64 / n as f64;
        let rec = solver.solve_level(k, factor, &options).map_err(|e| match e {
            StaticError::Singular { step: 1, iteration: 1, broken: 0, .. } => StageError::input(scenario, e),
            other => StageError::run(other),
        })?;
        let reactions = output::rule_forces(s, &loads, &solver);
        if !quiet {
            let last = rec.rounds.last().and_then(|r| r.relative_residuals.last()).copied().unwrap_or(0.0);
            println!(
                "solve-static: step {k}/{n} (load factor {factor:.4}): {} Newton iterations in {} round(s), relative \
                 residual {last:.2e}, broken intra {}, failed inter {}",
                rec.newton_iterations,
                rec.rounds.len(),
                rec.broken_intra,
                rec.failed_inter
            );
        }
        steps.push((rec, reactions));
    }
    Ok(Solved { solver, loads, options, steps })
}
