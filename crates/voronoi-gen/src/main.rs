//! voronoi-gen SCENARIO.json -o blocks.json
//!
//! Draws (or reads) each body's block seeds, optionally Lloyd-relaxes them, and writes the
//! Voronoi cells clipped exactly to the body outline (CGAL) as blocks.json.

use clap::Parser;
use stage::StageError;
use std::path::PathBuf;
use std::process::ExitCode;

/// Write the Voronoi blocks of every body with `blocks` in the scenario.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file.
    scenario: PathBuf,
    /// Output: blocks.json.
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn run(args: Args) -> Result<(), StageError> {
    stage::check_outputs(&[&args.scenario], std::slice::from_ref(&args.output))?;
    let s = stage::read_scenario(&args.scenario)?;
    let set = geometry::blocks::generate(&s).map_err(|e| StageError::input(&args.scenario, e))?;
    let mut text = serde_json::to_string_pretty(&set).map_err(StageError::run)?;
    text.push('\n');
    stage::write_bytes_atomic(&args.output, text.as_bytes())?;
    if !args.quiet {
        for b in set.bodies.iter().filter(|b| !b.blocks.is_empty()) {
            let pieces = if b.outline_pieces > 0 {
                format!(" ({} extra pieces where the outline cuts a cell in two or more)", b.outline_pieces)
            } else {
                String::new()
            };
            println!("voronoi-gen: body '{}': {} seeds, {} blocks{pieces}", b.name, b.seeds, b.blocks.len());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("voronoi-gen", || run(args))
}
