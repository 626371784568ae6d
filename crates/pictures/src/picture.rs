//! Pictures of a 2D model: filled cells, lines over them (bonds, block outlines) and a caption,
//! drawn with plotters into a memory buffer and encoded as PNG (so a stage writes it atomically).

use math::{DIM, Point};
use plotters::prelude::*;
use std::sync::OnceLock;

/// A picture error.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    #[error("drawing failed: {0}")]
    Draw(String),
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    #[error("nothing to draw")]
    Empty,
}

/// An RGB colour.
pub type Rgb = [u8; 3];

/// A scene to draw, in model coordinates (m).
#[derive(Default)]
pub struct Scene {
    /// Filled polygons (cells) with their colour.
    pub polygons: Vec<(Vec<Point>, Rgb)>,
    /// Line segments drawn over the fill, with colour and width (px).
    pub lines: Vec<(Point, Point, Rgb, u32)>,
    /// Closed outlines drawn last, with colour and width (px).
    pub outlines: Vec<(Vec<Point>, Rgb, u32)>,
    /// Caption lines at the top.
    pub caption: Vec<String>,
}

impl Scene {
    /// The scene inside the box `[lo, hi]`: polygons cut to it (Sutherland-Hodgman, exact for
    /// the convex cells), lines cut to it, and each outline as its edges cut to it (two-point
    /// outlines: a path there and back draws the segment); what lies outside goes.
    pub fn clipped(&self, lo: Point, hi: Point) -> Scene {
        let polygons = self
            .polygons
            .iter()
            .filter_map(|(p, c)| {
                let q = clip_polygon(p, lo, hi);
                (q.len() >= 3).then_some((q, *c))
            })
            .collect();
        let lines = self
            .lines
            .iter()
            .filter_map(|&(a, b, c, w)| clip_segment(a, b, lo, hi).map(|(a, b)| (a, b, c, w)))
            .collect();
        let outlines = self
            .outlines
            .iter()
            .flat_map(|(p, c, w)| {
                (0..p.len()).filter_map(move |k| {
                    clip_segment(p[k], p[(k + 1) % p.len()], lo, hi).map(|(a, b)| (vec![a, b], *c, *w))
                })
            })
            .collect();
        Scene { polygons, lines, outlines, caption: self.caption.clone() }
    }
}

/// A polygon cut to the box `[lo, hi]`, one side of the box at a time.
fn clip_polygon(poly: &[Point], lo: Point, hi: Point) -> Vec<Point> {
    if poly.iter().all(|p| p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y) {
        return poly.to_vec();
    }
    // Each side: (axis, bound, keep the side above the bound).
    let sides = [(0, lo.x, true), (0, hi.x, false), (1, lo.y, true), (1, hi.y, false)];
    let mut out = poly.to_vec();
    for (axis, bound, above) in sides {
        let inside = |p: &Point| if above { p[axis] >= bound } else { p[axis] <= bound };
        let input = std::mem::take(&mut out);
        for (k, &b) in input.iter().enumerate() {
            let a = input[(k + input.len() - 1) % input.len()];
            if inside(&b) != inside(&a) {
                let t = (bound - a[axis]) / (b[axis] - a[axis]);
                out.push(a + t * (b - a));
            }
            if inside(&b) {
                out.push(b);
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

/// The part of the segment `ab` inside the box `[lo, hi]` (Liang-Barsky), if any.
fn clip_segment(a: Point, b: Point, lo: Point, hi: Point) -> Option<(Point, Point)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-d.x, a.x - lo.x), (d.x, hi.x - a.x), (-d.y, a.y - lo.y), (d.y, hi.y - a.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 <= t1).then(|| (a + t0 * d, a + t1 * d))
}

/// The font for captions: DejaVu Sans from Debian's fonts-dejavu-core (`make deps`),
/// registered once for every picture of the crate. Without it, pictures are drawn without text.
pub(crate) fn font_ready() -> bool {
    static READY: OnceLock<bool> = OnceLock::new();
    *READY.get_or_init(|| {
        let path = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
        match std::fs::read(path) {
            Ok(bytes) => {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            }
            Err(_) => false,
        }
    })
}

/// A colour per index that neighbouring indices tell apart (golden-ratio hue steps).
pub fn palette(i: usize) -> Rgb {
    let h = (i as f64 * 0.618_033_988_749_895).fract();
    let (s, v) = (0.45 + 0.25 * ((i / 7) % 2) as f64, 0.92 - 0.12 * ((i / 3) % 2) as f64);
    let k = |n: f64| {
        let k = (n + h * 6.0) % 6.0;
        v - v * s * k.min(4.0 - k).clamp(0.0, 1.0)
    };
    [(k(5.0) * 255.0) as u8, (k(3.0) * 255.0) as u8, (k(1.0) * 255.0) as u8]
}

/// Draw the scene into a PNG of `width` px (height from the aspect ratio), white background.
pub fn render_png(scene: &Scene, width: u32) -> Result<Vec<u8>, PictureError> {
    let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
    let all =
        scene.polygons.iter().flat_map(|(p, _)| p.iter()).chain(scene.outlines.iter().flat_map(|(p, _, _)| p.iter()));
    for p in all {
        for k in 0..DIM {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !(lo.x < hi.x && lo.y < hi.y) {
        return Err(PictureError::Empty);
    }
    let margin = 0.02 * (hi.x - lo.x).max(hi.y - lo.y);
    let (x0, x1, y0, y1) = (lo.x - margin, hi.x + margin, lo.y - margin, hi.y + margin);
    let text = font_ready() && !scene.caption.is_empty();
    let caption_px = if text { 22 * scene.caption.len() as u32 + 10 } else { 0 };
    let plot_h = ((width as f64) * (y1 - y0) / (x1 - x0)).round().max(16.0) as u32;
    let height = plot_h + caption_px;
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        let draw_err = |e: &dyn std::fmt::Display| PictureError::Draw(e.to_string());
        root.fill(&WHITE).map_err(|e| draw_err(&e))?;
        let (top, plot) = root.split_vertically(caption_px);
        if text {
            for (i, line) in scene.caption.iter().enumerate() {
                top.draw(&Text::new(line.clone(), (10, 6 + 22 * i as i32), ("sans-serif", 18).into_font()))
                    .map_err(|e| draw_err(&e))?;
            }
        }
        let plot = plot.apply_coord_spec(Cartesian2d::<
            plotters::coord::types::RangedCoordf64,
            plotters::coord::types::RangedCoordf64,
        >::new(
            x0..x1,
            -y1..-y0, // pixel rows run downwards: draw -y so that up is up
            (0..width as i32, caption_px as i32..(caption_px + plot_h) as i32), // absolute pixels
        ));
        let rgb = |c: Rgb| RGBColor(c[0], c[1], c[2]);
        let pt = |p: &Point| (p.x, -p.y);
        for (poly, c) in &scene.polygons {
            plot.draw(&Polygon::new(poly.iter().map(pt).collect::<Vec<_>>(), rgb(*c).filled()))
                .map_err(|e| draw_err(&e))?;
        }
        for (a, b, c, w) in &scene.lines {
            plot.draw(&PathElement::new(vec![pt(a), pt(b)], rgb(*c).stroke_width(*w))).map_err(|e| draw_err(&e))?;
        }
        for (poly, c, w) in &scene.outlines {
            let mut path: Vec<(f64, f64)> = poly.iter().map(pt).collect();
            if let Some(first) = path.first().copied() {
                path.push(first);
            }
            plot.draw(&PathElement::new(path, rgb(*c).stroke_width(*w))).map_err(|e| draw_err(&e))?;
        }
        root.present().map_err(|e| draw_err(&e))?;
    }
    encode_png(&buf, width, height)
}

/// Encode an RGB buffer as PNG bytes.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, PictureError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| PictureError::Encode(e.to_string()))?;
        w.write_image_data(rgb).map_err(|e| PictureError::Encode(e.to_string()))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_is_drawn_in_its_colour() {
        let scene = Scene {
            polygons: vec![(math::points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), [200, 30, 30])],
            ..Scene::default()
        };
        let png_bytes = render_png(&scene, 100).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (100, 100));
        let centre = ((50 * 100 + 50) * 3) as usize;
        assert_eq!(&buf[centre..centre + 3], &[200, 30, 30]);
        assert_eq!(&buf[0..3], &[255, 255, 255], "margin stays white");
    }

    #[test]
    fn clipping_cuts_polygons_and_lines_to_the_box() {
        let square = |x: f64, y: f64| math::points(&[[x, y], [x + 2.0, y], [x + 2.0, y + 2.0], [x, y + 2.0]]);
        let scene = Scene {
            polygons: vec![
                (square(0.0, 0.0), [1, 1, 1]),
                (square(-1.0, -1.0), [2, 2, 2]),
                (square(5.0, 5.0), [3, 3, 3]),
            ],
            lines: vec![(Point::new(-1.0, 1.0), Point::new(3.0, 1.0), [4, 4, 4], 1)],
            outlines: vec![(square(1.0, -5.0), [5, 5, 5], 2)],
            caption: vec!["c".into()],
        };
        let c = scene.clipped(Point::new(0.0, 0.0), Point::new(2.0, 2.0));
        assert_eq!(c.polygons.len(), 2, "the square outside goes");
        assert_eq!(c.polygons[0].0, square(0.0, 0.0), "inside: as it was");
        let area = |p: &[Point]| shoelace(p);
        assert!((area(&c.polygons[1].0) - 1.0).abs() < 1e-12, "the overlap of the shifted square: 1 m^2");
        assert_eq!(c.lines[0].0, Point::new(0.0, 1.0));
        assert_eq!(c.lines[0].1, Point::new(2.0, 1.0));
        assert!(c.outlines.is_empty(), "the outline lies below the box");
        assert_eq!(c.caption, scene.caption);
    }

    /// Shoelace area.
    fn shoelace(p: &[Point]) -> f64 {
        (0..p.len()).map(|k| p[k].x * p[(k + 1) % p.len()].y - p[(k + 1) % p.len()].x * p[k].y).sum::<f64>() / 2.0
    }

    #[test]
    fn palette_neighbours_differ() {
        for i in 0..200 {
            assert_ne!(palette(i), palette(i + 1));
        }
    }
}
