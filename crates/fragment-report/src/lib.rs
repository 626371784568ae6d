//! The fragment report as library calls (the binary parses arguments, reads, calls, writes):
//! [`state_model`] finds the part of the model a state file holds and checks it, [`analyse`]
//! measures one frame (fragments, smashed blocks, broken bonds, size distribution), and
//! [`strip`] draws a strip of frames coloured by fragment.

pub mod output;

use chain_files::{StateFrame, StateLayout};
use dvib::Model;
use fragments::distribution::{self, PassingCurve, RosinRammler};
use fragments::{BlockSplit, BrokenBonds, FragmentError, Fragmentation};
use pictures::{figures, picture};
use scenario::Scenario;

/// The fields the report reads of a state file (the others, most of the file, are skipped).
pub const FIELDS: [&str; 3] =
    [chain_files::state::DISPLACEMENT, chain_files::state::VELOCITY, chain_files::state::STATE];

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

/// The model a state file is of, and the state's layout: the whole model, or, when the state
/// holds fewer elements (the dynamic stage ran after the scenario's excavation), the model
/// after that excavation. [`StateReader::new`] then checks the state against it.
pub fn state_model(
    s: &Scenario,
    model: Model,
    model_mesh: &msh::Mesh,
    state: &msh::Mesh,
) -> Result<(Model, StateLayout), dvib::remove::RemovalError> {
    let layout = StateLayout::of_model_file(model_mesh);
    if state.elements.len() < model_mesh.elements.len() && s.excavation.is_some() {
        let removal = setup::excavate(s, &model)?;
        let layout = layout.after(&removal);
        return Ok((removal.model, layout));
    }
    Ok((model, layout))
}

/// The state codes (0 intact, 1 broken, 2 failed) of a frame's bonds.
pub fn codes(f: &StateFrame) -> Vec<u8> {
    f.history.iter().map(|h| h.state.code()).collect()
}

/// An error of the analysis, by the input it concerns.
pub enum AnalysisError {
    Model(FragmentError),
    Blocks(FragmentError),
}

/// Measures frame `f` of a model with `block_count` blocks.
pub fn analyse(
    s: &Scenario,
    model: &Model,
    f: &StateFrame,
    block_count: usize,
    smash_fraction: f64,
) -> Result<Analysis, AnalysisError> {
    let state = codes(f);
    let fragmentation =
        fragments::fragmentation(model, &state, &f.displacement, &f.velocity).map_err(AnalysisError::Model)?;
    let mut splits =
        fragments::block_splits(model, &fragmentation, block_count, smash_fraction).map_err(AnalysisError::Blocks)?;
    let split_by_mesh = fragments::unflag_mesh_splits(model, &state, &mut splits).map_err(AnalysisError::Model)?;
    let broken = fragments::broken_bonds(model, &state).map_err(AnalysisError::Model)?;
    let pieces: Vec<(f64, f64)> = fragmentation.fragments.iter().map(|f| (f.size, f.mass)).collect();
    let curve = distribution::passing_curve(&pieces);
    Ok(Analysis {
        scenario: s.name.clone(),
        frame: f.index,
        time: f.time,
        smash_fraction,
        x50: curve.x50(),
        fit: distribution::fit_rosin_rammler(&curve),
        curve,
        fragmentation,
        blocks: splits,
        split_by_mesh,
        broken,
    })
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// A time for a caption: 0, or four significant digits with an exponent.
fn seconds(t: f64) -> String {
    if t == 0.0 { "0".into() } else { format!("{t:.3e}") }
}

/// The picture strip of `frames`: each fragment in the colour of the reported frame's
/// fragment that holds its lowest node, so a fragment keeps its colour across frames where
/// it can.
pub fn strip(
    model: &Model,
    a: &Analysis,
    frames: &[StateFrame],
    block_count: usize,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let final_label = &a.fragmentation.label;
    let mut panels = Vec::new();
    for f in frames {
        let state = codes(f);
        let (label, count) = fragments::label_nodes(model, &state)?;
        let mut lowest = vec![usize::MAX; count];
        for (i, &l) in label.iter().enumerate() {
            lowest[l] = lowest[l].min(i);
        }
        let grouped = Fragmentation { label: label.clone(), fragments: Vec::new() };
        let mut split_k = fragments::block_splits(model, &grouped, block_count, a.smash_fraction)?;
        fragments::unflag_mesh_splits(model, &state, &mut split_k)?;
        let colour = |l: usize| picture::palette(final_label[lowest[l]]);
        let mut scene = figures::fragment_scene(model, &f.displacement, &label, &colour);
        let smashed = split_k.iter().filter(|b| b.smashed).count();
        scene.caption = vec![
            format!("t = {} s (frame {})", seconds(f.time), f.index),
            format!("{count} fragment{}, {smashed} block{} smashed", plural(count), plural(smashed)),
        ];
        panels.push(scene);
    }
    Ok(figures::render_strip(&panels)?)
}

/// The size distribution picture.
pub fn distribution_png(s: &Scenario, a: &Analysis) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let n = a.fragmentation.fragments.len();
    let title = format!("{}: {n} fragment{} at t = {} s (frame {})", s.name, plural(n), seconds(a.time), a.frame);
    Ok(figures::render_distribution(&a.curve, a.fit.as_ref(), a.x50, &title)?)
}

/// The frames of the picture strip: those asked for, else 4 evenly spaced up to the reported
/// one (`available` ascending).
pub fn strip_frames(available: &[i64], report: i64, asked: Option<&[i64]>) -> Vec<i64> {
    match asked {
        Some(list) => list.to_vec(),
        None => {
            let upto: Vec<i64> = available.iter().copied().filter(|&k| k <= report).collect();
            let mut pick: Vec<i64> =
                (0..4).map(|j| upto[((j * (upto.len() - 1)) as f64 / 3.0).round() as usize]).collect();
            pick.dedup();
            pick
        }
    }
}
