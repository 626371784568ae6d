//! fragment-report SCENARIO.json model.msh dynamic.msh blocks.json -o report.json
//!
//! The fragments of one frame of a dynamic run (docs/physics.md, section 6): connected components of
//! the nodes over the bonds that are neither broken nor failed. Writes
//! - `report.json` (the `-o` path): `fragments` {`count`, `mass` (kg), `list` (by id:
//!   fragments are numbered by their lowest node, so fragment 0 holds node 0): per fragment
//!   `mass` (kg), `size` (m, equivalent diameter), `centroid` (m), `velocity` (m/s), `blocks`,
//!   `role` (counted, host, unblocked or loose); and `id`, `nodes`, `area` (m^2)}, `blocks`
//!   {`count`, `smashed`, `smashed_ids`, `split_by_mesh`, `split_by_mesh_ids`: split with no
//!   intra bond broken, not smashed}, `broken_bonds` {`intra`, `inter`}, `excluded` {`host`,
//!   `unblocked`, `loose`: each {`count`, `mass`}}, `distribution` {`count`, `mass` of the
//!   counted fragments, `x50` (m), `rosin_rammler` {`xc` (m), `n`}}, and `scenario`, `frame`,
//!   `time` (s), `smash_fraction`, `include_unblocked`; after an excavation, `opening`: what lies
//!   inside the hole the removed cells left (nodes, mass, by material, the fill fraction, the
//!   detached part) and how far its rim converged, positions measured from the first frame;
//! - beside it, in the same directory: `fragments.csv` (a row per fragment),
//!   `distribution.csv` (size, cumulative mass passing, the fitted law), `fragments.png` (the
//!   deformed model at a few frames, cells coloured by fragment) and `distribution.png` (the
//!   passing curve, the Rosin-Rammler fit, x50); after an excavation `opening.png` (the opening
//!   and a margin around it at the first and the reported frame, the nodes inside dotted).
//!
//! The distribution counts the fragments broken off (`fragments::census`): not the host of a
//! body (held by the supports, or without them more than half its mass), not the bodies
//! without Voronoi blocks (unless `--include-unblocked`), not the loose pieces that hold no
//! whole cell; `excluded` says how many and how much, so that `distribution.mass` and the
//! `excluded` masses add up to `fragments.mass`. Fragment sizes use the reference area of their
//! cells, a cut cell shared by node count like its lumped mass; the fit is a mass-weighted
//! least-squares fit of the passing curve (see `fragments::fragmentation` and
//! `fragments::distribution`). A fit needs two distinct counted sizes: with fewer, `xc` and `n`
//! are null (and x50 with none). Every output is written atomically; bad input (a missing
//! field, a frame that is not in the file, a state of another model) gives one line naming the
//! file, exit status 2 and no output.

use clap::Parser;
use fragment_report::{AnalysisError, FIELDS, Options, output};
use stage::StageError;
use std::path::PathBuf;
use std::process::ExitCode;

/// Fragments, smashed blocks and the size distribution of one frame of a dynamic run.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file.
    scenario: PathBuf,
    /// The model (classify-bonds).
    model: PathBuf,
    /// The frames (solve-dynamic).
    dynamic: PathBuf,
    /// The blocks (voronoi-gen).
    blocks: PathBuf,
    /// Output: report.json; fragments.csv, distribution.csv, fragments.png,
    /// distribution.png and, after an excavation, opening.png are written beside it.
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The frame to report (its integer tag in dynamic.msh). Default: the last frame.
    #[arg(long)]
    frame: Option<i64>,
    /// A block is smashed when its largest piece holds at most 1 - F of its mass, i.e. the
    /// other pieces together hold at least F (0 < F <= 0.5).
    #[arg(long, default_value_t = 0.05, value_parser = smash_fraction)]
    smash_fraction: f64,
    /// Count the bodies without Voronoi blocks (a flyer) in the size distribution like the
    /// others; by default they are left out.
    #[arg(long)]
    include_unblocked: bool,
    /// The frames of the picture strip, e.g. `0,3,6,9`. Default: 4 evenly spaced frames from
    /// the first to the reported one.
    #[arg(long, value_delimiter = ',')]
    frames: Option<Vec<i64>>,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn smash_fraction(s: &str) -> Result<f64, String> {
    let f: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if f > 0.0 && f <= 0.5 { Ok(f) } else { Err(format!("{f} is not in (0, 0.5]")) }
}

fn run(args: Args) -> Result<(), StageError> {
    let s = stage::read_scenario(&args.scenario)?;
    let model_mesh = stage::read_msh(&args.model)?;
    let blocks = geometry::blocks::parse(&stage::read_text(&args.blocks)?, &s)
        .map_err(|e| StageError::input(&args.blocks, e))?;
    let block_count: usize = blocks.bodies.iter().map(|b| b.blocks.len()).sum();
    let dyn_err = |m: String| StageError::input(&args.dynamic, m);
    let only = msh::ReadOptions { data: msh::DataFilter::Only(&FIELDS) };
    let state_mesh = stage::read_msh_with(&args.dynamic, &only)?;
    let model = chain_files::from_msh(&model_mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    setup::check_model(&s, &model).map_err(|e| StageError::input(&args.model, e))?;
    // After an excavation the state holds a part of the model: report on that part.
    let fragment_report::StateModel { model, layout, opening } =
        fragment_report::state_model(&s, model, &model_mesh, &state_mesh)
            .map_err(|e| StageError::input(&args.model, e))?;
    let reader = chain_files::StateReader::new(&layout, &model_mesh, &state_mesh).map_err(dyn_err)?;
    let available: Vec<i64> = reader.frames().map_err(dyn_err)?.iter().map(|f| f.0).collect();
    let (report_frame, strip) =
        fragment_report::pick_frames(&available, args.frame, args.frames.as_deref()).map_err(dyn_err)?;

    let frame = reader.frame(report_frame).map_err(dyn_err)?;
    // The opening is measured from the run's first frame: the moment of the excavation.
    let origin = opening.as_ref().map(|_| reader.frame(available[0])).transpose().map_err(dyn_err)?;
    let options = Options { smash_fraction: args.smash_fraction, include_unblocked: args.include_unblocked };
    let with_opening = opening.as_ref().zip(origin.as_ref());
    let a = fragment_report::analyse(&s, &model, &frame, block_count, options, with_opening).map_err(|e| match e {
        AnalysisError::Model(e) => StageError::input(&args.model, e),
        AnalysisError::Blocks(e) => StageError::input(&args.blocks, e),
    })?;
    let frames: Vec<_> = strip.iter().map(|&k| reader.frame(k)).collect::<Result<_, _>>().map_err(dyn_err)?;
    let pictures = fragment_report::pictures(&s, &model, &a, &frames, block_count, with_opening, &frame)
        .map_err(StageError::run)?;

    // Everything is computed: write, the report last (make's target).
    let beside = |name: &str| args.output.with_file_name(name);
    stage::write_bytes_atomic(&beside("fragments.csv"), output::fragments_csv(&a).as_bytes())?;
    stage::write_bytes_atomic(&beside("distribution.csv"), output::distribution_csv(&a).as_bytes())?;
    stage::write_bytes_atomic(&beside("fragments.png"), &pictures.strip)?;
    stage::write_bytes_atomic(&beside("distribution.png"), &pictures.distribution)?;
    if let Some(png) = &pictures.opening {
        stage::write_bytes_atomic(&beside("opening.png"), png)?;
    }
    let names: Vec<&str> = s.materials.keys().map(String::as_str).collect();
    stage::write_json_atomic(&args.output, &output::report_json(&a, block_count, &model, &names))?;
    if !args.quiet {
        for line in fragment_report::summary(&a, block_count) {
            println!("{line}");
        }
        println!("fragment-report: {}", args.output.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("fragment-report", || run(args))
}
