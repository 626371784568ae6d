//! The pictures of fragment-report on constructed states of the real small model: the expected
//! pixel size, not blank, the fragments in their colours.

mod common;

use common::*;
use fragments::distribution::{fit_rosin_rammler, passing_curve};
use math::Vector;
use pictures::figures::{self, DISTRIBUTION_PX};

use pictures::picture::palette;

/// Keep a picture under the target directory for a look by eye.
fn keep(name: &str, png: &[u8]) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-figures");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), png).unwrap();
}

/// Decode a PNG: (width, height, RGB bytes).
fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Distinct colours and the fraction of non-white pixels.
fn colours(rgb: &[u8]) -> (Vec<[u8; 3]>, f64) {
    let px: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let mut set = px.clone();
    set.sort();
    set.dedup();
    let ink = px.iter().filter(|p| **p != [255, 255, 255]).count();
    (set, ink as f64 / px.len() as f64)
}

fn scene_of(s: &Small, state: &[u8], displacement: &[Vector]) -> pictures::picture::Scene {
    let (label, _) = fragments::label_nodes(&s.model, state).unwrap();
    figures::fragment_scene(&s.model, displacement, &label, &|l| palette(l))
}

#[test]
fn a_strip_of_three_states_has_its_size_and_every_fragment_colour() {
    let s = small();
    let m = &s.model;
    let n = m.nodes.len();
    let zero = vec![Vector::zeros(); n];
    let intact = vec![0; m.bonds.len()];
    let mut cut = intact.clone();
    let (left, _) = cut_block(m, 2, &mut cut);
    let mut moved = zero.clone();
    for &i in &left {
        moved[i] = Vector::new(-0.004, 0.0);
    }
    let all: Vec<u8> = m.bonds.iter().map(|b| broken(b.kind)).collect();
    let panels = vec![scene_of(&s, &intact, &zero), scene_of(&s, &cut, &moved), scene_of(&s, &all, &zero)];
    let png = figures::render_strip(&panels).unwrap();
    keep("strip.png", &png);
    let (w, h, rgb) = decode(&png);
    assert_eq!((w, h), figures::strip_size(3));
    assert_eq!((w, h), (3 * 480, 480 + 54));
    let (set, ink) = colours(&rgb);
    assert!(ink > 0.1, "not blank: {ink}");
    // Intact: palette 0 and 1 (target, flyer); cut: 4 fragments; all broken: one per node.
    for id in 0..n {
        assert!(set.contains(&palette(id)), "fragment {id} of the all-broken panel is drawn");
    }
    // The block boundaries are drawn in dark grey.
    assert!(set.contains(&[30, 30, 30]));
    // The first panel holds only the two body colours, the boundaries and white.
    let first: Vec<u8> = rgb.chunks(3 * w as usize).skip(54).flat_map(|row| row[..3 * 480].to_vec()).collect();
    let (first_set, _) = colours(&first);
    assert!(first_set.contains(&palette(0)) && first_set.contains(&palette(1)));
    assert!(!first_set.contains(&palette(2)), "no third fragment in the intact panel");
}

#[test]
fn panels_in_a_window_take_its_shape_and_stay_in_their_panel() {
    use math::Point;
    use pictures::picture::Scene;
    // A cell far larger than the window in the first panel, nothing in the second.
    let big = math::points(&[[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]]);
    let panels = vec![Scene { polygons: vec![(big, [200, 30, 30])], ..Scene::default() }, Scene::default()];
    let layout =
        figures::Panels { px: 200, caption_lines: 1, window: Some((Point::new(0.0, 0.0), Point::new(2.0, 1.0))) };
    let png = figures::render_panels(&panels, &layout).unwrap();
    let (w, h, rgb) = decode(&png);
    assert_eq!((w, h), (2 * 200, 32 + 100), "each plot area 2:1 like the window, under one caption line");
    let row = |y: u32| &rgb[(3 * w * y) as usize..(3 * w * (y + 1)) as usize];
    let (left, right) = row(32 + 50).split_at(3 * 200);
    assert!(left.chunks(3).all(|p| p == [200, 30, 30]), "the first panel is filled edge to edge");
    assert!(right.chunks(3).skip(1).all(|p| p == [255, 255, 255]), "nothing spills into the second");
    let bad = figures::Panels { window: Some((Point::new(1.0, 0.0), Point::new(1.0, 1.0))), ..layout };
    assert!(figures::render_panels(&panels, &bad).is_err(), "an empty window");
}

#[test]
fn an_empty_strip_is_an_error() {
    assert!(figures::render_strip(&[]).is_err());
}

#[test]
fn the_distribution_picture_has_its_size_with_and_without_a_fit() {
    let pieces: Vec<(f64, f64)> = (1..40).map(|i| (0.001 * i as f64, 1.0 + (i % 3) as f64)).collect();
    let curve = passing_curve(&pieces);
    let fit = fit_rosin_rammler(&curve);
    let png = figures::render_distribution(&curve, fit.as_ref(), curve.x50(), "test").unwrap();
    let (w, h, rgb) = decode(&png);
    assert_eq!((w, h), DISTRIBUTION_PX);
    let (set, ink) = colours(&rgb);
    assert!(ink > 0.02 && set.len() > 10, "{} colours, {ink} ink", set.len());
    assert!(set.contains(&[210, 30, 30]) && set.contains(&[20, 70, 200]), "fit red, curve blue");
    // One fragment: no fit, still a picture, without red.
    let one = passing_curve(&[(0.02, 1.0)]);
    let png = figures::render_distribution(&one, None, one.x50(), "one").unwrap();
    keep("distribution-one.png", &png);
    let (w, h, rgb) = decode(&png);
    assert_eq!((w, h), DISTRIBUTION_PX);
    let (set, _) = colours(&rgb);
    assert!(!set.contains(&[210, 30, 30]) && set.contains(&[20, 70, 200]));
    // Nothing at all: an error, not a blank picture.
    assert!(figures::render_distribution(&passing_curve(&[]), None, None, "none").is_err());
}
