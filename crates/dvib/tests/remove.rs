//! Removing cells (an excavation) is the inverse of calibration: the model that remains equals,
//! bit for bit, the model calibrated from the remaining cells alone.

use dvib::calibrate::{CellSpec, MaterialConstants, Rule, calibrate};
use dvib::remove::remove_cells;
use dvib::{BondKind, Model};
use math::Point;

/// A grid of `nx` x `ny` unit squares, each cut into two triangles; rows below `interface`
/// are material 0, the others material 1 (two zones meeting on the line y = interface). The
/// nodes right of x = `block_x` are block 1, the others block 0.
fn grid(nx: usize, ny: usize, interface: usize, block_x: f64) -> (Vec<Point>, Vec<i64>, Vec<CellSpec>) {
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let points: Vec<Point> = (0..=ny).flat_map(|j| (0..=nx).map(move |i| Point::new(i as f64, j as f64))).collect();
    let block = points.iter().map(|p| if p[0] > block_x { 1 } else { 0 }).collect();
    let mut cells = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let material = if j < interface { 0 } else { 1 };
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            for nodes in [vec![a, b, c], vec![a, c, d]] {
                cells.push(CellSpec { tag: cells.len() + 1, nodes, body: 0, material });
            }
        }
    }
    (points, block, cells)
}

/// Two materials whose laws differ (different law keys), so bonds on their interface do not
/// merge: the pair carries one bond per material.
fn materials() -> Vec<MaterialConstants> {
    vec![
        MaterialConstants { density: 1400.0, e_intra: 5e9, e_inter: Some(3e9), law_key: [0, 0] },
        MaterialConstants { density: 2500.0, e_intra: 20e9, e_inter: Some(15e9), law_key: [1, 1] },
    ]
}

fn build(points: &[Point], block: &[i64], cells: &[CellSpec], rule: Rule) -> Model {
    let tags = (1..=points.len()).collect();
    calibrate(points, tags, block.to_vec(), cells, &materials(), 3.2, 1.0, rule).unwrap().0
}

/// The model calibrated from `cells` alone, restricted to the nodes they hold.
fn alone(points: &[Point], block: &[i64], cells: &[CellSpec], rule: Rule) -> Model {
    let m = build(points, block, cells, rule);
    let mut used = vec![false; points.len()];
    cells.iter().flat_map(|c| &c.nodes).for_each(|&i| used[i] = true);
    let keep: Vec<usize> = (0..points.len()).filter(|&i| used[i]).collect();
    let mut new = vec![usize::MAX; points.len()];
    keep.iter().enumerate().for_each(|(k, &i)| new[i] = k);
    Model {
        node_tags: keep.iter().map(|&i| m.node_tags[i]).collect(),
        nodes: keep.iter().map(|&i| m.nodes[i]).collect(),
        mass: keep.iter().map(|&i| m.mass[i]).collect(),
        body: keep.iter().map(|&i| m.body[i]).collect(),
        block: keep.iter().map(|&i| m.block[i]).collect(),
        cells: m
            .cells
            .into_iter()
            .map(|mut c| {
                c.nodes.iter_mut().for_each(|i| *i = new[*i]);
                c
            })
            .collect(),
        bonds: m
            .bonds
            .into_iter()
            .map(|mut b| {
                b.nodes = [new[b.nodes[0]], new[b.nodes[1]]];
                b
            })
            .collect(),
    }
}

/// The paper's tunnel in miniature: an opening whose floor and roof lie exactly on the zone
/// interfaces (here its floor on y = 3, the coal's lower interface), under both inter-block
/// rules. Regression (issue 11): the excavation indexed bonds by (node pair, kind) only, so
/// on the interface it took the removed coal cells' shares from the floor material's bond and
/// left the coal bond with its full stiffness and the coal's law.
#[test]
fn an_excavation_on_a_zone_interface_leaves_the_model_of_the_remaining_cells() {
    for rule in [Rule::Bond, Rule::Cell] {
        let (points, block, cells) = grid(8, 6, 3, 4.5);
        let full = build(&points, &block, &cells, rule);
        // The interface carries two unmerged bonds per pair: one of each material.
        let on_interface =
            full.bonds.iter().filter(|b| points[b.nodes[0]][1] == 3.0 && points[b.nodes[1]][1] == 3.0).count();
        assert_eq!(on_interface, 2 * 8, "{rule:?}: two bonds per interface edge");
        // The opening: the material-1 cells with centroid in [0, 3] x [3, 5].
        let keep: Vec<bool> = cells
            .iter()
            .map(|c| {
                let g = c.nodes.iter().fold([0.0, 0.0], |a, &i| [a[0] + points[i][0] / 3.0, a[1] + points[i][1] / 3.0]);
                !(g[0] < 3.0 && g[1] > 3.0 && g[1] < 5.0)
            })
            .collect();
        let removed = keep.iter().filter(|k| !**k).count();
        assert_eq!(removed, 12);
        let r = remove_cells(&full, &keep, &materials(), 3.2, rule).unwrap();
        let remaining: Vec<CellSpec> = cells.iter().zip(&keep).filter(|(_, k)| **k).map(|(c, _)| c.clone()).collect();
        let expected = alone(&points, &block, &remaining, rule);
        // Bit for bit: the same bonds (stiffness, owner, material, kind), masses and cells.
        assert_eq!(r.model.bonds.len(), expected.bonds.len(), "{rule:?}");
        for (a, b) in r.model.bonds.iter().zip(&expected.bonds) {
            assert_eq!(a, b, "{rule:?}");
        }
        assert_eq!(r.model, expected, "{rule:?}");
        assert_eq!(r.removed[0], removed);
        assert_eq!(r.removed[1], full.bonds.len() - expected.bonds.len());
        // Each remaining bond came from an old bond of the same nodes, kind and law.
        for (b, &old) in r.model.bonds.iter().zip(&r.bond_of) {
            let o = &full.bonds[old];
            assert_eq!([r.node_of[b.nodes[0]], r.node_of[b.nodes[1]]], o.nodes);
            assert_eq!((b.kind, materials()[b.material].law_key), (o.kind, materials()[o.material].law_key));
        }
        // On the opening's floor the floor-material bonds keep their full stiffness, and the
        // coal (material 1) bonds of the removed cells are gone.
        let floor: Vec<_> = r
            .model
            .bonds
            .iter()
            .filter(|b| {
                let (p, q) = (r.model.nodes[b.nodes[0]], r.model.nodes[b.nodes[1]]);
                p[1] == 3.0 && q[1] == 3.0 && p[0].max(q[0]) <= 3.0
            })
            .collect();
        assert!(!floor.is_empty() && floor.iter().all(|b| b.material == 0), "{rule:?}");
        let intra = floor.iter().filter(|b| b.kind == BondKind::Intra).count();
        assert!(intra > 0, "{rule:?}");
    }
}

/// Removing nothing changes nothing; removing everything leaves an empty model.
#[test]
fn removing_nothing_or_everything() {
    let (points, block, cells) = grid(3, 3, 1, 1.5);
    let full = build(&points, &block, &cells, Rule::Bond);
    let r = remove_cells(&full, &vec![true; cells.len()], &materials(), 3.2, Rule::Bond).unwrap();
    assert_eq!(r.model, full);
    assert_eq!(r.removed, [0, 0, 0]);
    let r = remove_cells(&full, &vec![false; cells.len()], &materials(), 3.2, Rule::Bond).unwrap();
    assert!(r.model.nodes.is_empty() && r.model.bonds.is_empty() && r.model.cells.is_empty());
    assert_eq!(r.removed, [cells.len(), full.bonds.len(), points.len()]);
}

/// Calibration constants other than the model's are caught, not applied: another rule (a
/// removed cell holds a bond the model lacks), another modulus (the cells' shares do not add
/// up to the model's stiffness).
#[test]
fn removal_with_other_constants_is_an_error() {
    let (points, block, cells) = grid(3, 3, 1, 1.5);
    let full = build(&points, &block, &cells, Rule::Bond);
    let mut keep = vec![true; cells.len()];
    keep[2] = false; // a cell cut by the block boundary x = 1.5
    let e = remove_cells(&full, &keep, &materials(), 3.2, Rule::Cell).unwrap_err();
    assert!(e.to_string().contains("which the model does not have"), "{e}");
    let mut other = materials();
    other[0].e_intra *= 1.01;
    let e = remove_cells(&full, &keep, &other, 3.2, Rule::Bond).unwrap_err();
    assert!(e.to_string().contains("but its cells give"), "{e}");
}
