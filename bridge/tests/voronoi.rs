//! (b)-(d) Clipped Voronoi diagrams: the unit square, non-convex outlines that cut cells
//! into pieces, one seed, collinear seeds, a degenerate grid, and random property loops.

use cgal_bridge::{ClippedCell, Side, clipped_voronoi, is_simple, locate, signed_area};

mod common;
use common::{Lcg, check_tiling, random_seeds, same_bits, unit_square};

fn l_shape() -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]
}

fn u_shape() -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [2.0, 3.0], [2.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]]
}

fn pieces_of(cells: &[ClippedCell], seed: usize) -> Vec<&ClippedCell> {
    cells.iter().filter(|c| c.seed == seed).collect()
}

#[test]
fn unit_square_100_random_seeds() {
    let sq = unit_square();
    let mut rng = Lcg(20260314);
    let seeds: Vec<[f64; 2]> = (0..100).map(|_| [rng.unit(), rng.unit()]).collect();
    let cells = clipped_voronoi(&seeds, &sq).expect("voronoi");
    assert_eq!(cells.len(), seeds.len());
    for (k, c) in cells.iter().enumerate() {
        assert_eq!(c.seed, k);
        for v in &c.polygon {
            assert!((0.0..=1.0).contains(&v[0]) && (0.0..=1.0).contains(&v[1]), "{v:?}");
        }
    }
    check_tiling(&cells, &seeds, &sq, true);
    let total: f64 = cells.iter().map(|c| c.area).sum();
    assert!((total - 1.0).abs() <= 1e-12, "sum {total}");
    // A planar tiling of 100 convex cells has about 3 neighbours per cell on average at
    // least, and fewer than 6.
    let pairs: usize = cells.iter().map(|c| c.neighbours.len()).sum::<usize>() / 2;
    assert!(pairs > 150 && pairs < 300, "{pairs} neighbour pairs");
    // Deterministic: the same bits again.
    let again = clipped_voronoi(&seeds, &sq).expect("voronoi");
    assert!(same_bits(&cells, &again));
}

#[test]
fn l_shape_cuts_a_cell_in_two() {
    // B = (1.9, 0.9) against A = (1.3, 0.3): B's cell is the half-plane x + y > 2.2, which
    // meets the L in two pieces, one in each arm, each of area 0.32.
    let outline = l_shape();
    let seeds = [[1.3, 0.3], [1.9, 0.9]];
    let cells = clipped_voronoi(&seeds, &outline).expect("voronoi");
    assert_eq!(cells.len(), 3, "{cells:#?}");
    check_tiling(&cells, &seeds, &outline, true);
    let b = pieces_of(&cells, 1);
    assert_eq!(b.len(), 2);
    for p in &b {
        assert!((p.area - 0.32).abs() < 1e-12, "piece area {}", p.area);
        assert_eq!(p.polygon.len(), 3);
        assert_eq!(p.neighbours, vec![0]);
    }
    // Pieces in order of their lowest-then-leftmost vertex: the right arm's comes first.
    // (0.2 up to rounding: 1.3, 0.3, 1.9, 0.9 are not exact doubles.)
    assert_eq!(b[0].polygon[0][0], 2.0);
    assert!((b[0].polygon[0][1] - 0.2).abs() < 1e-12);
    assert!((b[1].polygon[0][0] - 1.0).abs() < 1e-15 && (b[1].polygon[0][1] - 1.2).abs() < 1e-12);
    assert!((cells[0].area - 2.36).abs() < 1e-12);
    assert_eq!(cells[0].neighbours, vec![1, 2]);
    let total: f64 = cells.iter().map(|c| c.area).sum();
    assert!((total - 3.0).abs() <= 3e-12);
}

#[test]
fn u_shape_deep_notch_cuts_a_cell_in_two() {
    // A = (1.5, 0.5) in the base, B = (0.5, 2.5) on top of the left prong: the top of the
    // right prong is nearer B too, so B's cell has two pieces separated by the notch.
    let outline = u_shape();
    let seeds = [[1.5, 0.5], [0.5, 2.5]];
    let cells = clipped_voronoi(&seeds, &outline).expect("voronoi");
    assert_eq!(cells.len(), 3, "{cells:#?}");
    check_tiling(&cells, &seeds, &outline, true);
    let b = pieces_of(&cells, 1);
    assert_eq!(b.len(), 2);
    // B's side of the bisector is y > 1.5 + (x - 1) / 2. Left piece, x in [0, 1]: the
    // integral of 3 - 1.5 - (x - 1) / 2 is 1.75. Right piece, x in [2, 3]: the integral
    // of 1.5 - (x - 1) / 2 is 0.75. All exact in doubles.
    let mut areas: Vec<f64> = b.iter().map(|p| p.area).collect();
    areas.sort_by(f64::total_cmp);
    assert_eq!(areas, vec![0.75, 1.75]);
    // Order: the left piece starts at (0, 1), below the right one's (2, 2).
    assert_eq!(b[0].polygon, vec![[0.0, 1.0], [1.0, 1.5], [1.0, 3.0], [0.0, 3.0]]);
    assert_eq!(b[0].area, 1.75);
    assert_eq!(b[1].polygon, vec![[2.0, 2.0], [3.0, 2.5], [3.0, 3.0], [2.0, 3.0]]);
    assert_eq!(cells[0].area, 7.0 - 2.5);
    let total: f64 = cells.iter().map(|c| c.area).sum();
    assert_eq!(total, 7.0);
    assert_eq!(cells[0].neighbours, vec![1, 2]);
    assert_eq!(cells[1].neighbours, vec![0]);
    assert_eq!(cells[2].neighbours, vec![0]);
}

#[test]
fn pieces_touching_at_the_reflex_vertex_are_separate_cells() {
    // A = (1.25, 0) and B = (2, 0.75), both on the L's boundary: their bisector is
    // x + y = 2, through the reflex vertex (1, 1). B's side meets the L in two triangles
    // that touch at (1, 1) only: two pieces, not neighbours of each other.
    let outline = l_shape();
    let seeds = [[1.25, 0.0], [2.0, 0.75]];
    let cells = clipped_voronoi(&seeds, &outline).expect("voronoi");
    assert_eq!(cells.len(), 3, "{cells:#?}");
    check_tiling(&cells, &seeds, &outline, true);
    assert_eq!(cells[0].area, 2.0);
    assert_eq!(cells[1].polygon, vec![[2.0, 0.0], [2.0, 1.0], [1.0, 1.0]]);
    assert_eq!(cells[2].polygon, vec![[1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]);
    assert_eq!((cells[1].area, cells[2].area), (0.5, 0.5));
    assert_eq!(cells[0].neighbours, vec![1, 2]);
    assert_eq!(cells[1].neighbours, vec![0]);
    assert_eq!(cells[2].neighbours, vec![0]);
}

#[test]
fn cell_edges_on_outline_edges_and_cocircular_seeds() {
    // Seeds on a 0.5 grid in the U: every Voronoi edge lies on a multiple of 0.5, so cell
    // edges overlap the notch's sides, and four cells meet at every grid vertex.
    let outline = u_shape();
    let mut seeds = Vec::new();
    for j in 0..6 {
        for i in 0..6 {
            let p = [0.25 + 0.5 * i as f64, 0.25 + 0.5 * j as f64];
            if !(p[0] > 1.0 && p[0] < 2.0 && p[1] > 1.0) {
                seeds.push(p);
            }
        }
    }
    assert_eq!(seeds.len(), 28);
    let cells = clipped_voronoi(&seeds, &outline).expect("voronoi");
    assert_eq!(cells.len(), 28);
    check_tiling(&cells, &seeds, &outline, true);
    for c in &cells {
        assert_eq!(c.area, 0.25);
        assert_eq!(c.polygon.len(), 4);
        // Grid neighbours only: up to four, never across the notch.
        assert!(c.neighbours.len() <= 4);
        for &j in &c.neighbours {
            let (a, b) = (seeds[c.seed], seeds[cells[j].seed]);
            let d = (a[0] - b[0]).abs() + (a[1] - b[1]).abs();
            assert_eq!(d, 0.5, "{a:?} and {b:?} are not grid neighbours");
        }
    }
    // Seeds (0.75, 1.25) and (2.25, 1.25) face each other across the notch: not neighbours
    // (their cells are 1 apart), and neither is adjacent to anything in the notch.
    let total: usize = cells.iter().map(|c| c.neighbours.len()).sum();
    // 28 cells of a grid: horizontal pairs 6*5 - 2*2 - 2*2 ... counted directly:
    let mut pairs = 0;
    for a in 0..seeds.len() {
        for b in a + 1..seeds.len() {
            let d = (seeds[a][0] - seeds[b][0]).abs() + (seeds[a][1] - seeds[b][1]).abs();
            if d == 0.5 {
                pairs += 1;
            }
        }
    }
    assert_eq!(total, 2 * pairs);
}

#[test]
fn u_shape_many_seeds_more_cells_than_seeds() {
    // Seeds mostly in the base and a few on the prongs' tops: the prong seeds' cells wrap
    // around the notch.
    let outline = u_shape();
    let seeds = [[0.5, 0.5], [1.5, 0.25], [2.5, 0.5], [0.5, 2.9], [1.5, 0.9]];
    let cells = clipped_voronoi(&seeds, &outline).expect("voronoi");
    assert!(cells.len() > seeds.len(), "{} cells", cells.len());
    check_tiling(&cells, &seeds, &outline, true);
}

#[test]
fn one_seed_is_the_whole_outline() {
    let outline = l_shape();
    // Start the outline elsewhere: the output starts at the lowest-then-leftmost vertex.
    let mut rotated = outline.clone();
    rotated.rotate_left(3);
    let cells = clipped_voronoi(&[[0.5, 0.5]], &rotated).expect("voronoi");
    assert_eq!(cells.len(), 1);
    assert_eq!(cells[0].seed, 0);
    assert_eq!(cells[0].polygon, outline);
    assert_eq!(cells[0].area, 3.0);
    assert!(cells[0].neighbours.is_empty());
    // A seed on the outline's boundary is allowed.
    let on_edge = clipped_voronoi(&[[1.0, 0.0]], &unit_square()).expect("voronoi");
    assert_eq!(on_edge[0].area, 1.0);
}

#[test]
fn collinear_seeds_give_strips() {
    let sq = unit_square();
    let seeds = [[0.5, 0.5], [0.25, 0.5], [0.75, 0.5]];
    let cells = clipped_voronoi(&seeds, &sq).expect("voronoi");
    assert_eq!(cells.len(), 3);
    check_tiling(&cells, &seeds, &sq, true);
    assert_eq!(cells[0].polygon, vec![[0.375, 0.0], [0.625, 0.0], [0.625, 1.0], [0.375, 1.0]]);
    assert_eq!(cells[1].polygon, vec![[0.0, 0.0], [0.375, 0.0], [0.375, 1.0], [0.0, 1.0]]);
    assert_eq!(cells[2].polygon, vec![[0.625, 0.0], [1.0, 0.0], [1.0, 1.0], [0.625, 1.0]]);
    assert_eq!(cells.iter().map(|c| c.area).collect::<Vec<_>>(), vec![0.25, 0.375, 0.375]);
    assert_eq!(cells[0].neighbours, vec![1, 2]);
    assert_eq!(cells[1].neighbours, vec![0]);
    assert_eq!(cells[2].neighbours, vec![0]);

    // Two seeds, and collinear seeds on a diagonal.
    let two = clipped_voronoi(&[[0.25, 0.25], [0.75, 0.75]], &sq).expect("voronoi");
    assert_eq!(two.len(), 2);
    assert_eq!(two[0].area, 0.5);
    let diag = [[0.1, 0.1], [0.4, 0.4], [0.9, 0.9], [0.6, 0.6]];
    let cells = clipped_voronoi(&diag, &sq).expect("voronoi");
    assert_eq!(cells.len(), 4);
    check_tiling(&cells, &diag, &sq, true);
    assert_eq!(cells[0].neighbours, vec![1]);
    assert_eq!(cells[1].neighbours, vec![0, 3]);
    assert_eq!(cells[2].neighbours, vec![3]);
    assert_eq!(cells[3].neighbours, vec![1, 2]);
}

#[test]
fn cocircular_grid_corner_contacts_are_not_neighbours() {
    // A 3 x 3 grid: four cells meet at each interior Voronoi vertex; diagonal cells touch
    // at a point only and must not be neighbours.
    let sq = unit_square();
    let mut seeds = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            seeds.push([(2 * i + 1) as f64 / 6.0, (2 * j + 1) as f64 / 6.0]);
        }
    }
    let cells = clipped_voronoi(&seeds, &sq).expect("voronoi");
    assert_eq!(cells.len(), 9);
    check_tiling(&cells, &seeds, &sq, true);
    for c in &cells {
        assert!((c.area - 1.0 / 9.0).abs() < 1e-15);
        assert_eq!(c.polygon.len(), 4);
    }
    assert_eq!(cells[4].neighbours, vec![1, 3, 5, 7]);
    assert_eq!(cells[0].neighbours, vec![1, 3]);
    assert_eq!(cells[8].neighbours, vec![5, 7]);
}

#[test]
fn property_random_seed_sets_in_several_outlines() {
    let tri = vec![[0.0, 0.0], [4.0, 1.0], [1.0, 3.0]];
    let star = {
        // A ten-point star: non-convex with slanted edges.
        let mut v = Vec::new();
        for k in 0..10 {
            let a = std::f64::consts::PI * 2.0 * k as f64 / 10.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.4 };
            v.push([r * a.cos(), r * a.sin()]);
        }
        v
    };
    let comb = vec![
        [0.0, 0.0],
        [5.0, 0.0],
        [5.0, 3.0],
        [4.0, 3.0],
        [4.0, 0.5],
        [3.0, 0.5],
        [3.0, 3.0],
        [2.0, 3.0],
        [2.0, 0.5],
        [1.0, 0.5],
        [1.0, 3.0],
        [0.0, 3.0],
    ];
    let outlines: [(&str, Vec<[f64; 2]>, bool); 5] = [
        ("square", unit_square(), true),
        ("L", l_shape(), true),
        ("U", u_shape(), true),
        ("comb", comb, true),
        ("triangle", tri, false),
    ];
    let mut rng = Lcg(42);
    let mut split_seen = 0;
    for (name, outline, axis) in outlines.iter() {
        for round in 0..6 {
            let count = [1, 2, 3, 7, 20, 60][round];
            let seeds = random_seeds(&mut rng, outline, count);
            let cells = clipped_voronoi(&seeds, outline).unwrap_or_else(|e| panic!("{name} {round}: {e}"));
            check_tiling(&cells, &seeds, outline, *axis);
            if cells.len() > seeds.len() {
                split_seen += 1;
            }
            let again = clipped_voronoi(&seeds, outline).expect("voronoi");
            assert!(same_bits(&cells, &again), "{name} {round}: not deterministic");
        }
    }
    // The star's slanted edges: only the area sum and structure are checked.
    for count in [1, 5, 30] {
        let seeds = random_seeds(&mut rng, &star, count);
        let cells = clipped_voronoi(&seeds, &star).expect("voronoi");
        check_tiling(&cells, &seeds, &star, false);
        if cells.len() > seeds.len() {
            split_seen += 1;
        }
    }
    assert!(split_seen > 0, "no random case cut a cell into pieces");
    assert!(signed_area(&star) > 0.0);
}

/// A random star-shaped polygon around the origin (non-convex, slanted edges), CCW.
fn random_star(rng: &mut Lcg, k: usize) -> Vec<[f64; 2]> {
    (0..k)
        .map(|i| {
            let a = std::f64::consts::TAU * (i as f64 + 0.3 * rng.unit()) / k as f64;
            let r = rng.range(0.2, 1.0);
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

#[test]
fn property_random_star_outlines_with_boundary_seeds() {
    let mut rng = Lcg(99);
    let mut split_rounds = 0;
    for round in 0..60 {
        let outline = random_star(&mut rng, 5 + round % 17);
        assert!(is_simple(&outline) && signed_area(&outline) > 0.0);
        let n = 1 + (rng.next_u64() % 80) as usize;
        let mut seeds = random_seeds(&mut rng, &outline, n);
        // Seeds on the boundary: an outline vertex, and (within rounding of) an edge midpoint.
        if round % 2 == 1 {
            seeds.push(outline[0]);
        }
        let (a, b) = (outline[1], outline[2]);
        let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        if round % 3 == 2 && locate(m, &outline) != Side::Outside {
            seeds.push(m);
        }
        let cells = clipped_voronoi(&seeds, &outline).unwrap_or_else(|e| panic!("round {round}: {e}"));
        check_tiling(&cells, &seeds, &outline, false);
        if cells.len() > seeds.len() {
            split_rounds += 1;
        }
    }
    assert!(split_rounds > 0, "no round cut a cell into pieces");
}
