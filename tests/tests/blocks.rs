//! voronoi-gen on convex and non-convex bodies: the blocks tile the body exactly.

use cgal_bridge::Side;
use chain_tests::*;
use std::path::Path;

/// `expect_pieces`: Some(true) if the outline must cut some cell in two, Some(false) if it
/// must not (convex bodies), None if either may happen.
fn check_tiling(scene: &str, expect_pieces: Option<bool>) {
    let scenario_path = root().join(scene);
    let dir = scratch(&format!("blocks-{}", Path::new(scene).file_stem().unwrap().to_string_lossy()));
    let out = dir.join("blocks.json");
    run_ok("voronoi-gen", &[&scenario_path, Path::new("-o"), &out]);
    let s = chain_tests::scenario(&scenario_path);
    let set = blocks(&out);
    let mut seen_ids = 0;
    for (body, bb) in s.bodies.iter().zip(&set.bodies) {
        let Some(spec) = &body.blocks else {
            assert!(bb.blocks.is_empty());
            continue;
        };
        let area = cgal_bridge::signed_area(&body.polygon);
        let sum: f64 = bb.blocks.iter().map(|b| b.area).sum();
        // Exact clipping: only the rounding of each block's area to f64 remains.
        assert!((sum - area).abs() <= 1e-9 * area, "{scene}: block areas {sum} vs body {area}");
        let requested = spec.count.unwrap_or_else(|| spec.seeds.as_ref().map_or(0, |v| v.len()));
        assert_eq!(bb.seeds, requested, "{scene}: seed count");
        assert_eq!(bb.blocks.len(), bb.seeds + bb.outline_pieces, "{scene}: pieces are reported");
        match expect_pieces {
            Some(true) => assert!(bb.outline_pieces > 0, "{scene}: the outline should cut some cell in two"),
            Some(false) => assert_eq!(bb.outline_pieces, 0, "{scene}: a convex body cuts no cell in two"),
            None => {}
        }
        for b in &bb.blocks {
            assert_eq!(b.id, seen_ids, "ids are global and in order");
            seen_ids += 1;
            assert!(cgal_bridge::is_simple(&b.polygon), "{scene}: block {} is not simple", b.id);
            assert!(cgal_bridge::signed_area(&b.polygon) > 0.0, "block {} is counter-clockwise", b.id);
            for p in &b.polygon {
                assert_ne!(
                    cgal_bridge::locate(*p, &body.polygon),
                    Side::Outside,
                    "block {} vertex {p:?} outside",
                    b.id
                );
            }
            for n in &b.neighbours {
                let other = bb.blocks.iter().find(|x| x.id == *n).expect("neighbour in the body");
                assert!(other.neighbours.contains(&b.id), "neighbours are symmetric");
            }
        }
        // Every seed lies in (one piece of) its own block.
        let mut seeds: Vec<[f64; 2]> = bb.blocks.iter().map(|b| b.seed).collect();
        seeds.dedup();
        for seed in seeds {
            assert!(
                bb.blocks
                    .iter()
                    .filter(|b| b.seed == seed)
                    .any(|b| cgal_bridge::locate(seed, &b.polygon) != Side::Outside),
                "{scene}: seed {seed:?} is in none of its blocks"
            );
        }
    }
}

#[test]
fn impact_target_blocks_tile_the_square() {
    check_tiling("pipelines/impact/impact.json", Some(false));
}

#[test]
fn l_shaped_body_blocks_tile_it() {
    check_tiling("tests/scenes/lshape.json", None);
}

#[test]
fn slotted_body_blocks_tile_it_with_pieces() {
    check_tiling("tests/scenes/notched.json", Some(true));
}

#[test]
fn given_seeds_are_honoured() {
    check_tiling("tests/scenes/layers.json", Some(false));
    let dir = scratch("blocks-given");
    let out = dir.join("blocks.json");
    run_ok("voronoi-gen", &[&root().join("tests/scenes/layers.json"), Path::new("-o"), &out]);
    let set = blocks(&out);
    let seeds: Vec<[f64; 2]> = set.bodies[0].blocks.iter().map(|b| b.seed).collect();
    assert_eq!(seeds, vec![[0.5, 0.5], [1.5, 0.5], [0.5, 1.5], [1.5, 1.5], [1.0, 1.0]]);
}

#[test]
fn same_seed_same_bytes() {
    let dir = scratch("blocks-determinism");
    let scene = root().join("tests/scenes/notched.json");
    let (a, b) = (dir.join("a.json"), dir.join("b.json"));
    run_ok("voronoi-gen", &[&scene, Path::new("-o"), &a]);
    run_ok("voronoi-gen", &[&scene, Path::new("-o"), &b]);
    assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
}
