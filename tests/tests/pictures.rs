//! The pictures of the chain exist, have the expected size and are not blank.

use chain_tests::*;
use std::path::Path;

/// (width, height, fraction of non-white pixels, distinct colours) of a PNG.
fn inspect(path: &Path) -> (u32, u32, f64, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).expect("the picture exists")));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a frame");
    let px = &buf[..info.buffer_size()];
    let step = info.color_type.samples();
    let mut colours = std::collections::HashSet::new();
    let mut ink = 0usize;
    for p in px.chunks(step) {
        if p[..3] != [255, 255, 255] {
            ink += 1;
        }
        colours.insert([p[0], p[1], p[2]]);
    }
    (info.width, info.height, ink as f64 / (px.len() / step) as f64, colours.len())
}

#[test]
fn the_model_picture_shows_the_blocks() {
    let dir = scratch("pictures-model");
    let c = geometry_chain(&root().join("tests/scenes/small.json"), &dir);
    let png = dir.join("model.png");
    run_ok(
        "plot-model",
        &[&c.scenario, &c.model, &c.blocks, Path::new("-o"), &png, Path::new("--width"), Path::new("800")],
    );
    let (w, h, ink, colours) = inspect(&png);
    assert_eq!(w, 800);
    // The scene is 2 cm wide and 2.65 cm high, plus margins and two caption lines.
    assert!(h > 900 && h < 1200, "height {h}");
    assert!(ink > 0.5, "mostly drawn: {ink}");
    assert!(colours >= 7, "6 block colours and the flyer's grey at least: {colours}");
}

#[test]
fn the_static_stress_picture_has_its_colour_bar() {
    let dir = scratch("pictures-static");
    let c = geometry_chain(&root().join("tests/scenes/layers.json"), &dir);
    let out = dir.join("static.msh");
    run_ok("solve-static", &[&c.scenario, &c.model, Path::new("-o"), &out]);
    let (w, h, ink, colours) = inspect(&dir.join("static-stress.png"));
    assert!(w >= 800 && h >= 600, "{w} x {h}");
    assert!(ink > 0.3, "not blank: {ink}");
    assert!(colours > 50, "a colour map, not a flat fill: {colours}");
}
