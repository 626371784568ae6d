//! Pieces: connected components of the nodes over intact bonds (union-find).

use crate::ContactError;

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    // Path halving: every visited node points two levels up.
    while parent[i as usize] != i {
        let p = parent[i as usize];
        parent[i as usize] = parent[p as usize];
        i = parent[i as usize];
    }
    i
}

/// The piece of every node: connected components of `n_nodes` nodes over the `intact_bonds`
/// (node pairs; pass only bonds that are neither broken nor failed). Labels are 0, 1, 2, ...
/// in the order of each piece's lowest node index, so the result depends only on the
/// partition, not on the bond order. Linear in nodes + bonds (union by size, path halving).
/// A node without intact bonds is a piece of its own. Errors on a node index out of range
/// or more than `u32::MAX - 1` nodes.
pub fn pieces(n_nodes: usize, intact_bonds: impl IntoIterator<Item = [usize; 2]>) -> Result<Vec<u32>, ContactError> {
    if n_nodes >= u32::MAX as usize {
        return Err(ContactError::TooManyNodes { n_nodes, max: u32::MAX as usize - 1 });
    }
    let mut parent: Vec<u32> = (0..n_nodes as u32).collect();
    let mut size = vec![1u32; n_nodes];
    for (k, [a, b]) in intact_bonds.into_iter().enumerate() {
        for node in [a, b] {
            if node >= n_nodes {
                return Err(ContactError::BondIndex { bond: k, node, n_nodes });
            }
        }
        let (ra, rb) = (find(&mut parent, a as u32), find(&mut parent, b as u32));
        if ra == rb {
            continue;
        }
        let (big, small) = if size[ra as usize] >= size[rb as usize] { (ra, rb) } else { (rb, ra) };
        parent[small as usize] = big;
        size[big as usize] += size[small as usize];
    }
    // Relabel by lowest node index: the root's label is assigned when its first node is met.
    let mut label = vec![u32::MAX; n_nodes];
    let mut out = vec![0u32; n_nodes];
    let mut next = 0u32;
    for (i, o) in out.iter_mut().enumerate() {
        let r = find(&mut parent, i as u32) as usize;
        if label[r] == u32::MAX {
            label[r] = next;
            next += 1;
        }
        *o = label[r];
    }
    Ok(out)
}

/// The union of two ascending lists of indices (each without repeats), ascending and each
/// once: a merge, linear in the two lengths.
pub fn sorted_union(a: &[u32], b: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut a, mut b) = (a.iter().peekable(), b.iter().peekable());
    while let (Some(&&x), Some(&&y)) = (a.peek(), b.peek()) {
        out.push(x.min(y));
        if x <= y {
            a.next();
        }
        if y <= x {
            b.next();
        }
    }
    out.extend(a.chain(b));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorted_union_merges_each_index_once() {
        assert_eq!(sorted_union(&[1, 4, 6, 9], &[0, 4, 5, 9, 12]), vec![0, 1, 4, 5, 6, 9, 12]);
        assert_eq!(sorted_union(&[], &[2, 3]), vec![2, 3]);
        assert_eq!(sorted_union(&[2, 3], &[]), vec![2, 3]);
    }

    #[test]
    fn components_are_labelled_by_lowest_node() {
        let p = pieces(6, [[4, 5], [1, 3], [3, 0]]).unwrap();
        assert_eq!(p, vec![0, 0, 1, 0, 2, 2]);
        let q = pieces(6, [[0, 3], [5, 4], [3, 1]]).unwrap();
        assert_eq!(p, q);
        assert_eq!(pieces(0, []).unwrap(), Vec::<u32>::new());
        assert!(matches!(pieces(2, [[0, 2]]), Err(ContactError::BondIndex { bond: 0, node: 2, .. })));
    }
}
