//! The pictures of fragment-report: a strip of the deformed model at a few frames with the
//! cells coloured by fragment, and the size distribution with its Rosin-Rammler fit. Drawn
//! with plotters into memory and encoded as PNG (the stage writes the bytes atomically).
//!
//! # How a frame is drawn ([`fragment_scene`])
//! - A cell whose nodes all lie in one fragment is drawn at its deformed position in that
//!   fragment's colour.
//! - A *cut* cell (a crack runs through it) is drawn as its nodes' shares, the same shares the
//!   fragment areas count ([`crate::fragments`]): each node's corner of the cell (node, the
//!   midpoints of its two edges, the cell centroid), of the reference shape, moved by that
//!   node's displacement and filled in the colour of that node's fragment. So a crack opens as
//!   a gap in the picture instead of a cell stretched across it (the corners are translated,
//!   not rotated: a fast-spinning fragment shows small steps at its cracked rim).
//! - Block boundaries: the cell edges between cells of different Voronoi blocks (a cell's
//!   block is the median of its nodes' blocks, as in model.png), drawn between the deformed
//!   nodes, and only where both nodes still lie in one fragment (a crack is shown by the gap).
//!
//! Colours come from the caller (fragment-report colours a fragment by the final-frame
//! fragment of its lowest node, so that a fragment keeps its colour across the strip).

use crate::picture::{PictureError, Rgb, Scene, encode_png};
use dvib::Model;
use fragments::distribution::{PassingCurve, RosinRammler};
use math::{DIM, Point, Vector};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::HashMap;

/// The side of one panel's plot area in the strip (px).
pub const PANEL_PX: u32 = 480;
/// Caption lines per panel.
pub const PANEL_CAPTION_LINES: usize = 2;
/// Height of the caption band above each panel (px).
pub const PANEL_CAPTION_PX: u32 = 22 * PANEL_CAPTION_LINES as u32 + 10;
/// Size of distribution.png (px).
pub const DISTRIBUTION_PX: (u32, u32) = (900, 600);

/// Colour of the block boundaries.
const BOUNDARY: Rgb = [30, 30, 30];

fn draw_err(e: impl std::fmt::Display) -> PictureError {
    PictureError::Draw(e.to_string())
}

/// The block a cell is drawn in: the median of its nodes' blocks (the majority for a
/// triangle with two nodes in one block), as plot-model does.
fn cell_block(model: &Model, nodes: &[usize]) -> i64 {
    let mut ids: Vec<i64> = nodes.iter().map(|&i| model.block[i]).collect();
    ids.sort_unstable();
    ids[ids.len() / 2]
}

/// One frame of the model as a scene: cells coloured by fragment, cut cells as their nodes'
/// corners, block boundaries (see the module documentation). `label`: fragment per node;
/// `colour`: the colour of a fragment label; `displacement` per node (m).
pub fn fragment_scene(model: &Model, displacement: &[Vector], label: &[usize], colour: &dyn Fn(usize) -> Rgb) -> Scene {
    let at = |i: usize| model.nodes[i] + displacement[i];
    let mut scene = Scene::default();
    for c in &model.cells {
        let first = label[c.nodes[0]];
        if c.nodes.iter().all(|&i| label[i] == first) {
            scene.polygons.push((c.nodes.iter().map(|&i| at(i)).collect(), colour(first)));
            continue;
        }
        let k = c.nodes.len();
        let p: Vec<Point> = c.nodes.iter().map(|&i| model.nodes[i]).collect();
        let centre =
            Point::new(p.iter().map(|q| q.x).sum::<f64>() / k as f64, p.iter().map(|q| q.y).sum::<f64>() / k as f64);
        let mid = |a: Point, b: Point| Point::new(0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
        for (j, &i) in c.nodes.iter().enumerate() {
            let u = displacement[i];
            let corner = [p[j], mid(p[j], p[(j + 1) % k]), centre, mid(p[(j + k - 1) % k], p[j])];
            scene.polygons.push((corner.iter().map(|q| q + u).collect(), colour(label[i])));
        }
    }
    // Cell edges between cells of different blocks, once each, in a deterministic order.
    let mut edges: HashMap<[usize; 2], (i64, bool)> = HashMap::new();
    let mut order: Vec<[usize; 2]> = Vec::new();
    for c in &model.cells {
        let b = cell_block(model, &c.nodes);
        let k = c.nodes.len();
        for j in 0..k {
            let (a, z) = (c.nodes[j], c.nodes[(j + 1) % k]);
            let key = [a.min(z), a.max(z)];
            match edges.get_mut(&key) {
                Some((other, between)) => *between |= *other != b,
                None => {
                    edges.insert(key, (b, false));
                    order.push(key);
                }
            }
        }
    }
    for key in order {
        let (_, between) = edges[&key];
        if between && label[key[0]] == label[key[1]] {
            scene.lines.push((at(key[0]), at(key[1]), BOUNDARY, 1));
        }
    }
    scene
}

/// The model-space box of a scene's polygons, outlines and lines: `[lo, hi]`.
fn bounds<'a>(scenes: impl Iterator<Item = &'a Scene>) -> Option<(Point, Point)> {
    let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
    for s in scenes {
        let pts = s
            .polygons
            .iter()
            .flat_map(|(p, _)| p.iter())
            .chain(s.outlines.iter().flat_map(|(p, _, _)| p.iter()))
            .chain(s.lines.iter().flat_map(|(a, b, _, _)| [a, b]));
        for p in pts.filter(|p| p.x.is_finite() && p.y.is_finite()) {
            for k in 0..DIM {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    (lo.x <= hi.x && lo.y <= hi.y).then_some((lo, hi))
}

/// The pixel size of a strip of `panels` panels: `(panels * PANEL_PX, PANEL_CAPTION_PX +
/// PANEL_PX)`.
pub fn strip_size(panels: usize) -> (u32, u32) {
    (panels as u32 * PANEL_PX, PANEL_CAPTION_PX + PANEL_PX)
}

/// How [`render_panels`] lays out a row of panels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Panels {
    /// The longer side of each panel's plot area (px).
    pub px: u32,
    /// Caption lines above each panel (the first lines of `scene.caption`).
    pub caption_lines: usize,
    /// The model window `(lo, hi)` every panel shows, its scenes clipped to it; `None`: a square
    /// around everything drawn, with a 2 % margin.
    pub window: Option<(Point, Point)>,
}

/// The layout of fragments.png: square panels of [`PANEL_PX`] around everything drawn.
pub const STRIP: Panels = Panels { px: PANEL_PX, caption_lines: PANEL_CAPTION_LINES, window: None };

/// Height of a caption band of `lines` lines (px).
fn caption_px(lines: usize) -> u32 {
    22 * lines as u32 + 10
}

/// Draw scenes side by side, each in a square panel of [`PANEL_PX`] under its caption (the
/// first [`PANEL_CAPTION_LINES`] lines of `scene.caption`), all at one scale and one origin so
/// that motion between panels shows; white background, a thin grey rule between panels.
pub fn render_strip(panels: &[Scene]) -> Result<Vec<u8>, PictureError> {
    render_panels(panels, &STRIP)
}

/// Draw scenes side by side as `layout` says, all at one scale and one origin; white
/// background, a thin grey rule between panels. With a window, each plot area has the window's
/// shape and the scenes are clipped to it (a panel does not spill into its neighbour).
pub fn render_panels(panels: &[Scene], layout: &Panels) -> Result<Vec<u8>, PictureError> {
    if panels.is_empty() {
        return Err(PictureError::Empty);
    }
    let clipped: Vec<Scene>;
    let (panels, (x0, x1), (y0, y1), (pw, ph)) = match layout.window {
        Some((lo, hi)) => {
            if !(lo.x < hi.x && lo.y < hi.y) {
                return Err(PictureError::Empty);
            }
            clipped = panels.iter().map(|s| s.clipped(lo, hi)).collect();
            let side = (hi.x - lo.x).max(hi.y - lo.y);
            let px = |l: f64| ((layout.px as f64 * l / side).round() as u32).max(1);
            (clipped.as_slice(), (lo.x, hi.x), (lo.y, hi.y), (px(hi.x - lo.x), px(hi.y - lo.y)))
        }
        None => {
            let (lo, hi) = bounds(panels.iter()).ok_or(PictureError::Empty)?;
            // A square model window around the box, with a margin, so that x and y share a scale.
            let side = (hi.x - lo.x).max(hi.y - lo.y).max(f64::MIN_POSITIVE) * 1.04;
            let centre = Point::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y));
            let (x, y) =
                ((centre.x - 0.5 * side, centre.x + 0.5 * side), (centre.y - 0.5 * side, centre.y + 0.5 * side));
            (panels, x, y, (layout.px, layout.px))
        }
    };
    let top = caption_px(layout.caption_lines);
    let (width, height) = (panels.len() as u32 * pw, top + ph);
    let mut buf = vec![255u8; (width * height * 3) as usize];
    let text = crate::picture::font_ready();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let rgb = |c: Rgb| RGBColor(c[0], c[1], c[2]);
        let pt = |p: &Point| (p.x, -p.y);
        for (k, scene) in panels.iter().enumerate() {
            let left = (k as u32 * pw) as i32;
            let area = root.clone().shrink((left, 0), (pw, height));
            if text {
                for (i, line) in scene.caption.iter().take(layout.caption_lines).enumerate() {
                    area.draw(&Text::new(line.clone(), (8, 6 + 22 * i as i32), ("sans-serif", 17).into_font()))
                        .map_err(draw_err)?;
                }
            }
            let plot = root.clone().shrink((left, top as i32), (pw, ph));
            let plot = plot.apply_coord_spec(Cartesian2d::<RangedCoordf64, RangedCoordf64>::new(
                x0..x1,
                -y1..-y0, // pixel rows run downwards: draw -y so that up is up
                (left..left + pw as i32, top as i32..(top + ph) as i32),
            ));
            for (poly, c) in &scene.polygons {
                plot.draw(&Polygon::new(poly.iter().map(pt).collect::<Vec<_>>(), rgb(*c).filled()))
                    .map_err(draw_err)?;
            }
            for (a, b, c, w) in &scene.lines {
                plot.draw(&PathElement::new(vec![pt(a), pt(b)], rgb(*c).stroke_width(*w))).map_err(draw_err)?;
            }
            for (poly, c, w) in &scene.outlines {
                let mut path: Vec<(f64, f64)> = poly.iter().map(pt).collect();
                if let Some(first) = path.first().copied() {
                    path.push(first);
                }
                plot.draw(&PathElement::new(path, rgb(*c).stroke_width(*w))).map_err(draw_err)?;
            }
            if k > 0 {
                root.draw(&PathElement::new(vec![(left, 0), (left, height as i32)], RGBColor(190, 190, 190)))
                    .map_err(draw_err)?;
            }
        }
        root.present().map_err(draw_err)?;
    }
    encode_png(&buf, width, height)
}

/// A size as a tick label: plain decimals with two significant digits, trailing zeros cut;
/// below 1 mm in exponent form (`2e-4`).
fn size_label(x: f64) -> String {
    if x.is_nan() || x <= 0.0 {
        return "0".into();
    }
    if x < 1e-3 {
        let e = x.log10().floor() as i32;
        let m = x / 10f64.powi(e);
        let m = format!("{m:.1}");
        return format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'));
    }
    let digits = (1 - x.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// The passing curve on a logarithmic size axis: the staircase `P(x)` (pale blue) and its
/// step middles (blue dots joined by a line, the points x50 and the fit use), the fitted
/// Rosin-Rammler law (red) when there is one, and x50 (dashed, black) when there is one;
/// `title` above, the axes labelled. [`DISTRIBUTION_PX`] in size.
pub fn render_distribution(
    curve: &PassingCurve,
    fit: Option<&RosinRammler>,
    x50: Option<f64>,
    title: &str,
) -> Result<Vec<u8>, PictureError> {
    let (lo, hi) = match (curve.sizes.first(), curve.sizes.last()) {
        (Some(&a), Some(&b)) if a > 0.0 => (a, b),
        _ => return Err(PictureError::Empty),
    };
    // A decade-friendly window: a little below the smallest size and above the largest.
    let (x_lo, x_hi) = (lo / 1.6, hi * 1.6);
    let (width, height) = DISTRIBUTION_PX;
    let mut buf = vec![255u8; (width * height * 3) as usize];
    let text = crate::picture::font_ready();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw_distribution(&root, curve, fit, x50, title, (x_lo, x_hi), text)?;
        root.present().map_err(draw_err)?;
    }
    encode_png(&buf, width, height)
}

fn draw_distribution(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    curve: &PassingCurve,
    fit: Option<&RosinRammler>,
    x50: Option<f64>,
    title: &str,
    (x_lo, x_hi): (f64, f64),
    text: bool,
) -> Result<(), PictureError> {
    let mut builder = ChartBuilder::on(root);
    builder.margin(20);
    if text {
        builder.caption(title, ("sans-serif", 22)).x_label_area_size(55).y_label_area_size(70);
    } else {
        builder.x_label_area_size(10).y_label_area_size(10);
    }
    let mut chart = builder.build_cartesian_2d((x_lo..x_hi).log_scale(), 0.0..1.02).map_err(draw_err)?;
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(RGBColor(235, 235, 235)).bold_line_style(RGBColor(210, 210, 210));
    if text {
        mesh.x_desc("fragment size x: equivalent diameter (m), log scale")
            .y_desc("cumulative mass passing P(x)")
            // plotters' log axis labels only from the first power of ten up: ours are drawn
            // below (size_ticks).
            .x_label_formatter(&|_| String::new())
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17));
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(draw_err)?;
    let (px_lo, _) = chart.backend_coord(&(x_lo, 0.0));
    let (px_hi, _) = chart.backend_coord(&(x_hi, 0.0));
    let ticks = size_ticks(x_lo, x_hi, (px_hi - px_lo) as f64);
    for &x in &ticks {
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x, 0.0), (x, 1.02)], RGBColor(215, 215, 215))))
            .map_err(draw_err)?;
    }
    if text {
        let style = ("sans-serif", 15).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
        for &x in &ticks {
            let (px, py) = chart.backend_coord(&(x, 0.0));
            root.draw(&PathElement::new(vec![(px, py), (px, py + 5)], BLACK)).map_err(draw_err)?;
            root.draw(&Text::new(size_label(x), (px, py + 8), style.clone())).map_err(draw_err)?;
        }
    }

    let blue = RGBColor(20, 70, 200);
    let pale = RGBColor(140, 170, 235);
    let red = RGBColor(210, 30, 30);
    // The staircase P(x): flat up to each size, then up by that size's mass fraction.
    let mut stairs = vec![(x_lo, 0.0)];
    let mut below = 0.0;
    for (&x, &p) in curve.sizes.iter().zip(&curve.passing) {
        stairs.push((x, below));
        stairs.push((x, p));
        below = p;
    }
    stairs.push((x_hi, 1.0));
    let staircase = chart.draw_series(LineSeries::new(stairs, pale.stroke_width(1))).map_err(draw_err)?;
    if text {
        staircase
            .label("mass passing P(x): mass fraction of fragments <= x")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], pale.stroke_width(1)));
    }
    // The plotting positions (step middles), joined as x50 reads them.
    let points: Vec<(f64, f64)> = curve.sizes.iter().copied().zip(curve.position.iter().copied()).collect();
    let passing = chart.draw_series(LineSeries::new(points.clone(), blue.stroke_width(2))).map_err(draw_err)?;
    if text {
        passing
            .label("step middles (the points x50 and the fit use)")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], blue.stroke_width(2)));
    }
    chart.draw_series(points.iter().map(|p| Circle::new(*p, 3, blue.filled()))).map_err(draw_err)?;
    if let Some(law) = fit {
        let steps = 300;
        let (a, b) = (x_lo.ln(), x_hi.ln());
        let line: Vec<(f64, f64)> =
            (0..=steps).map(|i| (a + (b - a) * i as f64 / steps as f64).exp()).map(|x| (x, law.passing(x))).collect();
        let series = chart.draw_series(LineSeries::new(line, red.stroke_width(2))).map_err(draw_err)?;
        if text {
            series
                .label(format!("Rosin-Rammler fit: xc = {} m, n = {:.3}", size_label3(law.xc), law.n))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], red.stroke_width(2)));
        }
    }
    if let Some(x50) = x50.filter(|x| *x > x_lo && *x < x_hi) {
        // Dashes: up from P = 0 to 0.5 at x50, then left to the axis, in equal steps of the
        // plotted (log) coordinate.
        let dashes = 16;
        for i in (0..dashes).step_by(2) {
            let (p0, p1) = (0.5 * i as f64 / dashes as f64, 0.5 * (i + 1) as f64 / dashes as f64);
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(x50, p0), (x50, p1)], BLACK.stroke_width(1))))
                .map_err(draw_err)?;
            let (l0, l1) = (x_lo.ln(), x50.ln());
            let (a, b) = (
                (l0 + (l1 - l0) * i as f64 / dashes as f64).exp(),
                (l0 + (l1 - l0) * (i + 1) as f64 / dashes as f64).exp(),
            );
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(a, 0.5), (b, 0.5)], BLACK.stroke_width(1))))
                .map_err(draw_err)?;
        }
        let marker =
            chart.draw_series(std::iter::once(Circle::new((x50, 0.5), 5, BLACK.filled()))).map_err(draw_err)?;
        if text {
            marker
                .label(format!("x50 = {} m", size_label3(x50)))
                .legend(|(x, y)| Circle::new((x + 12, y), 4, BLACK.filled()));
        }
    }
    if text {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(120, 120, 120))
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Tick positions on a log size axis between `lo` and `hi` drawn over `px` pixels: the
/// densest of the series 1..9, 1-2-5 and 1 times the powers of ten whose closest ticks (9 to
/// 10, 1 to 2) stay a label's width (45 px) apart.
fn size_ticks(lo: f64, hi: f64, px: f64) -> Vec<f64> {
    let per_decade = px / (hi / lo).log10();
    let mantissas: &[f64] = if per_decade * (10.0f64 / 9.0).log10() >= 45.0 {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    } else if per_decade * 2.0f64.log10() >= 45.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (k0..=k1).flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k))).filter(|x| *x >= lo && *x <= hi).collect()
}

/// A size with three significant digits for the legend.
fn size_label3(x: f64) -> String {
    format!("{x:.3e}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn size_labels_are_short_decimals() {
        assert_eq!(size_label(0.002), "0.002");
        assert_eq!(size_label(0.015), "0.015");
        assert_eq!(size_label(0.1), "0.1");
        assert_eq!(size_label(2.0), "2");
        assert_eq!(size_label(20.0), "20");
        assert_eq!(size_label(2e-4), "2e-4");
        assert_eq!(size_label(2.5e-5), "2.5e-5");
    }

    #[test]
    fn size_ticks_fill_narrow_and_wide_ranges() {
        let labels = |t: Vec<f64>| t.iter().map(|x| size_label(*x)).collect::<Vec<_>>();
        assert_eq!(
            labels(size_ticks(0.0045, 0.024, 800.0)),
            ["0.005", "0.006", "0.007", "0.008", "0.009", "0.01", "0.02"]
        );
        assert_eq!(labels(size_ticks(0.0013, 0.028, 800.0)), ["0.002", "0.005", "0.01", "0.02"]);
        assert_eq!(labels(size_ticks(1e-6, 1.0, 800.0)), ["1e-6", "1e-5", "1e-4", "0.001", "0.01", "0.1", "1"]);
    }
}
