//! solve-static SCENARIO.json model.msh -o static.msh [--format ascii|binary]
//!
//! Implicit statics of the bond model (docs/physics.md, section 4): gravity on the lumped
//! masses and boundary pressures, ramped linearly over `static.load_steps`; Newton-Raphson with
//! the consistent bond tangent and sparse direct solves (faer: Cholesky, LU when the tangent is
//! indefinite); bonds that break after a converged step are counted and the step is solved
//! again until none breaks. Writes static.msh (the final state), static.json (per step:
//! Newton iterations, residuals, breakage, reactions, times) and static-stress.png beside it.

use chain_files::StateLayout;
use clap::Parser;
use solve_static::{Component, output};
use stage::StageError;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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
    /// The MSH format of static.msh (every stage reads both).
    #[arg(long, value_enum, default_value_t)]
    format: stage::MshFormat,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn run(args: Args) -> Result<(), StageError> {
    let started = Instant::now();
    let s = stage::read_scenario(&args.scenario)?;
    let mesh = stage::read_msh(&args.model)?;
    let model = chain_files::from_msh(&mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    setup::check_model(&s, &model).map_err(|e| StageError::input(&args.model, e))?;
    let layout = StateLayout::of_model_file(&mesh);

    let solved = solve_static::solve(&s, model, &args.scenario, &args.model, args.quiet)?;

    let fields = output::Fields::of(&solved.solver);
    let json_path = stage::beside(&args.output, "json");
    let stem = args.output.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_else(|| "static".into());
    let png_path = args.output.with_file_name(format!("{stem}-stress.png"));
    let png = output::picture(&s, &solved.solver, &fields, args.stress_component, args.width, &solved.steps)
        .map_err(|e| StageError::run(format!("picture: {e}")))?;
    output::write_msh(&args.output, &mesh, &layout, &fields, solved.options.load_steps, args.format.into())?;
    let summary = output::summary(&s, &solved, started.elapsed().as_secs_f64());
    stage::write_json_atomic(&json_path, &summary)?;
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
