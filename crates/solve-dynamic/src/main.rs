//! solve-dynamic SCENARIO.json model.msh [--initial static.msh | --restart dynamic.msh] -o dynamic.msh
//!     [--format ascii|binary]
//!
//! Explicit dynamics of the bond model (docs/physics.md, section 4): velocity Verlet with the
//! lumped mass, breakage, damping, gravity, supports, pressure loads and contact from the
//! scenario. Writes the frames as MSH time steps (dynamic.msh) and dynamic.json (energies,
//! broken and failed bonds over time, dt and its stable bound, speed). A run that goes
//! unstable stops with a message naming the step and writes the last good state to
//! `<output>.last-good.msh` instead (exit status 1). A complete run also writes
//! dynamic.restart.json, from which `--restart` continues it bit for bit.

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// Run the explicit dynamic stage.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file (its `dynamic` section is required).
    scenario: PathBuf,
    /// The model (classify-bonds).
    model: PathBuf,
    /// Start from this static state (solve-static's static.msh): its displacements and bond
    /// states, after removing the scenario's `excavation` region (cells by centroid, with
    /// their bonds' share and mass).
    #[arg(long, conflicts_with = "restart")]
    initial: Option<PathBuf>,
    /// Continue the run that wrote this dynamic.msh (and the dynamic.restart.json beside it)
    /// from its last frame to this scenario's dynamic.duration, as if it had not stopped. The
    /// scenario may differ from that run's only in dynamic.duration.
    #[arg(long)]
    restart: Option<PathBuf>,
    /// Output: dynamic.msh (dynamic.json is written beside it).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The MSH format of dynamic.msh, mesh and frames (every stage reads both).
    #[arg(long, value_enum, default_value_t)]
    format: stage::MshFormat,
    /// Run a dt above the stable bound anyway (the watchdog still stops a blow-up).
    #[arg(long)]
    allow_unstable: bool,
    /// Worker threads (default: all cores). Results are identical for any count.
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn main() -> ExitCode {
    let a = Args::parse();
    let invocation = solve_dynamic::invocation::Invocation {
        scenario: a.scenario,
        model: a.model,
        initial: a.initial,
        restart: a.restart,
        output: a.output,
        format: a.format.into(),
        allow_unstable: a.allow_unstable,
        threads: a.threads,
        quiet: a.quiet,
    };
    stage::main_with("solve-dynamic", || solve_dynamic::invocation::run(invocation))
}
