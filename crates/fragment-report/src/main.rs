//! fragment-report SCENARIO.json model.msh dynamic.msh blocks.json -o report.json
//!
//! The fragments of one frame of a dynamic run (PHYSICS.md section 6): connected components of
//! the nodes over the bonds that are neither broken nor failed. Writes
//! - `report.json` (the `-o` path): `fragments` {`count`, `list` (by id: fragments are
//!   numbered by their lowest node, so fragment 0 holds node 0): per fragment `mass` (kg),
//!   `size` (m, equivalent diameter), `centroid` (m), `velocity` (m/s), `blocks`; and `id`,
//!   `nodes`, `area` (m^2)}, `blocks` {`count`, `smashed`, `smashed_ids`, `split_by_mesh`, `split_by_mesh_ids`: split with no intra bond broken, not smashed}, `broken_bonds`
//!   {`intra`, `inter`}, `distribution` {`x50` (m), `rosin_rammler` {`xc` (m), `n`}}, and
//!   `scenario`, `frame`, `time` (s), `smash_fraction`;
//! - beside it, in the same directory: `fragments.csv` (a row per fragment),
//!   `distribution.csv` (size, cumulative mass passing, the fitted law), `fragments.png` (the
//!   deformed model at a few frames, cells coloured by fragment) and `distribution.png` (the
//!   passing curve, the Rosin-Rammler fit, x50).
//!
//! Fragment sizes use the reference area of their cells, a cut cell shared by node count like
//! its lumped mass; the fit is a mass-weighted least-squares fit of the passing curve (see
//! `fragments::fragmentation` and `fragments::distribution`). A fit needs two distinct fragment sizes:
//! with one fragment, `xc` and `n` are null. Every output is written atomically; bad input
//! (a missing field, a frame that is not in the file, a state of another model) gives one line
//! naming the file, exit status 2 and no output.

mod frames;
mod output;

use clap::Parser;
use fragments::distribution::{self, PassingCurve, RosinRammler};
use fragments::{BlockSplit, BrokenBonds, Fragmentation};
use pictures::figures;
use pictures::picture;
use stage::StageError;
use std::path::{Path, PathBuf};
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
    /// Output: report.json; fragments.csv, distribution.csv, fragments.png and
    /// distribution.png are written beside it.
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// The frame to report (its integer tag in dynamic.msh). Default: the last frame.
    #[arg(long)]
    frame: Option<i64>,
    /// A block is smashed when two or more fragments each hold at least this fraction of
    /// its mass (0 < F <= 0.5).
    #[arg(long, default_value_t = 0.05, value_parser = smash_fraction)]
    smash_fraction: f64,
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

/// Everything computed for the reported frame.
pub struct Analysis {
    pub scenario: String,
    pub frame: i64,
    pub time: f64,
    pub smash_fraction: f64,
    pub fragmentation: Fragmentation,
    pub blocks: Vec<BlockSplit>,
    /// Blocks split with no intra-block bond broken (not smashed: the mesh does not resolve
    /// them; `fragments::unflag_mesh_splits`).
    pub split_by_mesh: Vec<usize>,
    pub broken: BrokenBonds,
    pub curve: PassingCurve,
    pub x50: Option<f64>,
    pub fit: Option<RosinRammler>,
}

fn read_blocks(path: &Path, s: &scenario::Scenario) -> Result<geometry::BlockSet, StageError> {
    let text = stage::read_text(path)?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    let blocks: geometry::BlockSet = serde_path_to_error::deserialize(de)
        .map_err(|e| StageError::input(path, format!("{}: {}", e.path(), e.inner())))?;
    geometry::blocks::check(s, &blocks).map_err(|e| StageError::input(path, e))?;
    Ok(blocks)
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// A time for a caption: 0, or four significant digits with an exponent.
fn seconds(t: f64) -> String {
    if t == 0.0 { "0".into() } else { format!("{t:.3e}") }
}

fn run(args: Args) -> Result<(), StageError> {
    let s = stage::read_scenario(&args.scenario)?;
    let text = stage::read_text(&args.model)?;
    let model_mesh = msh::read(&text).map_err(|e| StageError::input(&args.model, e))?;
    drop(text);
    let blocks = read_blocks(&args.blocks, &s)?;
    let block_count: usize = blocks.bodies.iter().map(|b| b.blocks.len()).sum();

    let dyn_err = |m: String| StageError::input(&args.dynamic, m);
    let text = frames::drop_fields(stage::read_text(&args.dynamic)?, &frames::FIELDS);
    let state_mesh = msh::read(&text).map_err(|e| StageError::input(&args.dynamic, e))?;
    drop(text);
    // After an excavation the state holds a part of the model: report on that part.
    let (model_mesh, excavated) = frames::restrict_to_state(model_mesh, &state_mesh);
    let mut model = chain_files::from_msh(&model_mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    if excavated {
        frames::lump_masses(&mut model, &s);
    }
    let layout = frames::Layout::new(&model_mesh);
    layout.check_mesh(&model_mesh, &state_mesh).map_err(dyn_err)?;
    let available = frames::frame_list(&state_mesh).map_err(dyn_err)?;
    let range = || {
        let list: Vec<String> = available.iter().map(|f| f.0.to_string()).collect();
        if list.len() > 8 {
            format!("{} .. {} ({} frames)", list[0], list[list.len() - 1], list.len())
        } else {
            list.join(", ")
        }
    };
    let check_frame = |k: i64| -> Result<i64, StageError> {
        if available.iter().any(|f| f.0 == k) {
            Ok(k)
        } else {
            Err(dyn_err(format!("frame {k} is out of range: the file holds frames {}", range())))
        }
    };
    let report_frame = check_frame(args.frame.unwrap_or(available[available.len() - 1].0))?;
    let strip: Vec<i64> = match &args.frames {
        Some(list) if list.is_empty() => return Err(dyn_err("--frames: no frame given".into())),
        Some(list) => list.iter().map(|&k| check_frame(k)).collect::<Result<_, _>>()?,
        None => {
            let upto: Vec<i64> = available.iter().map(|f| f.0).filter(|&k| k <= report_frame).collect();
            let mut pick: Vec<i64> =
                (0..4).map(|j| upto[((j * (upto.len() - 1)) as f64 / 3.0).round() as usize]).collect();
            pick.dedup();
            pick
        }
    };

    // The reported frame.
    let frame = layout.frame(&state_mesh, report_frame).map_err(dyn_err)?;
    let bad_model = |e: fragments::FragmentError| StageError::input(&args.model, e);
    let fragmentation =
        fragments::fragmentation(&model, &frame.state, &frame.displacement, &frame.velocity).map_err(bad_model)?;
    let mut splits = fragments::block_splits(&model, &fragmentation, block_count, args.smash_fraction)
        .map_err(|e| StageError::input(&args.blocks, e))?;
    let split_by_mesh = fragments::unflag_mesh_splits(&model, &frame.state, &mut splits).map_err(bad_model)?;
    let broken = fragments::broken_bonds(&model, &frame.state).map_err(bad_model)?;
    let pieces: Vec<(f64, f64)> = fragmentation.fragments.iter().map(|f| (f.size, f.mass)).collect();
    let curve = distribution::passing_curve(&pieces);
    let analysis = Analysis {
        scenario: s.name.clone(),
        frame: report_frame,
        time: frame.time,
        smash_fraction: args.smash_fraction,
        x50: curve.x50(),
        fit: distribution::fit_rosin_rammler(&curve),
        curve,
        fragmentation,
        blocks: splits,
        split_by_mesh,
        broken,
    };

    // The picture strip: each fragment in the colour of the reported frame's fragment that
    // holds its lowest node, so a fragment keeps its colour across frames where it can.
    let final_label = &analysis.fragmentation.label;
    let mut panels = Vec::new();
    for &k in &strip {
        let f = if k == report_frame { None } else { Some(layout.frame(&state_mesh, k).map_err(dyn_err)?) };
        let f = f.as_ref().unwrap_or(&frame);
        let (label, count) = fragments::label_nodes(&model, &f.state).map_err(bad_model)?;
        let mut lowest = vec![usize::MAX; count];
        for (i, &l) in label.iter().enumerate() {
            lowest[l] = lowest[l].min(i);
        }
        let mut split_k = fragments::block_splits(
            &model,
            &Fragmentation { label: label.clone(), fragments: Vec::new() },
            block_count,
            args.smash_fraction,
        )
        .map_err(|e| StageError::input(&args.blocks, e))?;
        fragments::unflag_mesh_splits(&model, &f.state, &mut split_k).map_err(bad_model)?;
        let colour = |l: usize| picture::palette(final_label[lowest[l]]);
        let mut scene = figures::fragment_scene(&model, &f.displacement, &label, &colour);
        let smashed = split_k.iter().filter(|b| b.smashed).count();
        scene.caption = vec![
            format!("t = {} s (frame {})", seconds(f.time), f.index),
            format!("{count} fragment{}, {smashed} block{} smashed", plural(count), plural(smashed)),
        ];
        panels.push(scene);
    }
    let strip_png = figures::render_strip(&panels).map_err(StageError::run)?;
    let title = format!(
        "{}: {} fragment{} at t = {} s (frame {})",
        s.name,
        analysis.fragmentation.fragments.len(),
        plural(analysis.fragmentation.fragments.len()),
        seconds(analysis.time),
        analysis.frame
    );
    let dist_png = figures::render_distribution(&analysis.curve, analysis.fit.as_ref(), analysis.x50, &title)
        .map_err(StageError::run)?;

    // Everything is computed: write, the report last (make's target).
    let beside = |name: &str| args.output.with_file_name(name);
    stage::write_bytes_atomic(&beside("fragments.csv"), output::fragments_csv(&analysis).as_bytes())?;
    stage::write_bytes_atomic(&beside("distribution.csv"), output::distribution_csv(&analysis).as_bytes())?;
    stage::write_bytes_atomic(&beside("fragments.png"), &strip_png)?;
    stage::write_bytes_atomic(&beside("distribution.png"), &dist_png)?;
    let mut json =
        serde_json::to_string_pretty(&output::report_json(&analysis, block_count)).map_err(StageError::run)?;
    json.push('\n');
    stage::write_bytes_atomic(&args.output, json.as_bytes())?;
    if !args.quiet {
        let smashed = analysis.blocks.iter().filter(|b| b.smashed).count();
        println!(
            "fragment-report: frame {} (t = {:.4e} s): {} fragments, {smashed} of {block_count} blocks smashed, broken bonds {} intra / {} inter; x50 = {}",
            analysis.frame,
            analysis.time,
            analysis.fragmentation.fragments.len(),
            analysis.broken.intra,
            analysis.broken.inter,
            analysis.x50.map_or("-".into(), |x| format!("{x:.4e} m")),
        );
        println!("fragment-report: {}", args.output.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("fragment-report", || run(args))
}
