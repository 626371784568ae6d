//! Which pieces the size statistics count (docs/physics.md, section 6.5). Every piece of a
//! frame (a [`Fragment`] of [`crate::fragmentation`]) gets one [`Role`], so the masses of the
//! roles add up to the model's mass. In order of precedence:
//!
//! 1. **Unblocked**: a piece that holds no node of a Voronoi block, i.e. a piece of a body
//!    without blocks (the flyer of the impact scene). Left out unless the caller asks for
//!    such bodies (`include_unblocked`); then they are treated like any other body.
//! 2. **Loose**: a piece that holds no whole cell (no cell has all its nodes in it): a node
//!    alone or a sliver of a few nodes. Its size is below the mesh's resolution, so it would
//!    only add a spike of meaningless sizes at the fine end.
//! 3. **Host**: what is left of a body rather than broken off it. The pieces of a body that
//!    its supports hold, i.e. whose fixed components leave the piece no rigid-body motion
//!    (two translations and the rotation in 2D); a piece on a roller alone (a symmetry plane)
//!    can still slide off and is not held. A body none of whose pieces is held (no supports,
//!    or rollers it slides on) has as host the piece holding more than half its mass, if any.
//! 4. **Counted**: everything else, the fragments of the size distribution.

use crate::{FragmentError, Fragmentation};
use dvib::{FixedDof, Model};
use math::{DIM, Point, Vector};

/// A host without supports holds more than this share of its body's mass.
pub const HOST_SHARE: f64 = 0.5;

/// A piece is held when the determinant of its normalised constraint matrix exceeds this
/// times the cube of the matrix's mean diagonal: a rank-2 matrix gives round-off (~1e-16), a
/// held piece 0.1 or so.
const HELD_TOLERANCE: f64 = 1e-9;

/// What a piece is to the size statistics (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// A fragment of the size distribution.
    Counted = 0,
    /// What is left of a body: held by its supports, or without, more than half its mass.
    Host = 1,
    /// A piece of a body without Voronoi blocks, left out unless asked for.
    Unblocked = 2,
    /// A piece holding no whole cell.
    Loose = 3,
}

impl Role {
    /// The roles in the order the reports list them (their discriminants).
    pub const ALL: [Role; 4] = [Role::Counted, Role::Host, Role::Unblocked, Role::Loose];

    /// The name the reports write.
    pub fn name(self) -> &'static str {
        match self {
            Role::Counted => "counted",
            Role::Host => "host",
            Role::Unblocked => "unblocked",
            Role::Loose => "loose",
        }
    }
}

/// A number of pieces and their mass (kg).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Tally {
    pub count: usize,
    pub mass: f64,
}

/// The role of every piece of a frame and what each role holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Census {
    /// Role per fragment id.
    pub role: Vec<Role>,
    /// Pieces and mass per role, in the order of [`Role::ALL`].
    pub tally: [Tally; 4],
}

impl Census {
    /// Pieces and mass of one role.
    pub fn of(&self, role: Role) -> Tally {
        self.tally[role as usize]
    }

    /// The `(size, mass)` of the counted pieces, the input of
    /// [`crate::distribution::passing_curve`].
    pub fn counted_pieces(&self, frag: &Fragmentation) -> Vec<(f64, f64)> {
        frag.fragments.iter().filter(|f| self.role[f.id] == Role::Counted).map(|f| (f.size, f.mass)).collect()
    }
}

/// The roles of the pieces of `frag` (see the module documentation). `fixed`: the model's
/// supports (the dynamic stage's fixed components); `include_unblocked`: treat bodies without
/// blocks like the others instead of leaving them out.
pub fn census(
    model: &Model,
    frag: &Fragmentation,
    fixed: &[FixedDof],
    include_unblocked: bool,
) -> Result<Census, FragmentError> {
    let n = model.nodes.len();
    if frag.label.len() != n {
        return Err(FragmentError::Size { what: "the fragment labels", got: frag.label.len(), want: n });
    }
    if let Some(d) = fixed.iter().find(|d| d.node >= n || d.component >= DIM) {
        return Err(FragmentError::Fixed { node: d.node, component: d.component, nodes: n });
    }
    let count = frag.fragments.len();
    let mut whole_cell = vec![false; count];
    for c in &model.cells {
        if let Some(f) = frag.cell_fragment(&c.nodes) {
            whole_cell[f] = true;
        }
    }
    let held = held_pieces(model, &frag.label, count, fixed);
    let bodies = model.body.iter().max().map_or(0, |b| b + 1);
    let mut body_mass = vec![0.0; bodies];
    for (b, m) in model.body.iter().zip(&model.mass) {
        body_mass[*b] += m;
    }
    let body_of = |f: &crate::Fragment| model.body[f.lowest_node];

    let mut role = vec![Role::Counted; count];
    for f in &frag.fragments {
        role[f.id] = if f.blocks.is_empty() && !include_unblocked {
            Role::Unblocked
        } else if !whole_cell[f.id] {
            Role::Loose
        } else {
            Role::Counted
        };
    }
    // Hosts among the pieces still counted: the held ones, else the body's majority piece.
    let mut has_held = vec![false; bodies];
    for f in &frag.fragments {
        if role[f.id] == Role::Counted && held[f.id] {
            role[f.id] = Role::Host;
            has_held[body_of(f)] = true;
        }
    }
    for f in &frag.fragments {
        let b = body_of(f);
        if role[f.id] == Role::Counted && !has_held[b] && f.mass > HOST_SHARE * body_mass[b] {
            role[f.id] = Role::Host;
        }
    }

    let mut tally = [Tally::default(); 4];
    for f in &frag.fragments {
        let t = &mut tally[role[f.id] as usize];
        t.count += 1;
        t.mass += f.mass;
    }
    Ok(Census { role, tally })
}

/// Whether the supports hold each piece: whether its fixed components, as constraints on a
/// rigid motion `v(p) = t + w ez x (p - c)`, leave only `(t, w) = 0`, i.e. whether their
/// constraint rows have rank 3. The rows are written about the centre `c` of the piece's
/// fixed nodes and in units of their extent, so that the test does not depend on the model's
/// size or position.
fn held_pieces(model: &Model, label: &[usize], count: usize, fixed: &[FixedDof]) -> Vec<bool> {
    let mut sum = vec![Vector::zeros(); count];
    let mut k = vec![0usize; count];
    for d in fixed {
        sum[label[d.node]] += model.nodes[d.node].coords;
        k[label[d.node]] += 1;
    }
    let centre: Vec<Point> =
        sum.iter().zip(&k).map(|(s, &k)| Point::from(if k > 0 { s / k as f64 } else { *s })).collect();
    let mut extent = vec![0.0f64; count];
    for d in fixed {
        let f = label[d.node];
        extent[f] = extent[f].max((model.nodes[d.node] - centre[f]).norm());
    }
    let mut gram = vec![[[0.0f64; 3]; 3]; count];
    for d in fixed {
        let f = label[d.node];
        if extent[f] == 0.0 {
            continue; // one point: a pin at most, the piece can turn about it
        }
        let r = (model.nodes[d.node] - centre[f]) / extent[f];
        // Component x of the rigid motion at r is t_x - w r_y, component y is t_y + w r_x.
        let row = if d.component == 0 { [1.0, 0.0, -r.y] } else { [0.0, 1.0, r.x] };
        for (i, gi) in gram[f].iter_mut().enumerate() {
            for (j, g) in gi.iter_mut().enumerate() {
                *g += row[i] * row[j];
            }
        }
    }
    gram.iter()
        .map(|g| {
            let mean = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
            let det = g[0][0] * (g[1][1] * g[2][2] - g[1][2] * g[2][1])
                - g[0][1] * (g[1][0] * g[2][2] - g[1][2] * g[2][0])
                + g[0][2] * (g[1][0] * g[2][1] - g[1][1] * g[2][0]);
            mean > 0.0 && det > HELD_TOLERANCE * mean.powi(3)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distribution::passing_curve;
    use dvib::{Bond, BondKind, Cell};

    /// Adds a square of side `s` with its lower left corner at `(x, y)`: one quad cell, four
    /// nodes of `s^2 / 4` kg (density 1, thickness 1), its edges and a diagonal as bonds.
    /// Returns its nodes, counter-clockwise from the lower left.
    fn square(m: &mut Model, (x, y): (f64, f64), s: f64, body: usize, block: i64) -> [usize; 4] {
        let k = m.nodes.len();
        for (dx, dy) in [(0.0, 0.0), (s, 0.0), (s, s), (0.0, s)] {
            m.node_tags.push(m.nodes.len() + 1);
            m.nodes.push(Point::new(x + dx, y + dy));
            m.mass.push(s * s / 4.0);
            m.body.push(body);
            m.block.push(block);
        }
        let tag = m.cells.len() + 1;
        m.cells.push(Cell { tag, nodes: vec![k, k + 1, k + 2, k + 3].into(), body, material: 0, volume: s * s });
        for (i, j) in [(0, 1), (1, 2), (2, 3), (0, 3), (0, 2)] {
            m.bonds.push(Bond {
                nodes: [k + i, k + j],
                kind: BondKind::Intra,
                l0: 1.0,
                stiffness: 1.0,
                cell: tag,
                material: 0,
            });
        }
        [k, k + 1, k + 2, k + 3]
    }

    fn x(node: usize) -> FixedDof {
        FixedDof { node, component: 0 }
    }
    fn y(node: usize) -> FixedDof {
        FixedDof { node, component: 1 }
    }

    fn pieces(m: &Model, state: &[u8]) -> Fragmentation {
        let zero = vec![Vector::zeros(); m.nodes.len()];
        crate::fragmentation(m, state, &zero, &zero).unwrap()
    }

    /// The equivalent diameter of a square of side `s`: `2 s / sqrt(pi)`.
    fn d(s: f64) -> f64 {
        2.0 * s / std::f64::consts::PI.sqrt()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs()
    }

    /// The masses of the roles add up to the model's mass.
    fn assert_reconciles(m: &Model, c: &Census) {
        let total: f64 = m.mass.iter().sum();
        let sum: f64 = c.tally.iter().map(|t| t.mass).sum();
        assert!((sum - total).abs() <= 1e-12 * total, "roles hold {sum} kg, the model {total} kg");
    }

    #[test]
    fn the_held_piece_is_the_host_and_x50_is_over_the_others() {
        // A 3 m square held at its left side (x) and its bottom (y), and three loose squares
        // of 1, 2 and 3 m, the 1 m one on a roller (x fixed at its left side) it can slide on.
        let mut m = Model::default();
        let host = square(&mut m, (0.0, 0.0), 3.0, 0, 0);
        let one = square(&mut m, (10.0, 0.0), 1.0, 0, 1);
        square(&mut m, (20.0, 0.0), 2.0, 0, 2);
        square(&mut m, (30.0, 0.0), 3.0, 0, 3);
        let fixed = [x(host[0]), y(host[0]), y(host[1]), x(host[3]), x(one[0]), x(one[3])];
        let f = pieces(&m, &vec![crate::INTACT; m.bonds.len()]);
        let c = census(&m, &f, &fixed, false).unwrap();
        assert_eq!(c.role, vec![Role::Host, Role::Counted, Role::Counted, Role::Counted]);
        // 9 kg of 23: the supports decide, not the mass.
        assert_eq!(c.of(Role::Host), Tally { count: 1, mass: 9.0 });
        assert_eq!(c.of(Role::Counted), Tally { count: 3, mass: 14.0 });
        assert_reconciles(&m, &c);
        // Masses 1, 4, 9 of 14 at sizes d(1) < d(2) < d(3): step middles 0.5/14, 3/14, 9.5/14,
        // so x50 = d(2) + (d(3) - d(2)) (7 - 3) / 6.5 = d(1) (2 + 8/13).
        let curve = passing_curve(&c.counted_pieces(&f));
        assert_eq!(curve.sizes.len(), 3);
        let x50 = curve.x50().unwrap();
        assert!(close(x50, d(1.0) * (2.0 + 8.0 / 13.0)), "{x50}");
        // Counted, the host would put 18 of 23 kg at d(3): middles 0.5/23, 3/23, 14/23 and
        // x50 = d(1) (2 + 8.5/11).
        let all: Vec<(f64, f64)> = f.fragments.iter().map(|f| (f.size, f.mass)).collect();
        assert!(close(passing_curve(&all).x50().unwrap(), d(1.0) * (2.0 + 8.5 / 11.0)));
    }

    #[test]
    fn without_supports_the_host_holds_more_than_half_of_its_body() {
        // 16 kg of 30: the 4 m square is the host; 9 kg of 23: there is none.
        for (side, host) in [(4.0, true), (3.0, false)] {
            let mut m = Model::default();
            let big = square(&mut m, (0.0, 0.0), side, 0, 0);
            for (k, s) in [1.0, 2.0, 3.0].into_iter().enumerate() {
                square(&mut m, (10.0 * (k + 1) as f64, 0.0), s, 0, k as i64 + 1);
            }
            let f = pieces(&m, &vec![crate::INTACT; m.bonds.len()]);
            // Rollers alone (x at the big square's left side) hold nothing: the mass decides.
            for fixed in [vec![], vec![x(big[0]), x(big[3])]] {
                let c = census(&m, &f, &fixed, false).unwrap();
                assert_eq!(c.role[0] == Role::Host, host, "side {side}, fixed {fixed:?}");
                assert_eq!(c.of(Role::Host).count, host as usize);
                assert_eq!(c.of(Role::Counted).count, 4 - host as usize);
                assert_reconciles(&m, &c);
            }
        }
    }

    #[test]
    fn a_body_without_blocks_is_left_out_unless_asked_for() {
        // The target: a held 4 m square and two loose squares of 1 and 3 m. The flyer (no
        // blocks): squares of 2 m and 1 m, apart.
        let mut m = Model::default();
        let host = square(&mut m, (0.0, 0.0), 4.0, 0, 0);
        square(&mut m, (10.0, 0.0), 1.0, 0, 1);
        square(&mut m, (20.0, 0.0), 3.0, 0, 2);
        square(&mut m, (0.0, 10.0), 2.0, 1, -1);
        square(&mut m, (10.0, 10.0), 1.0, 1, -1);
        let fixed = [x(host[0]), y(host[0]), y(host[1]), x(host[3])];
        let f = pieces(&m, &vec![crate::INTACT; m.bonds.len()]);
        let c = census(&m, &f, &fixed, false).unwrap();
        assert_eq!(c.role, vec![Role::Host, Role::Counted, Role::Counted, Role::Unblocked, Role::Unblocked]);
        assert_eq!(c.of(Role::Unblocked), Tally { count: 2, mass: 5.0 });
        assert_reconciles(&m, &c);
        // 1 and 9 kg at d(1), d(3) = 3 d(1): middles 0.05, 0.55, x50 = d(1) (1 + 2 * 0.45 / 0.5).
        let x50 = passing_curve(&c.counted_pieces(&f)).x50().unwrap();
        assert!(close(x50, d(1.0) * 2.8), "{x50}");
        // Asked for, the flyer is a body like the target: its 2 m square (4 of 5 kg) is its
        // host, its 1 m square a fragment. Sizes d(1) (2 kg) and d(3) (9 kg) of 11 kg:
        // middles 1/11 and 6.5/11, x50 = d(1) (1 + 2 * 4.5 / 5.5).
        let c = census(&m, &f, &fixed, true).unwrap();
        assert_eq!(c.role, vec![Role::Host, Role::Counted, Role::Counted, Role::Host, Role::Counted]);
        assert_eq!(c.of(Role::Unblocked), Tally::default());
        assert_eq!(c.of(Role::Host), Tally { count: 2, mass: 20.0 });
        assert_reconciles(&m, &c);
        let x50 = passing_curve(&c.counted_pieces(&f)).x50().unwrap();
        assert!(close(x50, d(1.0) * (1.0 + 18.0 / 11.0)), "{x50}");
    }

    #[test]
    fn a_piece_without_a_whole_cell_is_loose() {
        // A held 4 m square, a 2 m square with a corner broken off (a 3-node sliver and a
        // node: neither holds the whole cell), and a whole 1 m square.
        let mut m = Model::default();
        let host = square(&mut m, (0.0, 0.0), 4.0, 0, 0);
        let cracked = square(&mut m, (10.0, 0.0), 2.0, 0, 1);
        square(&mut m, (20.0, 0.0), 1.0, 0, 2);
        let mut state = vec![crate::INTACT; m.bonds.len()];
        for (k, b) in m.bonds.iter().enumerate() {
            if b.nodes.contains(&cracked[2]) {
                state[k] = crate::BROKEN;
            }
        }
        let f = pieces(&m, &state);
        assert_eq!(f.fragments.len(), 4);
        let c = census(&m, &f, &[x(host[0]), y(host[0]), y(host[1]), x(host[3])], false).unwrap();
        assert_eq!(c.role[f.label[cracked[0]]], Role::Loose);
        assert_eq!(c.role[f.label[cracked[2]]], Role::Loose);
        assert_eq!(c.of(Role::Loose), Tally { count: 2, mass: 4.0 });
        assert_eq!(c.of(Role::Counted), Tally { count: 1, mass: 1.0 });
        assert_eq!(c.of(Role::Host), Tally { count: 1, mass: 16.0 });
        assert_reconciles(&m, &c);
        // One fragment left: x50 is its size.
        assert_eq!(passing_curve(&c.counted_pieces(&f)).x50(), Some(d(1.0)));
    }

    #[test]
    fn the_masses_of_the_roles_add_up_to_the_model() {
        let mut m = Model::default();
        // Awkward masses (thirds, tenths) over many pieces, every third square with a corner off.
        let host = square(&mut m, (0.0, 0.0), 7.3, 0, 0);
        let mut corners = Vec::new();
        for k in 0..40 {
            let p = square(&mut m, (100.0 * (k + 1) as f64, 0.0), 0.1 + k as f64 / 3.0, 0, k + 1);
            if k % 3 == 0 {
                corners.push(p[2]);
            }
        }
        square(&mut m, (0.0, 20.0), 1.7, 1, -1);
        let state: Vec<u8> = m
            .bonds
            .iter()
            .map(|b| if b.nodes.iter().any(|i| corners.contains(i)) { crate::BROKEN } else { crate::INTACT })
            .collect();
        let f = pieces(&m, &state);
        for include in [false, true] {
            let c = census(&m, &f, &[x(host[0]), y(host[0]), y(host[1]), x(host[3])], include).unwrap();
            assert!(c.of(Role::Loose).count > 0 && c.of(Role::Counted).count > 0, "{:?}", c.tally);
            assert_eq!(c.tally.iter().map(|t| t.count).sum::<usize>(), f.fragments.len());
            assert_reconciles(&m, &c);
        }
    }

    #[test]
    fn supports_hold_a_piece_when_they_leave_it_no_rigid_motion() {
        let mut m = Model::default();
        let p = square(&mut m, (5.0, 7.0), 2.0, 0, 0);
        let label = vec![0; 4];
        let held = |fixed: &[FixedDof]| held_pieces(&m, &label, 1, fixed)[0];
        assert!(!held(&[]));
        assert!(!held(&[x(p[0]), y(p[0])]), "a pin: it turns about it");
        assert!(!held(&[x(p[0]), x(p[3])]), "a roller: it slides along y");
        assert!(!held(&[y(p[0]), y(p[1])]), "a roller: it slides along x");
        assert!(!held(&[x(p[0]), y(p[2])]), "two constraints: one motion left");
        assert!(held(&[x(p[0]), x(p[3]), y(p[1])]), "a roller and a second one across it");
        assert!(held(&[x(p[0]), y(p[0]), y(p[1])]), "a pin and a roller");
        assert!(held(&[x(p[1]), y(p[0]), y(p[1]), x(p[2]), y(p[2])]));
    }

    #[test]
    fn a_support_outside_the_model_is_an_error() {
        let mut m = Model::default();
        square(&mut m, (0.0, 0.0), 1.0, 0, 0);
        let f = pieces(&m, &[0; 5]);
        assert_eq!(census(&m, &f, &[x(4)], false), Err(FragmentError::Fixed { node: 4, component: 0, nodes: 4 }));
        assert_eq!(
            census(&m, &f, &[FixedDof { node: 1, component: 2 }], false),
            Err(FragmentError::Fixed { node: 1, component: 2, nodes: 4 })
        );
    }
}
