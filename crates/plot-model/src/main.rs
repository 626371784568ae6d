//! plot-model SCENARIO.json model.msh blocks.json -o model.png
//!
//! The mesh with every Voronoi block in its own colour (bodies without blocks in grey), the
//! inter-block bonds drawn over it, and the block outlines (the paper's Figs. 2c and 3).

use clap::Parser;
use dvib::BondKind;
use pictures::picture::{self, Scene};
use stage::StageError;
use std::path::PathBuf;
use std::process::ExitCode;

/// Draw a model's blocks and inter-block bonds as PNG.
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Args {
    /// The scenario file.
    scenario: PathBuf,
    /// The model (classify-bonds).
    model: PathBuf,
    /// The blocks (voronoi-gen).
    blocks: PathBuf,
    /// Output: a PNG picture.
    #[arg(short = 'o', long = "output")]
    output: PathBuf,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 1600)]
    width: u32,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

fn run(args: Args) -> Result<(), StageError> {
    stage::check_outputs(&[&args.scenario, &args.model, &args.blocks], std::slice::from_ref(&args.output))?;
    let s = stage::read_scenario(&args.scenario)?;
    let mesh = stage::read_msh(&args.model)?;
    let model = chain_files::from_msh(&mesh, s.thickness).map_err(|e| StageError::input(&args.model, e))?;
    let text = stage::read_text(&args.blocks)?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    let blocks: geometry::BlockSet = serde_path_to_error::deserialize(de)
        .map_err(|e| StageError::input(&args.blocks, format!("{}: {}", e.path(), e.inner())))?;

    let mut scene = Scene::default();
    for c in &model.cells {
        // A cell takes the colour of the block most of its nodes lie in.
        let mut ids: Vec<i64> = c.nodes.iter().map(|&i| model.block[i]).collect();
        ids.sort();
        let id = ids[ids.len() / 2];
        let colour = if id < 0 { [190, 190, 190] } else { picture::palette(id as usize) };
        scene.polygons.push((c.nodes.iter().map(|&i| model.nodes[i]).collect(), colour));
    }
    let inter = model.bonds.iter().filter(|b| b.kind == BondKind::Inter).count();
    for b in model.bonds.iter().filter(|b| b.kind == BondKind::Inter) {
        scene.lines.push((model.nodes[b.nodes[0]], model.nodes[b.nodes[1]], [150, 0, 0], 1));
    }
    let mut n_blocks = 0;
    for body in &blocks.bodies {
        for b in &body.blocks {
            scene.outlines.push((math::points(&b.polygon), [0, 0, 0], 2));
            n_blocks += 1;
        }
    }
    for body in &s.bodies {
        scene.outlines.push((math::points(&body.polygon), [0, 0, 0], 2));
        for z in &body.zones {
            scene.outlines.push((math::points(&z.polygon), [0, 60, 200], 3));
        }
    }
    scene.caption = vec![
        format!("{}: {} nodes, {} cells, {} blocks", s.name, model.nodes.len(), model.cells.len(), n_blocks),
        format!(
            "bonds: {} intra, {inter} inter (dark red); block outlines black, zones blue",
            model.bonds.len() - inter
        ),
    ];
    let png = picture::render_png(&scene, args.width).map_err(StageError::run)?;
    stage::write_bytes_atomic(&args.output, &png)?;
    if !args.quiet {
        println!("plot-model: {}", args.output.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    stage::main_with("plot-model", || run(args))
}
