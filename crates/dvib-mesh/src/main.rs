//! dvib-mesh SCENARIO.json -o mesh.msh
//!
//! Writes the gmsh script of the scene beside the output (mesh.geo), runs gmsh on it, and
//! writes mesh.msh (MSH 4.1): every body's triangles in a physical group named as the body,
//! and those of each zone also in `body/zone`. A body's `mesh_size` is a number or a size
//! field (README, "Mesh size fields"); geometry::geo writes either into the script.

use clap::Parser;
use stage::StageError;
use std::path::PathBuf;
use std::process::{Command, ExitCode};

/// Mesh every body of the scenario with gmsh.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file.
    scenario: PathBuf,
    /// Output: mesh.msh (the .geo given to gmsh is written beside it).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
    /// The gmsh executable.
    #[arg(long, default_value = "gmsh")]
    gmsh: PathBuf,
}

fn run(args: Args) -> Result<(), StageError> {
    stage::check_outputs(&[&args.scenario], &[args.output.clone(), stage::beside(&args.output, "geo")])?;
    let s = stage::read_scenario(&args.scenario)?;
    let geo = stage::beside(&args.output, "geo");
    stage::write_bytes_atomic(&geo, geometry::geo::script(&s).as_bytes())?;
    let raw_path = stage::temporary_beside(&args.output).with_extension("gmsh.msh");
    let started = std::time::Instant::now();
    let result = Command::new(&args.gmsh)
        .arg("-2")
        .arg(&geo)
        .args(["-format", "msh41", "-v", "2", "-o"])
        .arg(&raw_path)
        .output();
    let raw = (|| {
        let out = result
            .map_err(|e| StageError::run(format!("cannot run {} ({e}); run `make deps`", args.gmsh.display())))?;
        if !out.status.success() {
            let text = String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout);
            let first = text.lines().find(|l| l.contains("Error")).unwrap_or(text.trim());
            return Err(StageError::run(format!("gmsh failed on {}: {first}", geo.display())));
        }
        let text = stage::read_text(&raw_path)?;
        msh::read(&text).map_err(|e| StageError::run(format!("cannot read gmsh's mesh: {e}")))
    })();
    let _ = std::fs::remove_file(&raw_path);
    let raw = raw?;
    let mesh = geometry::mesh::from_gmsh(&s, &raw).map_err(|e| StageError::input(&args.scenario, e))?;
    stage::write_atomic(&args.output, |w| msh::write(&mesh, w))?;
    if !args.quiet {
        println!(
            "dvib-mesh: {} nodes, {} cells in {:.2} s ({})",
            mesh.nodes.len(),
            mesh.elements.len(),
            started.elapsed().as_secs_f64(),
            args.output.display()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("dvib-mesh", || run(args))
}
