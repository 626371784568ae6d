//! The check that every connected piece of the model is held by its supports before the
//! solve: a piece with a free rigid-body motion makes the stiffness matrix singular, and a
//! clear message naming the body beats a factorisation failure.

use crate::FixedDof;
use crate::error::StaticError;
use dvib::Model;
use math::{DIM, Point};

/// Connected components of the nodes over all bonds (union-find), as a label per node.
pub fn components(model: &Model) -> Vec<usize> {
    let n = model.nodes.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for b in &model.bonds {
        let (a, c) = (find(&mut parent, b.nodes[0]), find(&mut parent, b.nodes[1]));
        if a != c {
            parent[a.max(c)] = a.min(c);
        }
    }
    (0..n).map(|i| find(&mut parent, i)).collect()
}

/// Rank of a small symmetric positive semi-definite matrix by Gaussian elimination with full
/// pivoting, relative to its largest diagonal entry.
fn rank3(mut g: [[f64; 3]; 3]) -> usize {
    let scale = (0..3).map(|i| g[i][i]).fold(0.0f64, f64::max);
    if scale <= 0.0 {
        return 0;
    }
    let mut used = [false; 3];
    let mut rank = 0;
    for _ in 0..3 {
        let mut best = (0.0, 0);
        for i in 0..3 {
            if !used[i] && g[i][i] > best.0 {
                best = (g[i][i], i);
            }
        }
        if best.0 <= 1e-10 * scale {
            break;
        }
        let p = best.1;
        used[p] = true;
        rank += 1;
        let row = g[p];
        for i in 0..3 {
            if i != p {
                let f = g[i][p] / row[p];
                for j in 0..3 {
                    g[i][j] -= f * row[j];
                }
            }
        }
        g[p] = [0.0; 3];
        for r in g.iter_mut() {
            r[p] = 0.0;
        }
    }
    rank
}

/// Checks that the fixed components remove every rigid-body motion (translations in x and y,
/// rotation) of every connected piece of the model. A piece of one node needs both of its
/// components fixed.
pub fn check_supports(model: &Model, fixed: &[FixedDof]) -> Result<(), StaticError> {
    let label = components(model);
    let n = model.nodes.len();
    // Per component: node count, bounding box (for a length scale), and the constraints.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, &c) in label.iter().enumerate() {
        members[c].push(i);
    }
    let mut by_node: Vec<[bool; 2]> = vec![[false; 2]; n];
    for d in fixed {
        by_node[d.node][d.component] = true;
    }
    for (root, nodes) in members.iter().enumerate() {
        if nodes.is_empty() || label[root] != root {
            continue;
        }
        let (mut lo, mut hi) = (Point::from([f64::INFINITY; DIM]), Point::from([f64::NEG_INFINITY; DIM]));
        for &i in nodes {
            for k in 0..DIM {
                lo[k] = lo[k].min(model.nodes[i][k]);
                hi[k] = hi[k].max(model.nodes[i][k]);
            }
        }
        let centre = Point::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y));
        let size = (hi.x - lo.x).max(hi.y - lo.y);
        let single = nodes.len() == 1 || size == 0.0;
        // Gram matrix of the constraint rows in the basis (tx, ty, rotation * size).
        let mut g = [[0.0; 3]; 3];
        let mut count = 0;
        let (mut has_x, mut has_y) = (false, false);
        for &i in nodes {
            let p = model.nodes[i];
            let (x, y) = if single { (0.0, 0.0) } else { ((p.x - centre.x) / size, (p.y - centre.y) / size) };
            for comp in 0..2 {
                if !by_node[i][comp] {
                    continue;
                }
                count += 1;
                let row = if comp == 0 { [1.0, 0.0, -y] } else { [0.0, 1.0, x] };
                has_x |= comp == 0;
                has_y |= comp == 1;
                for a in 0..3 {
                    for b in 0..3 {
                        g[a][b] += row[a] * row[b];
                    }
                }
            }
        }
        let needed = if single { 2 } else { 3 };
        if rank3(g) < needed {
            let mut free = Vec::new();
            if !has_x {
                free.push("translate in x");
            }
            if !has_y {
                free.push("translate in y");
            }
            if !single && has_x && has_y {
                free.push("rotate (its supports cannot stop a rotation)");
            } else if !single && count > 0 && !(has_x && has_y) {
                // One direction missing: the rotation may be held or not; name what is sure.
            } else if !single && count == 0 {
                free.push("rotate");
            }
            return Err(StaticError::Mechanism {
                body: model.body[nodes[0]],
                nodes: nodes.len(),
                free: free.join(", "),
                fixed: count,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_of_small_matrices() {
        assert_eq!(rank3([[0.0; 3]; 3]), 0);
        assert_eq!(rank3([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]), 2);
        assert_eq!(rank3([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]]), 2);
        assert_eq!(rank3([[2.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]]), 3);
    }
}
