//! What moved into the opening an excavation left (docs/physics.md, section 6.7): the rock whose
//! nodes lie inside it at a frame, and how far its rim converged.
//!
//! # The opening is the hole the removed cells leave
//! The excavation removes whole cells (their centroid inside the polygon), so the hole is the
//! union of the removed cells, not the polygon: where the mesh does not follow the polygon's
//! edges, remaining nodes sit inside the polygon at rest (the tunnel's rib has nodes 0.1 m
//! inside it). Its outline is the edges held by one removed cell; the **rim** is the part of
//! it that the remaining cells share (the walls), the rest lies on the model's outer boundary.
//!
//! # Positions since the excavation
//! A node's position is `X + u - u0`, `u0` its displacement at the excavation (the first frame
//! of the dynamic run): the static stage moved the rim by millimetres before the hole was cut,
//! and measured from `X + u` alone the rim would start inside the hole.
//!
//! # What counts
//! A node counts when it lies inside the hole and more than a tolerance away from the rim, so
//! that the rim nodes at rest, and a node moved exactly onto a wall, do not count. Nodes of the
//! outer boundary (the tunnel's symmetry plane) count once they are inside: no wall is there.

use crate::FragmentError;
use dvib::Model;
use math::{Point, Vector};
use std::collections::HashMap;

/// A node of the rim and its unit normal into the hole.
#[derive(Debug, Clone, PartialEq)]
pub struct RimNode {
    /// Node index in the remaining model.
    pub node: usize,
    /// Unit normal into the hole: the normalised sum of the inward normals of its rim edges.
    pub normal: Vector,
}

/// The hole an excavation left, in reference positions (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// The hole's outline: every edge held by one removed cell, `(a, b, rim)`, `rim` when a
    /// remaining cell holds it too (a wall), not when it lies on the model's outer boundary.
    pub outline: Vec<(Point, Point, bool)>,
    /// The rim nodes, ascending.
    pub rim: Vec<RimNode>,
    /// Reference area of the removed cells (m^2).
    pub area: f64,
}

/// The opening at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Fill {
    /// The nodes inside the hole (remaining model indices, ascending).
    pub nodes: Vec<usize>,
    /// Their lumped mass (kg).
    pub mass: f64,
    /// Their mass per material index, from the shares `rho V_c / N_c` of their cells.
    pub mass_by_material: Vec<f64>,
    /// The reference area their cells' shares make, over the hole's area: the fraction of
    /// the hole the rock inside would fill at its density (an estimate: a node carries the
    /// whole share of its cells even when part of them is still outside).
    pub fill_fraction: f64,
    /// How far each rim node moved into the hole, in the order of [`Opening::rim`].
    pub rim: Vec<Convergence>,
}

impl Fill {
    /// The rim node that moved furthest into the hole (the first of equals), if there is a rim.
    pub fn convergence(&self) -> Option<&Convergence> {
        largest(&self.rim)
    }
}

/// The convergence that moved furthest into the hole (the first of equals), if any.
pub fn largest<'a>(c: impl IntoIterator<Item = &'a Convergence>) -> Option<&'a Convergence> {
    c.into_iter().fold(None, |best: Option<&Convergence>, x| match best {
        Some(b) if b.value >= x.value => best,
        _ => Some(x),
    })
}

/// How far a rim node moved into the hole.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// Node index in the remaining model.
    pub node: usize,
    /// Its displacement since the excavation along its normal into the hole (m): the roof's
    /// sag, a rib's squeeze, the floor's heave; negative when it moved away.
    pub value: f64,
    /// Its reference position (m).
    pub position: Point,
    /// Its displacement since the excavation (m).
    pub displacement: Vector,
    /// Its unit normal into the hole.
    pub normal: Vector,
}

/// A node within this fraction of the hole's size from the rim is on it.
pub const RIM_TOLERANCE: f64 = 1e-9;

impl Opening {
    /// The hole that removing the cells with a false `keep` flag leaves in `model` (the whole
    /// model); `node_of`: per node of the remaining model, its index in `model`
    /// ([`dvib::remove::Removal::node_of`]).
    pub fn new(model: &Model, keep: &[bool], node_of: &[usize]) -> Result<Opening, FragmentError> {
        if keep.len() != model.cells.len() {
            return Err(FragmentError::Size { what: "the keep flags", got: keep.len(), want: model.cells.len() });
        }
        let mut new_index = vec![usize::MAX; model.nodes.len()];
        for (k, &i) in node_of.iter().enumerate() {
            match new_index.get_mut(i) {
                Some(slot) => *slot = k,
                None => return Err(FragmentError::Size { what: "a node map entry", got: i, want: model.nodes.len() }),
            }
        }
        // Per edge: the removed cells holding it (and the last one's centroid), the kept ones.
        let mut edges: HashMap<[usize; 2], (usize, Point, usize)> = HashMap::new();
        let mut order: Vec<[usize; 2]> = Vec::new();
        let mut area = 0.0;
        for (c, &kept) in model.cells.iter().zip(keep) {
            let k = c.nodes.len();
            let centre = Point::from(c.nodes.iter().map(|&i| model.nodes[i].coords).sum::<Vector>() / k as f64);
            if !kept {
                area += dvib::calibrate::polygon_area(&model.nodes, &c.nodes).abs();
            }
            for j in 0..k {
                let (a, b) = (c.nodes[j], c.nodes[(j + 1) % k]);
                let key = [a.min(b), a.max(b)];
                let e = edges.entry(key).or_insert_with(|| {
                    order.push(key);
                    (0, centre, 0)
                });
                if kept {
                    e.2 += 1;
                } else {
                    e.0 += 1;
                    e.1 = centre;
                }
            }
        }
        let mut outline = Vec::new();
        let mut normal: HashMap<usize, Vector> = HashMap::new();
        for key in order {
            let (removed, centre, kept) = edges[&key];
            if removed != 1 {
                continue;
            }
            let (a, b) = (model.nodes[key[0]], model.nodes[key[1]]);
            outline.push((a, b, kept > 0));
            if kept == 0 {
                continue;
            }
            let t = b - a;
            let mut n = Vector::new(-t.y, t.x) / t.norm();
            if n.dot(&(centre - a)) < 0.0 {
                n = -n;
            }
            for i in key {
                *normal.entry(i).or_insert_with(Vector::zeros) += n;
            }
        }
        let mut rim: Vec<RimNode> = normal
            .into_iter()
            .filter(|(i, _)| new_index[*i] != usize::MAX)
            .map(|(i, n)| RimNode { node: new_index[i], normal: n.try_normalize(0.0).unwrap_or(n) })
            .collect();
        rim.sort_by_key(|r| r.node);
        Ok(Opening { outline, rim, area })
    }

    /// The length scale of the hole: the larger side of the outline's bounding box (m).
    pub fn size(&self) -> f64 {
        let (lo, hi) = self.bounds();
        (hi.x - lo.x).max(hi.y - lo.y)
    }

    /// The outline's bounding box `(lo, hi)` (m).
    pub fn bounds(&self) -> (Point, Point) {
        let (mut lo, mut hi) =
            (Point::new(f64::INFINITY, f64::INFINITY), Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        for p in self.outline.iter().flat_map(|(a, b, _)| [a, b]) {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        (lo, hi)
    }

    /// Whether `p` lies inside the hole, more than `tol` (m) from the rim.
    pub fn contains(&self, p: Point, tol: f64) -> bool {
        let mut inside = false;
        for (a, b, _) in &self.outline {
            if (a.y > p.y) != (b.y > p.y) && a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) > p.x {
                inside = !inside;
            }
        }
        inside && self.outline.iter().filter(|e| e.2).all(|(a, b, _)| distance_to_segment(p, *a, *b) > tol)
    }

    /// The opening at a frame of the remaining model: `displacement` and `origin` (the
    /// displacement at the excavation) per node (m), `density` per material index (kg/m^3).
    pub fn fill(
        &self,
        model: &Model,
        displacement: &[Vector],
        origin: &[Vector],
        density: &[f64],
    ) -> Result<Fill, FragmentError> {
        let n = model.nodes.len();
        for (what, v) in [("the displacement", displacement), ("the displacement at the excavation", origin)] {
            if v.len() != n {
                return Err(FragmentError::Size { what, got: v.len(), want: n });
            }
        }
        if let Some(r) = self.rim.iter().find(|r| r.node >= n) {
            return Err(FragmentError::Size { what: "a rim node index", got: r.node, want: n });
        }
        let tol = RIM_TOLERANCE * self.size();
        let moved = |i: usize| displacement[i] - origin[i];
        let nodes: Vec<usize> = (0..n).filter(|&i| self.contains(model.nodes[i] + moved(i), tol)).collect();
        let mut inside = vec![false; n];
        for &i in &nodes {
            inside[i] = true;
        }
        let area = crate::node_areas(model);
        let mut mass_by_material = vec![0.0; density.len()];
        for c in model.cells.iter() {
            let share = dvib::calibrate::node_mass_share(
                *density.get(c.material).ok_or(FragmentError::Size {
                    what: "the densities",
                    got: density.len(),
                    want: c.material + 1,
                })?,
                c.volume,
                c.nodes.len(),
            );
            mass_by_material[c.material] += share * c.nodes.iter().filter(|&&i| inside[i]).count() as f64;
        }
        let rim = self
            .rim
            .iter()
            .map(|r| Convergence {
                node: r.node,
                // + 0 turns a -0 (a still node) into 0.
                value: moved(r.node).dot(&r.normal) + 0.0,
                position: model.nodes[r.node],
                displacement: moved(r.node),
                normal: r.normal,
            })
            .collect();
        Ok(Fill {
            // Folded from +0: an empty f64 sum is -0, which the report would print.
            mass: nodes.iter().fold(0.0, |s, &i| s + model.mass[i]),
            fill_fraction: nodes.iter().fold(0.0, |s, &i| s + area[i]) / self.area,
            mass_by_material,
            nodes,
            rim,
        })
    }
}

/// Distance (m) from `p` to the segment `ab`.
fn distance_to_segment(p: Point, a: Point, b: Point) -> f64 {
    let t = b - a;
    let s = if t.norm_squared() > 0.0 { ((p - a).dot(&t) / t.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + s * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use dvib::Cell;

    const DENSITY: [f64; 2] = [1000.0, 2000.0];

    /// A 4 x 4 grid of unit squares (1 m thick), node `(i, j)` at index `5 j + i`; the cells
    /// of the top half (`y >= 2`) are of material 1, the others of material 0.
    fn grid() -> Model {
        let n = |i: usize, j: usize| 5 * j + i;
        let nodes = (0..25).map(|k| Point::new((k % 5) as f64, (k / 5) as f64)).collect();
        let mut cells = Vec::new();
        for j in 0..4 {
            for i in 0..4 {
                let nodes = vec![n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)];
                cells.push(Cell {
                    tag: cells.len() + 1,
                    nodes: nodes.into(),
                    body: 0,
                    material: (j >= 2) as usize,
                    volume: 1.0,
                });
            }
        }
        Model {
            node_tags: (1..=25).collect(),
            nodes,
            mass: vec![0.0; 25],
            body: vec![0; 25],
            block: vec![0; 25],
            cells,
            bonds: vec![],
        }
    }

    /// The grid without the cells `(i, j)` listed, as an excavation leaves it: the nodes of the
    /// remaining cells, masses lumped from them. Returns the whole grid, the keep flags, the
    /// remaining model and its node map.
    fn excavated(removed: &[(usize, usize)]) -> (Model, Vec<bool>, Model, Vec<usize>) {
        let whole = grid();
        let keep: Vec<bool> = (0..16).map(|c| !removed.contains(&(c % 4, c / 4))).collect();
        let mut mass = [0.0; 25];
        let mut used = [false; 25];
        for (c, _) in whole.cells.iter().zip(&keep).filter(|(_, k)| **k) {
            for &i in &c.nodes {
                mass[i] += DENSITY[c.material] * c.volume / 4.0;
                used[i] = true;
            }
        }
        let node_of: Vec<usize> = (0..25).filter(|&i| used[i]).collect();
        let mut new = [usize::MAX; 25];
        for (k, &i) in node_of.iter().enumerate() {
            new[i] = k;
        }
        let cells = whole
            .cells
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(c, _)| Cell { nodes: c.nodes.iter().map(|&i| new[i]).collect(), ..c.clone() })
            .collect();
        let rest = Model {
            node_tags: node_of.iter().map(|&i| whole.node_tags[i]).collect(),
            nodes: node_of.iter().map(|&i| whole.nodes[i]).collect(),
            mass: node_of.iter().map(|&i| mass[i]).collect(),
            body: vec![0; node_of.len()],
            block: vec![0; node_of.len()],
            cells,
            bonds: vec![],
        };
        (whole, keep, rest, node_of)
    }

    /// The remaining model's index of grid node `(i, j)`.
    fn at(node_of: &[usize], i: usize, j: usize) -> usize {
        node_of.iter().position(|&k| k == 5 * j + i).unwrap()
    }

    /// The central 2 x 2 cells removed: the square opening `[1, 3] x [1, 3]`.
    fn square_hole() -> (Opening, Model, Vec<usize>) {
        let (whole, keep, rest, node_of) = excavated(&[(1, 1), (2, 1), (1, 2), (2, 2)]);
        (Opening::new(&whole, &keep, &node_of).unwrap(), rest, node_of)
    }

    #[test]
    fn the_square_hole_has_its_outline_rim_and_normals() {
        let (o, rest, node_of) = square_hole();
        assert_eq!(rest.nodes.len(), 24, "the centre node goes with its cells");
        assert_eq!(o.area, 4.0);
        assert_eq!(o.outline.len(), 8);
        assert!(o.outline.iter().all(|e| e.2), "every edge of an inner hole is a wall");
        assert_eq!(o.bounds(), (Point::new(1.0, 1.0), Point::new(3.0, 3.0)));
        assert_eq!(o.rim.len(), 8);
        let normal = |i, j| o.rim.iter().find(|r| r.node == at(&node_of, i, j)).unwrap().normal;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert_eq!(normal(2, 3), Vector::new(0.0, -1.0), "the roof's normal points down");
        assert_eq!(normal(3, 2), Vector::new(-1.0, 0.0));
        assert_eq!(normal(2, 1), Vector::new(0.0, 1.0));
        assert!((normal(1, 1) - Vector::new(h, h)).norm() < 1e-15, "a corner's is the mean of its walls'");
        assert!((normal(3, 3) - Vector::new(-h, -h)).norm() < 1e-15);
    }

    #[test]
    fn at_rest_nothing_is_inside_and_the_rim_has_not_moved() {
        let (o, rest, _) = square_hole();
        let zero = vec![Vector::zeros(); rest.nodes.len()];
        let f = o.fill(&rest, &zero, &zero, &DENSITY).unwrap();
        assert!(f.nodes.is_empty());
        assert_eq!((f.mass, f.fill_fraction, f.mass_by_material.clone()), (0.0, 0.0, vec![0.0, 0.0]));
        assert!(f.mass.is_sign_positive() && f.fill_fraction.is_sign_positive(), "+0, not -0");
        assert_eq!(f.convergence().unwrap().value, 0.0);
        // A static shift before the excavation (the origin) moves nothing into the hole.
        let shift = vec![Vector::new(0.01, -0.02); rest.nodes.len()];
        let f = o.fill(&rest, &shift, &shift, &DENSITY).unwrap();
        assert!(f.nodes.is_empty());
        assert_eq!(f.convergence().unwrap().value, 0.0);
        // Measured from the reference instead, the shift puts the left wall's nodes and the roof's
        // inside (what the origin is for).
        let f = o.fill(&rest, &shift, &zero, &DENSITY).unwrap();
        assert_eq!(f.nodes.len(), 3, "the nodes (1, 2), (1, 3) and (2, 3)");
    }

    #[test]
    fn moved_nodes_count_by_hand() {
        let (o, rest, node_of) = square_hole();
        let origin = vec![Vector::new(0.003, -0.004); rest.nodes.len()];
        let mut u = origin.clone();
        // The roof's middle node sags 0.5 m: it carries a quarter of two material-1 cells.
        let roof = at(&node_of, 2, 3);
        u[roof] += Vector::new(0.0, -0.5);
        // The far corner node lands in the hole's middle: a quarter of one material-0 cell.
        let far = at(&node_of, 0, 0);
        u[far] += Vector::new(2.0, 2.0);
        // On a wall exactly: the right wall's neighbour moved onto it, and the left wall's
        // node sliding along it.
        u[at(&node_of, 4, 2)] += Vector::new(-1.0, 0.5);
        u[at(&node_of, 1, 2)] += Vector::new(0.0, 0.3);
        // A rim node pulled back out of the hole.
        u[at(&node_of, 2, 1)] += Vector::new(0.0, -0.2);
        let f = o.fill(&rest, &u, &origin, &DENSITY).unwrap();
        let mut want = vec![roof, far];
        want.sort();
        assert_eq!(f.nodes, want);
        assert_eq!(rest.mass[roof], 1000.0);
        assert_eq!(rest.mass[far], 250.0);
        assert_eq!(f.mass, 1250.0);
        assert_eq!(f.mass_by_material, vec![250.0, 1000.0]);
        // Reference areas 2 / 4 and 1 / 4 m^2 of a 4 m^2 hole.
        assert_eq!(f.fill_fraction, 0.75 / 4.0);
        let c = f.convergence().unwrap();
        assert_eq!((c.node, c.position, c.normal), (roof, Point::new(2.0, 3.0), Vector::new(0.0, -1.0)));
        assert!((c.value - 0.5).abs() < 1e-15 && (c.displacement - Vector::new(0.0, -0.5)).norm() < 1e-15);
        // Just inside the tolerance of a wall: out; just past it: in.
        let tol = RIM_TOLERANCE * o.size();
        let mut u = origin.clone();
        u[roof] += Vector::new(0.0, -0.5 * tol);
        assert!(o.fill(&rest, &u, &origin, &DENSITY).unwrap().nodes.is_empty());
        u[roof] = origin[roof] + Vector::new(0.0, -1e3 * tol);
        assert_eq!(o.fill(&rest, &u, &origin, &DENSITY).unwrap().nodes, vec![roof]);
    }

    #[test]
    fn a_hole_on_the_outer_boundary_has_no_wall_there() {
        // The two left cells of the middle rows: the opening [0, 1] x [1, 3] on the side x = 0.
        let (whole, keep, rest, node_of) = excavated(&[(0, 1), (0, 2)]);
        let o = Opening::new(&whole, &keep, &node_of).unwrap();
        assert_eq!((o.outline.len(), o.outline.iter().filter(|e| e.2).count()), (6, 4));
        assert_eq!(rest.nodes.len(), 24, "the node (0, 2) goes");
        // The roof's node on the boundary sags along it: inside, no wall there.
        let corner = at(&node_of, 0, 3);
        let mut u = vec![Vector::zeros(); rest.nodes.len()];
        u[corner] = Vector::new(0.0, -0.5);
        let f = o.fill(&rest, &u, &vec![Vector::zeros(); rest.nodes.len()], &DENSITY).unwrap();
        assert_eq!(f.nodes, vec![corner]);
        assert_eq!(f.mass, 500.0, "a quarter of one material-1 cell");
        let c = f.convergence().unwrap();
        assert_eq!((c.node, c.value, c.normal), (corner, 0.5, Vector::new(0.0, -1.0)));
    }

    #[test]
    fn inputs_of_another_model_are_refused() {
        let (o, rest, _) = square_hole();
        let zero = vec![Vector::zeros(); rest.nodes.len()];
        assert!(matches!(o.fill(&rest, &zero[1..], &zero, &DENSITY), Err(FragmentError::Size { .. })));
        assert!(matches!(o.fill(&rest, &zero, &zero, &DENSITY[..1]), Err(FragmentError::Size { .. })));
        let whole = grid();
        assert!(Opening::new(&whole, &[true; 3], &[0]).is_err());
    }
}
