//! The whole dynamic stage as one call: the binary's arguments in, the files out (dynamic.msh,
//! dynamic.json, dynamic.restart.json, or the last good state after a blow-up).

use crate::frames::{self, FrameWriter};
use crate::restart;
use crate::{Inputs, Started};
use stage::StageError;
use std::io::IsTerminal;
use std::path::PathBuf;

/// What the stage is asked to do (the binary's arguments; see solve-dynamic's `--help`).
pub struct Invocation {
    pub scenario: PathBuf,
    pub model: PathBuf,
    /// A static state to start from (static.msh).
    pub initial: Option<PathBuf>,
    /// A run to continue (its dynamic.msh, with dynamic.restart.json beside it).
    pub restart: Option<PathBuf>,
    /// dynamic.msh; dynamic.json and the restart file are written beside it.
    pub output: PathBuf,
    pub format: msh::Format,
    /// Run a dt above the stable bound anyway.
    pub allow_unstable: bool,
    pub threads: Option<usize>,
    /// Print nothing but errors.
    pub quiet: bool,
}

/// Runs the stage.
pub fn run(args: Invocation) -> Result<(), StageError> {
    let started = std::time::Instant::now();
    // Large blocks go back to the OS when freed, so that the run's peak is what it holds.
    explicit::return_large_blocks();
    let restart_in = args.restart.as_deref().map(restart::path_beside);
    let mut inputs = vec![args.scenario.as_path(), args.model.as_path()];
    inputs.extend(args.initial.as_deref());
    inputs.extend(args.restart.as_deref());
    inputs.extend(restart_in.as_deref());
    let json_path = stage::beside(&args.output, "json");
    let restart_out = restart::path_beside(&args.output);
    let kept = stage::beside(&args.output, "last-good.msh");
    let kept_json = stage::beside(&args.output, "last-good.json");
    let outputs = [args.output.clone(), json_path.clone(), restart_out.clone(), kept.clone(), kept_json.clone()];
    stage::check_outputs(&inputs, &outputs)?;
    let s = stage::read_scenario(&args.scenario)?;
    let dynamic = s
        .dynamic
        .clone()
        .ok_or_else(|| StageError::input(&args.scenario, "dynamic: this stage needs a `dynamic` section"))?;
    let mut model_print = restart::Fingerprint::start(&args.model);
    let mut mesh = stage::read_msh(&args.model)?;
    let restart_file = restart_in.as_deref().map(restart::read).transpose()?;
    if let (Some(file), Some(path)) = (&restart_file, &args.restart) {
        restart::check_model(file, model_print.wait()?, path, &args.model)?;
    }
    // The model's fields move into `model`: only the mesh's nodes and elements are needed on.
    let model = chain_files::from_msh_taking(&mut mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    setup::check_model(&s, &model).map_err(|e| StageError::input(&args.model, e))?;
    let initial = args.initial.as_deref().map(stage::read_msh).transpose()?;
    let scenario_value =
        serde_json::to_value(&s).map_err(|e| StageError::run(format!("cannot serialise the scenario: {e}")))?;
    let resumed = match (&args.restart, restart_file) {
        (Some(path), Some(file)) => {
            restart::check_continuation(&file, &scenario_value, &dynamic, &args.scenario, path)?;
            Some((stage::read_msh(path)?, file, path.as_path()))
        }
        _ => None,
    };
    let resume = resumed.as_ref().map(|(state, file, path)| crate::Resume { file, state, path });

    let files = Inputs { scenario: &args.scenario, model: &args.model, initial: args.initial.as_deref() };
    let mut prepared = crate::prepare(&s, model, &mesh, initial.as_ref(), resume.as_ref(), &files)?;
    let from_static = prepared.from_static;
    // The state file's mesh is written, and the input meshes freed, before the solver's
    // arrays exist: the stage's peak memory is the solver's, not the solver's and the files'.
    drop(initial);
    let format = args.format;
    // The writer takes the layout (no copy of its tags beside the solver), and builds the
    // frames' stress shares once the mesh is written and freed.
    let layout = std::mem::take(&mut prepared.layout);
    let stress = || crate::frames::StressOfFrames::new(&prepared.model);
    let mut writer = FrameWriter::create(&args.output, mesh, layout, stress, format)?;
    let Started { mut solver, removed, nodes, bonds, named } =
        crate::start(&s, prepared, resume.as_ref(), &files, args.allow_unstable, args.threads)?;
    explicit::release_free_heap();
    // dynamic.json reports the first run's start.
    let (dt, bound) = match &resume {
        Some(r) => (r.file.dt_start, r.file.dt_stable_start),
        None => (solver.dt(), solver.stable_dt().dt()),
    };
    if !args.quiet {
        if setup::laws::uses_fixed_strain(&s) {
            println!(
                "solve-dynamic: note: beta and B fix a breaking strain, so the energy a crack dissipates \
                 scales with the mesh size; tensile_strength and fracture_energy give the same at every size"
            );
        }
        if let Some(r) = &resume {
            println!(
                "solve-dynamic: restarting at {} s (step {}, frame {})",
                r.file.time,
                solver.steps(),
                r.file.frame
            );
        }
        if s.excavation.is_some() && from_static {
            let [c, b, n] = removed;
            println!("solve-dynamic: excavation removed {c} cells, {b} bonds, {n} nodes");
        }
        match bound {
            Some(b) => println!("solve-dynamic: dt = {dt:.4e} s, stable bound {b:.4e} s ({:.2} of it)", dt / b),
            None => println!("solve-dynamic: dt = {dt:.4e} s (no stable bound exists: uncapped exponential bonds)"),
        }
    }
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
    // A restarted run's state file is not needed past this point.
    let continued = resume.as_ref().map(|r| (r.file.frame, r.file.dt_start, r.file.balance));
    drop(resumed);
    let outcome = crate::run(
        &mut solver,
        &mut writer,
        dynamic.duration,
        dynamic.output_interval,
        dynamic.history_interval,
        &named,
        continued.map(|(frame, dt_start, _)| (frame, dt_start)),
        |f, r| {
            bar.set_position((1000.0 * f) as u64);
            if let Some(r) = r {
                bar.set_message(format!("broken {} failed {}", r.broken_intra, r.failed_inter));
            }
        },
    )?;
    bar.finish_and_clear();
    writer.end_of_frames();
    let earlier = continued.map(|(_, _, balance)| balance);
    let mut summary =
        frames::summary(&solver, dt, bound, nodes, bonds, outcome.stepping(), outcome.failure.as_ref(), earlier);
    summary["frame_seconds"] = outcome.frame_seconds.into();
    // From the contact stage's cells (solve-dynamic always has one).
    summary["inverted_cells"] = solver.inverted_cells().into();
    summary["inverted_cells_within_a_piece"] = solver.inverted_cells_within_a_piece().into();
    frames::add_boundary_records(&mut summary, &outcome.boundary_records);
    if !named.is_empty() {
        summary["boundaries"] = crate::boundaries::describe(&named);
    }
    // Reading, setup and writing (the frames on the way included): what the stage costs
    // beyond its steps.
    let stepping = outcome.stepping();
    let outside = |summary: &mut serde_json::Value| {
        summary["seconds_outside_loop"] = (started.elapsed().as_secs_f64() - stepping).max(0.0).into();
    };
    if let Some(e) = outcome.failure {
        writer.finish_as(&kept)?;
        outside(&mut summary);
        stage::write_json_atomic(&kept_json, &summary)?;
        return Err(StageError::run(format!("{e}; frames up to the last good state are in {}", kept.display())));
    }
    // The run is over and its last state kept: the watchdog's copy goes before the restart
    // state is gathered.
    solver.free_last_good();
    // The restart file first: a dynamic.msh in place always has its own beside it.
    let last = frames::frame_times(dynamic.duration, dynamic.output_interval).len() as i64 - 1;
    let file = restart::RestartFile {
        version: restart::VERSION,
        model: model_print.wait()?.to_string(),
        scenario: scenario_value,
        from_static,
        frame: last,
        time: solver.time(),
        dt_start: dt,
        dt_stable_start: bound,
        balance: frames::balance_terms(solver.history(), earlier),
        state: solver.restart_state(),
    };
    restart::write(&restart_out, &file)?;
    writer.finish_as(&args.output)?;
    outside(&mut summary);
    stage::write_json_atomic(&json_path, &summary)?;
    if !args.quiet {
        if solver.dt() < dt {
            println!("solve-dynamic: contact lowered the stable bound: dt went down to {:.4e} s", solver.dt());
        }
        let last = solver.history().last().copied();
        println!(
            "solve-dynamic: {} steps in {:.2} s ({:.3e} bond updates/s); broken intra {}, failed inter {}",
            solver.steps(),
            stepping,
            summary["bond_updates_per_second"].as_f64().unwrap_or(0.0),
            last.map_or(0, |r| r.broken_intra),
            last.map_or(0, |r| r.failed_inter),
        );
    }
    Ok(())
}
