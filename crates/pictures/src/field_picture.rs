//! A scalar field over the cells of a 2D model (a stress component, say), drawn as filled
//! cells coloured by value with a labelled colour bar beside them, and encoded as PNG.
//!
//! Two colour maps: a diverging one (blue - white - red, ColorBrewer's RdBu reversed) with
//! its range symmetric about zero, for fields that change sign (compression blue, tension
//! red); and a viridis-like sequential one over `[min, max]` for fields of one sign. The range
//! always comes from the data.

use crate::picture::{PictureError, Rgb, encode_png};
use math::{DIM, Point};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Which colour map to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColourMap {
    /// Blue - white - red over `[-m, m]`, `m` the largest magnitude.
    Diverging,
    /// Viridis-like dark blue - green - yellow over `[min, max]`.
    Sequential,
}

/// A field to draw.
#[derive(Clone, Debug, Default)]
pub struct FieldScene {
    /// Cell polygons in model coordinates (m).
    pub cells: Vec<Vec<Point>>,
    /// One value per cell, in the unit of `bar_label`. Non-finite values are drawn grey.
    pub values: Vec<f64>,
    /// Caption lines at the top.
    pub caption: Vec<String>,
    /// The colour bar's title (quantity and unit).
    pub bar_label: String,
    /// `None`: diverging when the values take both signs (the smaller side at least 5 % of the
    /// larger in magnitude), sequential otherwise.
    pub map: Option<ColourMap>,
}

/// Control points of the sequential map (matplotlib's viridis sampled at ninths).
const VIRIDIS: [Rgb; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// Control points of the diverging map (ColorBrewer RdBu, reversed: blue for negative).
const DIVERGING: [Rgb; 7] =
    [[33, 102, 172], [103, 169, 207], [209, 229, 240], [247, 247, 247], [253, 219, 199], [239, 138, 98], [178, 24, 43]];

fn interpolate(table: &[Rgb], t: f64) -> Rgb {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (table.len() - 1) as f64;
    let i = (x.floor() as usize).min(table.len() - 2);
    let f = x - i as f64;
    let mut out = [0u8; 3];
    for k in 0..3 {
        out[k] = (table[i][k] as f64 * (1.0 - f) + table[i + 1][k] as f64 * f).round() as u8;
    }
    out
}

/// The sequential colour at `t` in [0, 1] (clamped).
pub fn viridis(t: f64) -> Rgb {
    interpolate(&VIRIDIS, t)
}

/// The diverging colour at `t` in [0, 1] (clamped); 0.5 is white.
pub fn diverging(t: f64) -> Rgb {
    interpolate(&DIVERGING, t)
}

/// The map and range a scene's values get.
#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN-aware on purpose
pub fn range_of(values: &[f64], map: Option<ColourMap>) -> (ColourMap, f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if !(lo <= hi) {
        (lo, hi) = (0.0, 0.0);
    }
    // Diverging only when both signs are really there (the smaller side at least 5 % of the
    // larger): a field of one sign with a little noise across zero reads better sequential.
    let both = lo < 0.0 && hi > 0.0 && lo.abs().min(hi.abs()) >= 0.05 * lo.abs().max(hi.abs());
    let map = map.unwrap_or(if both { ColourMap::Diverging } else { ColourMap::Sequential });
    let (mut lo, mut hi) = match map {
        ColourMap::Diverging => {
            let m = lo.abs().max(hi.abs());
            (-m, m)
        }
        ColourMap::Sequential => (lo, hi),
    };
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) || hi == lo {
        let pad = if hi == 0.0 { 1.0 } else { 0.01 * hi.abs() };
        lo -= pad;
        hi += pad;
    }
    (map, lo, hi)
}

#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN-aware on purpose
/// Round tick positions (1, 2 or 5 times a power of ten) inside `[lo, hi]`, about `n` of them.
pub fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(hi > lo) || n == 0 {
        return vec![lo];
    }
    let raw = (hi - lo) / n as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * p).find(|s| *s >= raw).unwrap_or(10.0 * p);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| if k == 0 { 0.0 } else { k as f64 * step }).collect()
}

/// A tick label with as many decimals as the tick step needs.
fn label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    format!("{v:.decimals$}")
}

/// Width of the colour-bar column (px).
const BAR_COLUMN: u32 = 170;

/// Draw the field into a PNG `width` px wide (the plot's height follows its aspect ratio),
/// white background, the colour bar on the right.
pub fn render_field_png(scene: &FieldScene, width: u32) -> Result<Vec<u8>, PictureError> {
    if scene.cells.is_empty() || scene.cells.len() != scene.values.len() {
        return Err(PictureError::Empty);
    }
    let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
    for p in scene.cells.iter().flatten() {
        for k in 0..DIM {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !(lo.x < hi.x && lo.y < hi.y) {
        return Err(PictureError::Empty);
    }
    let width = width.max(BAR_COLUMN + 100);
    let plot_w = width - BAR_COLUMN;
    let margin = 0.02 * (hi.x - lo.x).max(hi.y - lo.y);
    let (x0, x1, y0, y1) = (lo.x - margin, hi.x + margin, lo.y - margin, hi.y + margin);
    let text = crate::picture::font_ready();
    let caption_px = if text && !scene.caption.is_empty() { 22 * scene.caption.len() as u32 + 10 } else { 0 };
    let plot_h = ((plot_w as f64) * (y1 - y0) / (x1 - x0)).round().max(200.0) as u32;
    let height = plot_h + caption_px;
    let (map, vlo, vhi) = range_of(&scene.values, scene.map);
    let colour = |v: f64| -> Rgb {
        if !v.is_finite() {
            return [160, 160, 160];
        }
        let t = (v - vlo) / (vhi - vlo);
        match map {
            ColourMap::Diverging => diverging(t),
            ColourMap::Sequential => viridis(t),
        }
    };
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        let draw_err = |e: &dyn std::fmt::Display| PictureError::Draw(e.to_string());
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        if caption_px > 0 {
            for (i, line) in scene.caption.iter().enumerate() {
                root.draw(&Text::new(line.clone(), (10, 6 + 22 * i as i32), ("sans-serif", 18).into_font()))
                    .map_err(|e| draw_err(&e))?;
            }
        }
        let plot = root.apply_coord_spec(Cartesian2d::<
            plotters::coord::types::RangedCoordf64,
            plotters::coord::types::RangedCoordf64,
        >::new(
            x0..x1,
            -y1..-y0,
            (0..plot_w as i32, caption_px as i32..(caption_px + plot_h) as i32),
        ));
        let rgb = |c: Rgb| RGBColor(c[0], c[1], c[2]);
        for (poly, v) in scene.cells.iter().zip(&scene.values) {
            let pts: Vec<(f64, f64)> = poly.iter().map(|p| (p.x, -p.y)).collect();
            plot.draw(&Polygon::new(pts, rgb(colour(*v)).filled())).map_err(|e| draw_err(&e))?;
        }
        // The colour bar: a gradient column with ticks and labels, its title above.
        let bar_x = (plot_w + 16) as i32;
        let bar_w = 26i32;
        let top = caption_px as i32 + 40;
        let bottom = (caption_px + plot_h) as i32 - 20;
        if bottom - top >= 40 {
            let span = (bottom - top) as f64;
            for y in top..bottom {
                let v = vhi - (vhi - vlo) * ((y - top) as f64 + 0.5) / span;
                root.draw(&Rectangle::new([(bar_x, y), (bar_x + bar_w, y + 1)], rgb(colour(v)).filled()))
                    .map_err(|e| draw_err(&e))?;
            }
            root.draw(&Rectangle::new([(bar_x, top), (bar_x + bar_w, bottom)], BLACK.stroke_width(1)))
                .map_err(|e| draw_err(&e))?;
            let t = ticks(vlo, vhi, 6);
            let step = if t.len() > 1 { t[1] - t[0] } else { (vhi - vlo).abs().max(1e-300) };
            for v in &t {
                let y = top + ((vhi - v) / (vhi - vlo) * span).round() as i32;
                root.draw(&PathElement::new(vec![(bar_x + bar_w, y), (bar_x + bar_w + 6, y)], BLACK.stroke_width(1)))
                    .map_err(|e| draw_err(&e))?;
                if text {
                    let style =
                        ("sans-serif", 15).into_font().into_text_style(&root).pos(Pos::new(HPos::Left, VPos::Center));
                    root.draw(&Text::new(label(*v, step), (bar_x + bar_w + 10, y), style)).map_err(|e| draw_err(&e))?;
                }
            }
            if text {
                root.draw(&Text::new(
                    scene.bar_label.clone(),
                    (plot_w as i32 + 6, top - 28),
                    ("sans-serif", 15).into_font(),
                ))
                .map_err(|e| draw_err(&e))?;
            }
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    encode_png(&buf, width, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_run_from_end_to_end() {
        assert_eq!(viridis(0.0), VIRIDIS[0]);
        assert_eq!(viridis(1.0), VIRIDIS[8]);
        assert_eq!(diverging(0.5), [247, 247, 247]);
        assert_eq!(diverging(-3.0), DIVERGING[0]);
    }

    #[test]
    fn a_field_that_changes_sign_gets_a_symmetric_diverging_range() {
        let (map, lo, hi) = range_of(&[-2.0, 1.0, 0.5], None);
        assert_eq!((map, lo, hi), (ColourMap::Diverging, -2.0, 2.0));
        let (map, lo, hi) = range_of(&[-3.0, -1.0], None);
        assert_eq!((map, lo, hi), (ColourMap::Sequential, -3.0, -1.0));
        let (map, _, _) = range_of(&[-100.0, 1.0], None);
        assert_eq!(map, ColourMap::Sequential, "a speck across zero keeps the sequential map");
        let (_, lo, hi) = range_of(&[5.0, 5.0], None);
        assert!(lo < 5.0 && hi > 5.0);
    }

    #[test]
    fn ticks_are_round_and_inside() {
        let t = ticks(-23.0, 23.0, 6);
        assert_eq!(t, vec![-20.0, -10.0, 0.0, 10.0, 20.0]);
        assert!(ticks(0.013, 0.031, 5).iter().all(|v| (0.013..=0.031).contains(v)));
    }

    #[test]
    fn cells_take_their_colour_and_the_bar_is_drawn() {
        let square = |x: f64| math::points(&[[x, 0.0], [x + 1.0, 0.0], [x + 1.0, 1.0], [x, 1.0]]);
        let scene = FieldScene {
            cells: vec![square(0.0), square(1.0)],
            values: vec![-1.0, 1.0],
            bar_label: "s (MPa)".into(),
            ..FieldScene::default()
        };
        let png_bytes = render_field_png(&scene, 600).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let px = |x: u32, y: u32| {
            let i = ((y * info.width + x) * 3) as usize;
            [buf[i], buf[i + 1], buf[i + 2]]
        };
        let plot_w = info.width - BAR_COLUMN;
        let mid = info.height / 2;
        assert_eq!(px(plot_w / 4, mid), DIVERGING[0], "the negative cell is the darkest blue");
        assert_eq!(px(3 * plot_w / 4, mid), DIVERGING[6], "the positive cell is the darkest red");
        // The bar's top is red (the maximum), its bottom blue.
        let bx = plot_w + 16 + 13;
        assert!(px(bx, 45)[0] > 150 && px(bx, 45)[2] < 100, "{:?}", px(bx, 45));
        assert!(px(bx, info.height - 25)[2] > 150, "{:?}", px(bx, info.height - 25));
    }
}
