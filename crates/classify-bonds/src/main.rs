//! classify-bonds SCENARIO.json mesh.msh blocks.json -o model.msh [--format ascii|binary]
//!
//! Assigns every mesh node to its Voronoi block (exact point location over blocks.json),
//! makes every node pair of every cell a bond, intra- or inter-block (docs/physics.md, section 2),
//! calibrates it (k = lambda E V_c / (N_c l0^2)), lumps the masses, merges identical bonds, and
//! writes model.msh and the summary model.json.
//!
//! Pair-bond models fix Poisson's ratio: 1/3 in plane stress, 1/4 in plane strain and 3D,
//! whatever the material; only E is an input.

use clap::Parser;
use stage::StageError;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

mod model_file;

/// Build the calibrated bond model. Note: pair-bond (DVIB) models fix Poisson's ratio at 1/3
/// (plane stress) or 1/4 (plane strain, 3D).
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file.
    scenario: PathBuf,
    /// The background mesh (dvib-mesh).
    mesh: PathBuf,
    /// The blocks (voronoi-gen, or hand-edited).
    blocks: PathBuf,
    /// Output: model.msh (model.json is written beside it).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The MSH format of model.msh (every stage reads both).
    #[arg(long, value_enum, default_value_t)]
    format: stage::MshFormat,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn run(args: Args) -> Result<(), StageError> {
    let started = Instant::now();
    stage::check_outputs(
        &[&args.scenario, &args.mesh, &args.blocks],
        &[args.output.clone(), stage::beside(&args.output, "json")],
    )?;
    let s = stage::read_scenario(&args.scenario)?;
    let mesh = stage::read_msh(&args.mesh)?;
    let blocks = geometry::blocks::parse(&stage::read_text(&args.blocks)?, &s)
        .map_err(|e| StageError::input(&args.blocks, e))?;
    let read = started.elapsed();

    let scene = geometry::mesh::cells(&s, &mesh).map_err(|e| StageError::input(&args.mesh, e))?;
    let (model, summary) = model_file::build(&s, &scene, &blocks)
        .map_err(|(file, e)| StageError::input(if file == 0 { &args.mesh } else { &args.blocks }, e))?;
    let built = started.elapsed();

    let out = chain_files::to_msh(&mesh, &model);
    stage::write_atomic(&args.output, |w| msh::write_with(&out, w, args.format.into()))?;
    let json = model_file::summary_json(&s, &model, &summary, &blocks);
    let mut text = serde_json::to_string_pretty(&json).map_err(StageError::run)?;
    text.push('\n');
    stage::write_bytes_atomic(&stage::beside(&args.output, "json"), text.as_bytes())?;
    if !args.quiet {
        let inter = model.bonds.iter().filter(|b| b.kind == dvib::BondKind::Inter).count();
        println!(
            "classify-bonds: {} nodes, {} cells, {} bonds ({} intra, {inter} inter, {} merged) in {:.2} s (read {:.2} s, build {:.2} s)",
            model.nodes.len(),
            model.cells.len(),
            model.bonds.len(),
            model.bonds.len() - inter,
            summary.merged,
            started.elapsed().as_secs_f64(),
            read.as_secs_f64(),
            (built - read).as_secs_f64(),
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("classify-bonds", || run(args))
}
