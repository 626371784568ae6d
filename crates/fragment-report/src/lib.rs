//! The fragment report as library calls (the binary parses arguments, reads, calls, writes):
//! [`state_model`] finds the part of the model a state file holds and checks it (and, after an
//! excavation, the opening it left), [`analyse`] measures one frame (fragments, smashed blocks,
//! broken bonds, which fragments the size distribution counts, the distribution, what moved
//! into the opening), [`strip`] draws a strip of frames coloured by fragment and
//! [`opening_png`] the opening before and after.

pub mod output;

use chain_files::{StateFrame, StateLayout};
use dvib::{FixedDof, Model};
use fragments::distribution::{self, PassingCurve, RosinRammler};
use fragments::opening::{Convergence, Fill, Opening};
use fragments::{BlockSplit, BrokenBonds, Census, FragmentError, Fragmentation, Role, Tally};
use math::Point;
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
    /// What moved into the opening, after an excavation.
    pub opening: Option<OpeningAnalysis>,
}

/// The opening at the reported frame, positions measured from the frame of the excavation.
pub struct OpeningAnalysis {
    /// The frame positions are measured from: the first of the run (the excavation).
    pub origin_frame: i64,
    pub origin_time: f64,
    /// The scenario's excavation polygon (m) and its area (m^2); the hole itself is the
    /// removed cells ([`Opening`]).
    pub polygon: Vec<Point>,
    pub polygon_area: f64,
    /// The hole's area (m^2): its removed cells'.
    pub area: f64,
    pub fill: Fill,
    /// Of the nodes inside, those not in a host fragment (broken off the rock mass): nodes and
    /// mass. The rest is the host's walls bulging in.
    pub detached: Tally,
    /// The rim node that moved furthest into the opening, and the role of its fragment: a
    /// piece broken off the rim may have fallen far.
    pub convergence: Option<(Convergence, Role)>,
    /// The rim node of a host that moved furthest in: the walls' convergence (the roof's sag,
    /// a rib's squeeze, the floor's heave).
    pub wall: Option<Convergence>,
    /// Per edge of the polygon (vertex k to k + 1), the same two of the rim nodes nearest to it;
    /// `None` where it has none (an edge on the model's outer boundary).
    pub edges: Vec<EdgeConvergence>,
}

/// The convergence at one edge of the excavation polygon (see [`OpeningAnalysis`]).
pub struct EdgeConvergence {
    pub from: Point,
    pub to: Point,
    pub convergence: Option<(Convergence, Role)>,
    pub wall: Option<Convergence>,
}

/// The model a state file is of, its layout, and after an excavation the opening it left.
pub struct StateModel {
    pub model: Model,
    pub layout: StateLayout,
    pub opening: Option<Opening>,
}

/// The model a state file is of, and the state's layout: the whole model, or, when the state
/// holds fewer elements (the dynamic stage ran after the scenario's excavation), the model
/// after that excavation, with the opening it left. [`StateReader::new`] then checks the state
/// against it.
pub fn state_model(
    s: &Scenario,
    model: Model,
    model_mesh: &msh::Mesh,
    state: &msh::Mesh,
) -> Result<StateModel, Box<dyn std::error::Error>> {
    let layout = StateLayout::of_model_file(model_mesh);
    match &s.excavation {
        Some(ex) if state.elements.len() < model_mesh.elements.len() => {
            let removal = setup::excavate(s, &model)?;
            let keep = setup::excavation::cells_kept(&model, &ex.polygon);
            let opening = Opening::new(&model, &keep, &removal.node_of)?;
            Ok(StateModel { layout: layout.after(&removal), model: removal.model, opening: Some(opening) })
        }
        _ => Ok(StateModel { model, layout, opening: None }),
    }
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
/// an excavation, the remaining model, whose supports the dynamic stage applied); with an
/// opening, also what moved into it since `origin` (the run's first frame).
pub fn analyse(
    s: &Scenario,
    model: &Model,
    f: &StateFrame,
    block_count: usize,
    options: Options,
    opening: Option<(&Opening, &StateFrame)>,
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
    let opening = match (opening, &s.excavation) {
        (Some((o, origin)), Some(ex)) => {
            Some(opening_analysis(s, model, o, &ex.polygon, f, origin, &fragmentation, &census)?)
        }
        _ => None,
    };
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
        opening,
    })
}

#[allow(clippy::too_many_arguments)]
fn opening_analysis(
    s: &Scenario,
    model: &Model,
    o: &Opening,
    polygon: &[scenario::polygon::Point],
    f: &StateFrame,
    origin: &StateFrame,
    frag: &Fragmentation,
    census: &Census,
) -> Result<OpeningAnalysis, AnalysisError> {
    let density: Vec<f64> = s.materials.values().map(|m| m.density).collect();
    let fill = o.fill(model, &f.displacement, &origin.displacement, &density).map_err(AnalysisError::Model)?;
    let detached = fill.nodes.iter().filter(|&&i| census.role[frag.label[i]] != Role::Host);
    let detached = detached.fold(Tally::default(), |t, &i| Tally { count: t.count + 1, mass: t.mass + model.mass[i] });
    let role = |c: &Convergence| census.role[frag.label[c.node]];
    // The furthest of some rim nodes, and of those of them in a host.
    let furthest = |rim: &[&Convergence]| {
        let any = fragments::opening::largest(rim.iter().copied()).map(|c| (c.clone(), role(c)));
        let wall = fragments::opening::largest(rim.iter().copied().filter(|c| role(c) == Role::Host)).cloned();
        (any, wall)
    };
    // Each rim node to the polygon edge nearest its reference position (the first of equals).
    let k = polygon.len();
    let mut near: Vec<Vec<&Convergence>> = vec![Vec::new(); k];
    for c in &fill.rim {
        let d = |e: usize| scenario::polygon::distance_to_segment(c.position.into(), polygon[e], polygon[(e + 1) % k]);
        let nearest = (0..k).fold(0, |best, e| if d(e) < d(best) { e } else { best });
        near[nearest].push(c);
    }
    let edges = near
        .iter()
        .enumerate()
        .map(|(e, rim)| {
            let (convergence, wall) = furthest(rim);
            EdgeConvergence { from: polygon[e].into(), to: polygon[(e + 1) % k].into(), convergence, wall }
        })
        .collect();
    let (convergence, wall) = furthest(&fill.rim.iter().collect::<Vec<_>>());
    Ok(OpeningAnalysis {
        origin_frame: origin.index,
        origin_time: origin.time,
        polygon: polygon.iter().map(|&p| p.into()).collect(),
        polygon_area: scenario::polygon::signed_area(polygon).abs(),
        area: o.area,
        convergence,
        wall,
        edges,
        detached,
        fill,
    })
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// A time for a caption: 0, or four significant digits with an exponent.
fn seconds(t: f64) -> String {
    if t == 0.0 { "0".into() } else { format!("{t:.3e}") }
}

/// A quantity for a caption: four significant digits, plain between 0.01 and 10^4, else with
/// an exponent (a hole of the small test scene is 5.6e-5 m^2, the tunnel's 12 m^2).
fn significant(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() < 0.01 || x.abs() >= 1e4 {
        return format!("{x:.3e}");
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// One frame as a scene: each fragment in the colour of the reported frame's fragment that
/// holds its lowest node, so a fragment keeps its colour across frames where it can; and the
/// counts of its caption (fragments, counted, smashed), as for the reported frame.
fn frame_scene(
    model: &Model,
    a: &Analysis,
    f: &StateFrame,
    block_count: usize,
) -> Result<(picture::Scene, [usize; 3]), FragmentError> {
    let final_label = &a.fragmentation.label;
    let state = codes(f);
    let frag = fragments::fragmentation(model, &state, &f.displacement, &f.velocity)?;
    let counted = fragments::census(model, &frag, &a.fixed, a.options.include_unblocked)?.of(Role::Counted).count;
    let mut split_k = fragments::block_splits(model, &frag, block_count, a.options.smash_fraction)?;
    fragments::unflag_mesh_splits(model, &state, &mut split_k)?;
    let colour = |l: usize| picture::palette(final_label[frag.fragments[l].lowest_node]);
    let scene = figures::fragment_scene(model, &f.displacement, &frag.label, &colour);
    Ok((scene, [frag.fragments.len(), counted, split_k.iter().filter(|b| b.smashed).count()]))
}

/// The picture strip of `frames`, coloured as [`frame_scene`] says; under each panel the
/// fragments, how many the distribution counts, and the smashed blocks, counted as for the
/// reported frame.
pub fn strip(
    model: &Model,
    a: &Analysis,
    frames: &[StateFrame],
    block_count: usize,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let mut panels = Vec::new();
    for f in frames {
        let (mut scene, [count, counted, smashed]) = frame_scene(model, a, f, block_count)?;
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

/// The longer side of each panel of opening.png (px).
pub const OPENING_PANEL_PX: u32 = 720;
/// The colour and width (px) of the opening's outline in opening.png.
const OUTLINE: (picture::Rgb, u32) = ([20, 60, 220], 3);
/// The colour of the nodes inside the opening in opening.png.
const INSIDE: picture::Rgb = [0, 0, 0];

/// The window of opening.png: the hole's bounding box grown by its width on the left and
/// right and its height below and above, within the model's reference extent.
pub fn opening_window(model: &Model, o: &Opening) -> (Point, Point) {
    let (lo, hi) = o.bounds();
    let grow = hi - lo;
    let (mut mlo, mut mhi) = (lo, hi);
    for p in &model.nodes {
        mlo = mlo.inf(p);
        mhi = mhi.sup(p);
    }
    ((lo - grow).sup(&mlo), (hi + grow).inf(&mhi))
}

/// opening.png: the opening and a margin around it ([`opening_window`]) at `before` (the
/// run's first frame) and at the reported frame `after`, side by side, cells coloured by
/// fragment as in fragments.png, the hole's outline in blue on both, and in the second panel a
/// dot on every node inside the opening.
pub fn opening_png(
    model: &Model,
    a: &Analysis,
    o: &Opening,
    before: &StateFrame,
    after: &StateFrame,
    block_count: usize,
) -> Result<Vec<u8>, Box<dyn std::error::Error>> {
    let op = a.opening.as_ref().ok_or("no opening was measured")?;
    let window = opening_window(model, o);
    let dot = 0.004 * (window.1 - window.0).max();
    let mut panels = Vec::new();
    for (k, f) in [before, after].into_iter().enumerate() {
        let (mut scene, [count, _, _]) = frame_scene(model, a, f, block_count)?;
        for (p, q, _) in &o.outline {
            scene.lines.push((*p, *q, OUTLINE.0, OUTLINE.1));
        }
        let at = format!("t = {} s (frame {})", seconds(f.time), f.index);
        if k == 0 {
            scene.caption = vec![
                format!("before: {at}, {count} fragment{}", plural(count)),
                format!("blue: the hole the excavation left, {} m^2", significant(op.area)),
                "(the outline of its removed cells)".into(),
            ];
        } else {
            for &i in &op.fill.nodes {
                let p = model.nodes[i] + f.displacement[i];
                let square = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
                scene.polygons.push((square.iter().map(|&(x, y)| p + math::Vector::new(x, y) * dot).collect(), INSIDE));
            }
            let n = op.fill.nodes.len();
            scene.caption = vec![
                format!("after: {at}, {count} fragment{}", plural(count)),
                format!(
                    "inside (dots): {:.3e} kg, {n} node{}, {:.1} % of the hole",
                    op.fill.mass,
                    plural(n),
                    100.0 * op.fill.fill_fraction
                ),
                format!(
                    "{:.3e} kg of it detached; walls in by {}",
                    op.detached.mass,
                    op.wall.as_ref().map_or("-".into(), |c| format!("{:.3e} m", c.value)),
                ),
            ];
        }
        panels.push(scene);
    }
    let layout = figures::Panels { px: OPENING_PANEL_PX, caption_lines: 3, window: Some(window) };
    Ok(figures::render_panels(&panels, &layout)?)
}

/// The opening in words: "opening: 1.2345e3 kg inside (45 nodes, 3.2e-2 of its area; 9.8765e2
/// kg detached), walls in by 1.2345e-2 m".
pub fn opening_summary(o: &OpeningAnalysis) -> String {
    format!(
        "opening: {:.4e} kg inside ({} node{}, {:.2e} of its area; {:.4e} kg detached), walls in by {}",
        o.fill.mass,
        o.fill.nodes.len(),
        plural(o.fill.nodes.len()),
        o.fill.fill_fraction,
        o.detached.mass,
        o.wall.as_ref().map_or("-".into(), |c| format!("{:.4e} m", c.value)),
    )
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

/// Frame `k` if `available` holds it, else the error message naming what the file holds (the
/// first and last of more than 8 frames, else all of them).
pub fn check_frame(available: &[i64], k: i64) -> Result<i64, String> {
    if available.contains(&k) {
        return Ok(k);
    }
    let range = if available.len() > 8 {
        format!("{} .. {} ({} frames)", available[0], available[available.len() - 1], available.len())
    } else {
        available.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", ")
    };
    Err(format!("frame {k} is out of range: the file holds frames {range}"))
}

/// The reported frame (`frame`, else the last of `available`) and the frames of the picture
/// strip ([`strip_frames`]), each checked against `available` ([`check_frame`]); the error
/// is a message about the state file.
pub fn pick_frames(available: &[i64], frame: Option<i64>, asked: Option<&[i64]>) -> Result<(i64, Vec<i64>), String> {
    let report = check_frame(available, frame.unwrap_or(available[available.len() - 1]))?;
    if asked.is_some_and(|l| l.is_empty()) {
        return Err("--frames: no frame given".into());
    }
    let strip = strip_frames(available, report, asked)
        .into_iter()
        .map(|k| check_frame(available, k))
        .collect::<Result<_, _>>()?;
    Ok((report, strip))
}

/// The pictures of one report: fragments.png, distribution.png and, after an excavation,
/// opening.png.
pub struct Pictures {
    pub strip: Vec<u8>,
    pub distribution: Vec<u8>,
    pub opening: Option<Vec<u8>>,
}

/// Draws the report's pictures: the [`strip`] of `frames`, the [`distribution_png`] and, with
/// an opening and the frame it is measured from, the [`opening_png`] of that frame against the
/// reported one `after` (in that order: the first error is returned).
pub fn pictures(
    s: &Scenario,
    model: &Model,
    a: &Analysis,
    frames: &[StateFrame],
    block_count: usize,
    opening: Option<(&Opening, &StateFrame)>,
    after: &StateFrame,
) -> Result<Pictures, Box<dyn std::error::Error>> {
    let strip = strip(model, a, frames, block_count)?;
    let distribution = distribution_png(s, a)?;
    let opening = match opening {
        Some((o, before)) => Some(opening_png(model, a, o, before, after, block_count)?),
        None => None,
    };
    Ok(Pictures { strip, distribution, opening })
}

/// The two lines the stage prints about the reported frame: the fragments, smashed blocks,
/// broken bonds (and the opening), then the distribution and what it leaves out.
pub fn summary(a: &Analysis, block_count: usize) -> [String; 2] {
    let smashed = a.blocks.iter().filter(|b| b.smashed).count();
    let opening = a.opening.as_ref().map_or(String::new(), |o| format!("; {}", opening_summary(o)));
    let counted = a.census.of(Role::Counted);
    [
        format!(
            "fragment-report: frame {} (t = {:.4e} s): {} fragments, {smashed} of {block_count} blocks smashed, broken \
             bonds {} intra / {} inter{opening}",
            a.frame,
            a.time,
            a.fragmentation.fragments.len(),
            a.broken.intra,
            a.broken.inter,
        ),
        format!(
            "fragment-report: distribution of {} fragments ({:.4e} kg), x50 = {}; {}",
            counted.count,
            counted.mass,
            a.x50.map_or("-".into(), |x| format!("{x:.4e} m")),
            left_out(&a.census),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caption_quantities_have_four_significant_digits() {
        assert_eq!(significant(11.976529), "11.98");
        assert_eq!(significant(0.5), "0.5000");
        assert_eq!(significant(5.606e-5), "5.606e-5");
        assert_eq!(significant(123456.0), "1.235e5");
        assert_eq!(significant(0.0), "0");
    }
}
