//! solve-static SCENARIO.json model.msh -o static.msh
//!
//! Implicit statics of the bond model (PHYSICS.md section 4): gravity on the lumped masses and
//! boundary pressures, ramped linearly over `static.load_steps`; Newton-Raphson with the
//! consistent bond tangent and sparse direct solves (faer: Cholesky, LU when the tangent is
//! indefinite); bonds that break after a converged step are counted and the step is solved
//! again until none breaks. Writes static.msh (the final state), static.json (per step:
//! Newton iterations, residuals, breakage, reactions, times) and static-stress.png beside it.

mod output;

use clap::{Parser, ValueEnum};
use stage::StageError;
use statics::{StaticError, StaticOptions, StaticSolver};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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

/// Run the implicit static stage. Poisson's ratio is fixed by the bond model: 1/3 in plane
/// stress, 1/4 in plane strain (only E is calibrated).
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file (its `static` section is required).
    scenario: PathBuf,
    /// The model (classify-bonds).
    model: PathBuf,
    /// Output: static.msh (static.json and <name>-stress.png are written beside it).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The stress component of the picture.
    #[arg(long, value_enum, default_value_t = Component::Mean)]
    stress_component: Component,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 1400)]
    width: u32,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn run(args: Args) -> Result<(), StageError> {
    let started = Instant::now();
    let s = stage::read_scenario(&args.scenario)?;
    let st = s
        .statics
        .clone()
        .ok_or_else(|| StageError::input(&args.scenario, "static: this stage needs a `static` section"))?;
    let text = stage::read_text(&args.model)?;
    let mesh = msh::read(&text).map_err(|e| StageError::input(&args.model, e))?;
    drop(text);
    let model = model_io::from_msh(&mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    loads::check_materials(&s, &model).map_err(|e| StageError::input(&args.model, e))?;
    if let Some(b) = model.body.iter().find(|&&b| b >= s.bodies.len()) {
        return Err(StageError::input(
            &args.model,
            format!("body index {b} is past the scenario's {} bodies", s.bodies.len()),
        ));
    }
    let layout = output::Layout::new(&mesh, &model).map_err(|e| StageError::input(&args.model, e))?;
    let loads = loads::loads(&s, &model);
    let fixed: Vec<statics::FixedDof> =
        loads.fixed.iter().map(|d| statics::FixedDof { node: d.node, component: d.component }).collect();
    let options = StaticOptions {
        load_steps: st.load_steps,
        tolerance: st.tolerance,
        max_iterations: st.max_iterations,
        line_search: Default::default(),
    };
    let mut solver = StaticSolver::new(model, loads::laws(&s), &fixed, loads.load.clone()).map_err(|e| match e {
        StaticError::Mechanism { body, nodes, free, fixed } => StageError::input(
            &args.scenario,
            format!(
                "boundary: a mechanism — body '{}' ({nodes} nodes) is free to {free}: its supports fix {fixed} displacement \
                 components, so the stiffness matrix is singular; add `boundary` rules with `fix` that hold it",
                s.bodies.get(body).map_or("?", |b| b.name.as_str())
            ),
        ),
        other => StageError::input(&args.model, other),
    })?;
    let (free, nnz) = solver.system_size();
    if !args.quiet {
        println!(
            "solve-static: {} nodes, {} bonds, {free} free dofs, {nnz} nonzeros; {} load steps",
            solver.model().nodes.len(),
            solver.model().bonds.len(),
            st.load_steps
        );
    }
    let mut steps = Vec::with_capacity(st.load_steps);
    for k in 1..=st.load_steps {
        let factor = k as f64 / st.load_steps as f64;
        let rec = solver.solve_level(k, factor, &options).map_err(|e| match e {
            StaticError::Singular { step: 1, iteration: 1, broken: 0, .. } => StageError::input(&args.scenario, e),
            other => StageError::run(other),
        })?;
        let reactions = output::rule_forces(&s, &loads, &solver);
        if !args.quiet {
            let last = rec.rounds.last().and_then(|r| r.relative_residuals.last()).copied().unwrap_or(0.0);
            println!(
                "solve-static: step {k}/{} (load factor {factor:.4}): {} Newton iterations in {} round(s), relative residual {last:.2e}, broken intra {}, failed inter {}",
                st.load_steps,
                rec.newton_iterations,
                rec.rounds.len(),
                rec.broken_intra,
                rec.failed_inter
            );
        }
        steps.push((rec, reactions));
    }
    let fields = output::Fields::of(&solver);
    let json_path = stage::beside(&args.output, "json");
    let stem = args.output.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_else(|| "static".into());
    let png_path = args.output.with_file_name(format!("{stem}-stress.png"));
    let png = output::picture(&s, &solver, &fields, args.stress_component, args.width, &steps)
        .map_err(|e| StageError::run(format!("picture: {e}")))?;
    output::write_msh(&args.output, &mesh, &layout, &fields, st.load_steps)?;
    let summary = output::summary(&s, &solver, &loads, &options, &steps, started.elapsed().as_secs_f64());
    let mut text = serde_json::to_string_pretty(&summary).map_err(StageError::run)?;
    text.push('\n');
    stage::write_bytes_atomic(&json_path, text.as_bytes())?;
    stage::write_bytes_atomic(&png_path, &png)?;
    if !args.quiet {
        let t = &summary["totals"];
        println!(
            "solve-static: {} Newton iterations, broken intra {}, failed inter {}, load balance {:.1e}; {:.2} s; wrote {}, {}, {}",
            t["newton_iterations"],
            t["broken_intra"],
            t["failed_inter"],
            t["balance"].as_f64().unwrap_or(f64::NAN),
            started.elapsed().as_secs_f64(),
            args.output.display(),
            json_path.display(),
            png_path.display()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("solve-static", || run(args))
}
