//! solve-dynamic SCENARIO.json model.msh -o dynamic.msh
//!
//! Explicit dynamics of the bond model (PHYSICS.md section 4): velocity Verlet with the lumped
//! mass, breakage, damping, gravity, supports and pressure loads from the scenario. Writes the
//! frames as MSH time steps (dynamic.msh) and dynamic.json (energies, broken and failed bonds
//! over time, dt and its stable bound, speed). A run that goes unstable stops with a message
//! naming the step and writes the last good state to `<output>.last-good.msh` instead.

mod excavation;
mod frames;
mod scene;

use clap::Parser;
use scenario::TimeStep;
use solve::{ExplicitSolver, SolveError};
use stage::StageError;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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
    #[arg(long)]
    initial: Option<PathBuf>,
    /// Output: dynamic.msh (dynamic.json is written beside it).
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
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

fn run(args: Args) -> Result<(), StageError> {
    let mut inputs: Vec<&std::path::Path> = vec![&args.scenario, &args.model];
    if let Some(p) = &args.initial {
        inputs.push(p);
    }
    stage::check_outputs(
        &inputs,
        &[
            args.output.clone(),
            stage::beside(&args.output, "json"),
            stage::beside(&args.output, "last-good.msh"),
            stage::beside(&args.output, "last-good.json"),
        ],
    )?;
    let s = stage::read_scenario(&args.scenario)?;
    let dynamic = s
        .dynamic
        .clone()
        .ok_or_else(|| StageError::input(&args.scenario, "dynamic: this stage needs a `dynamic` section"))?;
    let text = stage::read_text(&args.model)?;
    let mesh = msh::read(&text).map_err(|e| StageError::input(&args.model, e))?;
    drop(text);
    let model = model_io::from_msh(&mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    loads::check_materials(&s, &model).map_err(|e| StageError::input(&args.model, e))?;
    let bond_tags = frames::bond_tags(&mesh);
    let (model, bond_tags, initial) = match &args.initial {
        None => (model, bond_tags, None),
        Some(path) => {
            let text = stage::read_text(path)?;
            let state = msh::read(&text).map_err(|e| StageError::input(path, e))?;
            let init = excavation::from_static(&s, model, bond_tags, &state).map_err(|e| StageError::input(path, e))?;
            if !args.quiet && s.excavation.is_some() {
                let [c, b, n] = init.removed;
                println!("solve-dynamic: excavation removed {c} cells, {b} bonds, {n} nodes");
            }
            (init.model, init.bond_tags, Some((init.displacement, init.state)))
        }
    };
    let layout = frames::FileLayout::new(&model, bond_tags);

    let mut options = scene::options(&s, &model);
    if let Some((displacement, state)) = initial {
        options.initial_displacement = displacement;
        options.initial_state = state;
    }
    options.dt = match dynamic.dt {
        TimeStep::Auto => solve::TimeStep::Auto { fraction: 0.9 },
        TimeStep::Fixed(dt) => solve::TimeStep::Fixed(dt),
    };
    options.allow_unstable_dt = args.allow_unstable;
    options.threads = args.threads;
    let params = scene::contact(&s, &model).map_err(|e| StageError::input(&args.model, e))?;
    if args.initial.is_none() {
        scene::check_start_gaps(&s, params.distance)
            .map_err(|e| StageError::input(&args.scenario, format!("bodies: {e}")))?;
    }
    options.contact = Some(params);
    let (nodes, bonds) = (model.nodes.len(), model.bonds.len());
    let mut solver = ExplicitSolver::new(model, scene::laws(&s), options).map_err(|e| match e {
        SolveError::DtAboveBound { .. } | SolveError::NoStableBound { .. } => {
            StageError::input(&args.scenario, format!("dynamic.dt: {e}"))
        }
        other => StageError::input(&args.model, other),
    })?;
    let dt = solver.dt();
    let bound = solver.stable_dt().dt();
    if !args.quiet {
        match bound {
            Some(b) => println!("solve-dynamic: dt = {dt:.4e} s, stable bound {b:.4e} s ({:.2} of it)", dt / b),
            None => println!("solve-dynamic: dt = {dt:.4e} s (no stable bound exists: uncapped exponential bonds)"),
        }
    }

    let frame_times = frames::frame_times(dynamic.duration, dynamic.output_interval);
    // Progress in thousandths of the duration: dt may shrink when contact stiffens the bound.
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(1000)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {percent}% of the duration, {elapsed} (eta {eta}) {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );

    let mut writer = frames::FrameWriter::create(&args.output, &mesh, &layout)?;
    let started = Instant::now();
    let mut failure = None;
    'frames: for (k, &target) in frame_times.iter().enumerate() {
        // Steps until the frame's time (within half a step); dt may change on the way.
        loop {
            let remaining = target - solver.time();
            if remaining <= 0.5 * solver.dt() {
                break;
            }
            let n = ((remaining / solver.dt()).round() as u64).clamp(1, 1000);
            if let Err(e) = solver.run(n) {
                failure = Some(e);
                break 'frames;
            }
            bar.set_position((1000.0 * solver.time() / dynamic.duration) as u64);
        }
        match solver.record() {
            Ok(r) => bar.set_message(format!("broken {} failed {}", r.broken_intra, r.failed_inter)),
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
        writer.frame(&layout, &solver, k as i64)?;
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let summary = frames::summary(&solver, dt, bound, nodes, bonds, wall, failure.as_ref());
    let dt_end = solver.dt();
    let json = |path: &std::path::Path| -> Result<(), StageError> {
        let mut text = serde_json::to_string_pretty(&summary).map_err(StageError::run)?;
        text.push('\n');
        stage::write_bytes_atomic(path, text.as_bytes())
    };
    if let Some(e) = failure {
        solver.restore_last_good();
        writer.frame(&layout, &solver, frame_times.len() as i64)?;
        let kept = stage::beside(&args.output, "last-good.msh");
        writer.finish_as(&kept)?;
        json(&stage::beside(&args.output, "last-good.json"))?;
        return Err(StageError::run(format!("{e}; frames up to the last good state are in {}", kept.display())));
    }
    writer.finish_as(&args.output)?;
    json(&stage::beside(&args.output, "json"))?;
    if !args.quiet {
        if dt_end < dt {
            println!("solve-dynamic: contact lowered the stable bound: dt went down to {dt_end:.4e} s");
        }
        let last = solver.history().last().copied();
        println!(
            "solve-dynamic: {} steps in {wall:.2} s ({:.3e} bond updates/s); broken intra {}, failed inter {}",
            solver.steps(),
            summary["bond_updates_per_second"].as_f64().unwrap_or(0.0),
            last.map_or(0, |r| r.broken_intra),
            last.map_or(0, |r| r.failed_inter),
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("solve-dynamic", || run(args))
}
