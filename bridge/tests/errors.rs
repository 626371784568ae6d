//! (e) Bad input is an error value, never a panic.

use cgal_bridge::{BridgeError, clipped_voronoi};

mod common;
use common::unit_square;

#[test]
fn no_seeds() {
    assert_eq!(clipped_voronoi(&[], &unit_square()), Err(BridgeError::NoSeeds));
}

#[test]
fn coincident_seeds() {
    let seeds = [[0.2, 0.2], [0.5, 0.5], [0.7, 0.1], [0.5, 0.5]];
    assert_eq!(clipped_voronoi(&seeds, &unit_square()), Err(BridgeError::CoincidentSeeds { first: 1, second: 3 }));
    // Signed zeros are the same point.
    let zeros = [[0.0, 0.5], [-0.0, 0.5]];
    assert_eq!(clipped_voronoi(&zeros, &unit_square()), Err(BridgeError::CoincidentSeeds { first: 0, second: 1 }));
}

#[test]
fn seed_outside() {
    let seeds = [[0.2, 0.2], [1.5, 0.5]];
    assert_eq!(clipped_voronoi(&seeds, &unit_square()), Err(BridgeError::SeedOutside { index: 1 }));
    // In the notch of an L.
    let l = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]];
    assert_eq!(clipped_voronoi(&[[1.5, 1.5]], &l), Err(BridgeError::SeedOutside { index: 0 }));
    // Just outside by one ulp.
    let eps = f64::from_bits(1);
    assert_eq!(clipped_voronoi(&[[0.5, -eps]], &unit_square()), Err(BridgeError::SeedOutside { index: 0 }));
}

#[test]
fn self_intersecting_outline() {
    let bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
    assert_eq!(clipped_voronoi(&[[0.5, 0.2]], &bowtie), Err(BridgeError::OutlineNotSimple));
    let repeated = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert_eq!(clipped_voronoi(&[[0.5, 0.5]], &repeated), Err(BridgeError::OutlineNotSimple));
}

#[test]
fn clockwise_outline() {
    let cw: Vec<[f64; 2]> = unit_square().into_iter().rev().collect();
    assert_eq!(clipped_voronoi(&[[0.5, 0.5]], &cw), Err(BridgeError::OutlineClockwise));
}

#[test]
fn short_and_non_finite_input() {
    assert_eq!(clipped_voronoi(&[[0.5, 0.5]], &[[0.0, 0.0], [1.0, 0.0]]), Err(BridgeError::OutlineTooShort { len: 2 }));
    assert_eq!(
        clipped_voronoi(&[[0.5, 0.5], [f64::NAN, 0.5]], &unit_square()),
        Err(BridgeError::NonFinite { what: "seed", index: 1 })
    );
    let mut sq = unit_square();
    sq[2] = [f64::INFINITY, 1.0];
    assert_eq!(clipped_voronoi(&[[0.5, 0.5]], &sq), Err(BridgeError::NonFinite { what: "outline vertex", index: 2 }));
    // Messages name what is wrong.
    let msg = BridgeError::SeedOutside { index: 4 }.to_string();
    assert!(msg.contains("seed 4"), "{msg}");
}
