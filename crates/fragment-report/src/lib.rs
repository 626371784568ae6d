//! The fragment report as library calls (the binary parses arguments, reads, calls, writes):
//! [`state_model`] finds the part of the model a state file holds and checks it, [`analyse`]
//! measures one frame (fragments, smashed blocks, broken bonds, which fragments the size
//! distribution counts, the distribution), and [`strip`] draws a strip of frames coloured by
//! fragment.

pub mod output;

use chain_files::{StateFrame, StateLayout};
use dvib::{FixedDof, Model};
use fragments::distribution::{self, PassingCurve, RosinRammler};
use fragments::{BlockSplit, BrokenBonds, Census, FragmentError, Fragmentation, Role};
use pictures::{figures, picture};
use scenario::Scenario;

/// The fields the report reads of a state file (the others, most of the file, are skipped).
pub const FIELDS: [&str; 3] =
    [chain_files::state::DISPLACEMENT, chain_files::state::VELOCITY, chain_files::state::STATE];

/// How to count (the command line's options).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The smash fraction `F` (`fragments::block_splits`).
    pub smash_fraction: f64,
    /// Count the bodies without Voronoi blocks like the others (`fragments::census`).
    pub include_unblocked: bool,
}

/// Everything computed for the reported frame.
pub struct Analysis {
    pub scenario: String,
    pub frame: i64,
    pub time: f64,
    pub options: Options,
    /// The supports of the model reported on (the dynamic stage's fixed components).
    pub fixed: Vec<FixedDof>,
    pub fragmentation: Fragmentation,
    /// The role of every fragment: the distribution counts those with [`Role::Counted`].
    pub census: Census,
    pub blocks: Vec<BlockSplit>,
    /// Blocks split with no intra-block bond broken (not smashed: the mesh does not resolve
    /// them; `fragments::unflag_mesh_splits`).
    pub split_by_mesh: Vec<usize>,
    pub broken: BrokenBonds,
    /// The passing curve of the counted fragments.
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

/// Measures frame `f` of a model with `block_count` blocks (the model the state is of: after
/// an excavation, the remaining model, whose supports the dynamic stage applied).
pub fn analyse(
    s: &Scenario,
    model: &Model,
    f: &StateFrame,
    block_count: usize,
    options: Options,
) -> Result<Analysis, AnalysisError> {
    let state = codes(f);
    let fixed = setup::loads(s, model).fixed;
    let fragmentation =
        fragments::fragmentation(model, &state, &f.displacement, &f.velocity).map_err(AnalysisError::Model)?;
    let census =
        fragments::census(model, &fragmentation, &fixed, options.include_unblocked).map_err(AnalysisError::Model)?;
    let mut splits = fragments::block_splits(model, &fragmentation, block_count, options.smash_fraction)
        .map_err(AnalysisError::Blocks)?;
    let split_by_mesh = fragments::unflag_mesh_splits(model, &state, &mut splits).map_err(AnalysisError::Model)?;
    let broken = fragments::broken_bonds(model, &state).map_err(AnalysisError::Model)?;
    let curve = distribution::passing_curve(&census.counted_pieces(&fragmentation));
    Ok(Analysis {
        scenario: s.name.clone(),
        frame: f.index,
        time: f.time,
        options,
        fixed,
        x50: curve.x50(),
        fit: distribution::fit_rosin_rammler(&curve),
        curve,
        fragmentation,
        census,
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
/// it can; under each panel the fragments, how many the distribution counts, and the smashed
/// blocks, counted as for the reported frame.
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
        let frag = fragments::fragmentation(model, &state, &f.displacement, &f.velocity)?;
        let counted = fragments::census(model, &frag, &a.fixed, a.options.include_unblocked)?.of(Role::Counted).count;
        let mut split_k = fragments::block_splits(model, &frag, block_count, a.options.smash_fraction)?;
        fragments::unflag_mesh_splits(model, &state, &mut split_k)?;
        let colour = |l: usize| picture::palette(final_label[frag.fragments[l].lowest_node]);
        let mut scene = figures::fragment_scene(model, &f.displacement, &frag.label, &colour);
        let (count, smashed) = (frag.fragments.len(), split_k.iter().filter(|b| b.smashed).count());
        scene.caption = vec![
            format!("t = {} s (frame {})", seconds(f.time), f.index),
            format!(
                "{count} fragment{} ({counted} counted), {smashed} block{} smashed",
                plural(count),
                plural(smashed)
            ),
        ];
        panels.push(scene);
    }
    Ok(figures::render_strip(&panels)?)
}

/// The size distribution picture of the counted fragments. With none, a picture that says so
/// (the passing curve has no point to draw).
pub fn distribution_png(s: &Scenario, a: &Analysis) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let n = a.census.of(Role::Counted).count;
    let at = format!("t = {} s (frame {})", seconds(a.time), a.frame);
    if a.curve.sizes.is_empty() {
        return Ok(empty_distribution_png(&[format!("{}: no fragment counted at {at}", s.name), left_out(&a.census)])?);
    }
    let title = format!("{}: {n} fragment{} counted at {at}", s.name, plural(n));
    Ok(figures::render_distribution(&a.curve, a.fit.as_ref(), a.x50, &title)?)
}

/// What the distribution leaves out, in words: "left out: 1 host (8.8744e5 kg), 0 unblocked,
/// 12 loose (4.1087e2 kg)".
pub fn left_out(c: &Census) -> String {
    let parts: Vec<String> = [Role::Host, Role::Unblocked, Role::Loose]
        .iter()
        .map(|&r| match c.of(r) {
            t if t.count == 0 => format!("0 {}", r.name()),
            t => format!("{} {} ({:.4e} kg)", t.count, r.name(), t.mass),
        })
        .collect();
    format!("left out: {}", parts.join(", "))
}

/// A white picture with caption lines, of distribution.png's size where the caption font is
/// installed: an invisible frame gives [`picture::render_png`] its extent (the frame's height
/// undoes the 2 % margin render_png adds and leaves room for its 22 px caption lines).
fn empty_distribution_png(caption: &[String]) -> Result<Vec<u8>, pictures::picture::PictureError> {
    let (w, h) = figures::DISTRIBUTION_PX;
    let plot = h as f64 - (22 * caption.len() + 10) as f64;
    let (w, h) = (w as f64, 1.04 * plot - 0.04 * w as f64);
    let frame = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)].map(|(x, y)| math::Point::new(x, y)).to_vec();
    let scene = picture::Scene {
        outlines: vec![(frame, [255, 255, 255], 1)],
        caption: caption.to_vec(),
        ..picture::Scene::default()
    };
    picture::render_png(&scene, figures::DISTRIBUTION_PX.0)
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
