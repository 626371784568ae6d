//! The pieces kept up to date as bonds break, instead of recomputed from every bond. The bonds
//! torn since the last partition are taken away one at a time, and a bond taken away can only
//! split the piece it was in in two, and only if its two ends are no longer connected. So for
//! each a search runs from both ends at once, one node from each side in turn, over the intact
//! bonds and the torn ones not yet taken away (the graph as it stands after this one bond has
//! gone): it stops when the two sides meet (the common case: in a triangle lattice the ends
//! stay joined through a neighbouring triangle, a few nodes away), or when one side runs out
//! of nodes, which is then a new piece; either way it visits about twice the smaller side at
//! most. The labels are then renumbered as `contact::pieces` numbers them (by each piece's
//! lowest node), so the result is the same partition with the same labels either way.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU8, Ordering::Relaxed};

use dvib::BondState;

use crate::kernel::VALUE_BIT;

/// The kernel's incidences as a graph of intact bonds (internal node indices).
pub(crate) struct IntactGraph<'a> {
    pub adj_off: &'a [u32],
    pub other: &'a [u32],
    pub state: &'a [AtomicU8],
}

impl IntactGraph<'_> {
    fn intact(&self, p: usize) -> bool {
        self.state[p].load(Relaxed) & !VALUE_BIT == BondState::Intact.code()
    }

    fn incidences(&self, i: usize) -> std::ops::Range<usize> {
        self.adj_off[i] as usize..self.adj_off[i + 1] as usize
    }

    /// The bonds not intact, each by its incidence at its lower end, ascending.
    pub fn torn(&self) -> Vec<u32> {
        self.torn_in(std::iter::once(0..self.adj_off.len() - 1))
    }

    /// The bonds not intact whose lower end lies in one of the node ranges `ranges`
    /// (ascending, disjoint), each by its incidence at its lower end, ascending.
    pub fn torn_in(&self, ranges: impl Iterator<Item = std::ops::Range<usize>>) -> Vec<u32> {
        let lower = |i: usize| self.incidences(i).filter(move |&p| i < self.other[p] as usize);
        ranges.flatten().flat_map(lower).filter(|&p| !self.intact(p)).map(|p| p as u32).collect()
    }

    /// The nodes of the bond of incidence `p`: its node, then the other.
    pub fn bond(&self, p: usize) -> [usize; 2] {
        let i = self.adj_off.partition_point(|&o| o as usize <= p) - 1;
        [i, self.other[p] as usize]
    }

    /// The intact bonds, each once (its lower end first).
    pub fn intact_bonds(&self) -> impl Iterator<Item = [usize; 2]> + '_ {
        let lower =
            move |i: usize| self.incidences(i).filter(move |&p| i < self.other[p] as usize).map(move |p| (i, p));
        (0..self.adj_off.len() - 1)
            .flat_map(lower)
            .filter(|&(_, p)| self.intact(p))
            .map(|(i, p)| [i, self.other[p] as usize])
    }
}

/// The partition `piece` (canonical labels, as `contact::pieces` gives) of the intact graph
/// before the bonds `cut` (node pairs) broke, turned into that of the graph now. Returns
/// whether a piece split (if none did, `piece` is as it was), or `None`, with `piece`
/// unusable, when the searches together would scan more than `budget` incidences (the caller
/// passes about what a recomputation from scratch costs: a crack growing through a large
/// piece makes the searches long).
pub(crate) fn split_pieces(
    piece: &mut [u32],
    cut: &[[usize; 2]],
    graph: &IntactGraph<'_>,
    budget: usize,
) -> Option<bool> {
    let n = piece.len();
    let mut budget = budget;
    let first = piece.iter().max().map_or(0, |&m| m + 1);
    let mut next = first;
    // The torn bonds not yet taken away, by node pair (a pair may carry two bonds).
    let mut pending: HashMap<[u32; 2], u32> = HashMap::new();
    for &[u, v] in cut {
        *pending.entry(pair(u, v)).or_default() += 1;
    }
    // mark[i] = 2 s + side: node i was reached from `side` in search s (s from 1).
    let mut mark = vec![0u32; n];
    let (mut qa, mut qb) = (Vec::new(), Vec::new());
    for (s, &[u, v]) in cut.iter().enumerate() {
        if let Some(c) = pending.get_mut(&pair(u, v)) {
            *c -= 1;
            if *c == 0 {
                pending.remove(&pair(u, v));
            }
        }
        if piece[u] != piece[v] {
            continue;
        }
        let stamp = 2 * (s as u32 + 1);
        let present = |p: usize, x: usize| graph.intact(p) || pending.contains_key(&pair(x, graph.other[p] as usize));
        match search(u, v, stamp, graph, present, &mut mark, (&mut qa, &mut qb), &mut budget) {
            Search::Connected => {}
            Search::Apart(side) => {
                let side = if side == 0 { &qa } else { &qb };
                for &i in side.iter() {
                    piece[i as usize] = next;
                }
                next += 1;
            }
            Search::OverBudget => return None,
        }
    }
    if next == first {
        return Some(false);
    }
    relabel(piece);
    Some(true)
}

fn pair(u: usize, v: usize) -> [u32; 2] {
    [u.min(v) as u32, u.max(v) as u32]
}

enum Search {
    Connected,
    /// The side (0 from `u`, 1 from `v`) whose nodes, all in its queue, form a piece apart.
    Apart(u8),
    OverBudget,
}

/// The search from `u` and `v` over the incidences `present(p, node)` says are there.
#[allow(clippy::too_many_arguments)]
fn search(
    u: usize,
    v: usize,
    stamp: u32,
    graph: &IntactGraph<'_>,
    present: impl Fn(usize, usize) -> bool,
    mark: &mut [u32],
    (qa, qb): (&mut Vec<u32>, &mut Vec<u32>),
    budget: &mut usize,
) -> Search {
    qa.clear();
    qb.clear();
    qa.push(u as u32);
    qb.push(v as u32);
    mark[u] = stamp;
    mark[v] = stamp + 1;
    let mut head = [0usize; 2];
    loop {
        for side in 0..2u8 {
            let (q, h) = if side == 0 { (&mut *qa, &mut head[0]) } else { (&mut *qb, &mut head[1]) };
            let Some(&x) = q.get(*h) else { return Search::Apart(side) };
            *h += 1;
            let r = graph.incidences(x as usize);
            let Some(left) = budget.checked_sub(r.len()) else { return Search::OverBudget };
            *budget = left;
            for p in r {
                if !present(p, x as usize) {
                    continue;
                }
                let y = graph.other[p] as usize;
                if mark[y] == stamp + 1 - u32::from(side) {
                    return Search::Connected;
                }
                if mark[y] != stamp + u32::from(side) {
                    mark[y] = stamp + u32::from(side);
                    q.push(y as u32);
                }
            }
        }
    }
}

/// Labels 0, 1, 2, ... in the order of each piece's lowest node.
fn relabel(piece: &mut [u32]) {
    let count = piece.iter().max().map_or(0, |&m| m as usize + 1);
    let mut label = vec![u32::MAX; count];
    let mut next = 0;
    for p in piece.iter_mut() {
        let l = &mut label[*p as usize];
        if *l == u32::MAX {
            *l = next;
            next += 1;
        }
        *p = *l;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A strip of `n` squares, each split into two triangles, as CSR incidences; the bonds
    /// listed in `broken` are marked broken.
    fn strip(n: usize, broken: &[[usize; 2]]) -> (Vec<[usize; 2]>, Vec<u32>, Vec<u32>, Vec<AtomicU8>) {
        // Nodes 2k (bottom) and 2k + 1 (top) at column k.
        let mut bonds = Vec::new();
        for k in 0..=n {
            bonds.push([2 * k, 2 * k + 1]);
            if k < n {
                bonds.push([2 * k, 2 * k + 2]);
                bonds.push([2 * k + 1, 2 * k + 3]);
                bonds.push([2 * k, 2 * k + 3]);
            }
        }
        let nodes = 2 * n + 2;
        let mut adj: Vec<Vec<(u32, bool)>> = vec![Vec::new(); nodes];
        for b in &bonds {
            let cut = broken.iter().any(|c| (c[0] == b[0] && c[1] == b[1]) || (c[0] == b[1] && c[1] == b[0]));
            adj[b[0]].push((b[1] as u32, cut));
            adj[b[1]].push((b[0] as u32, cut));
        }
        let mut off = vec![0u32];
        let (mut other, mut state) = (Vec::new(), Vec::new());
        for a in &adj {
            for &(o, cut) in a {
                other.push(o);
                state.push(AtomicU8::new(if cut { BondState::Broken.code() | VALUE_BIT } else { 0 }));
            }
            off.push(other.len() as u32);
        }
        (bonds, off, other, state)
    }

    fn full(nodes: usize, bonds: &[[usize; 2]], broken: &[[usize; 2]]) -> Vec<u32> {
        let intact = bonds.iter().filter(|b| !broken.contains(b)).copied();
        contact::pieces(nodes, intact).unwrap()
    }

    #[test]
    fn a_cut_across_the_strip_splits_it_and_a_partial_one_does_not() {
        let n = 8;
        // Column 3 to 4: the three bonds between them.
        let across = [[6, 8], [7, 9], [6, 9]];
        for cut in [&across[..], &across[..2]] {
            let (bonds, off, other, state) = strip(n, cut);
            let graph = IntactGraph { adj_off: &off, other: &other, state: &state };
            let mut piece = vec![0u32; 2 * n + 2];
            assert!(split_pieces(&mut piece, cut, &graph, usize::MAX).is_some());
            assert_eq!(piece, full(2 * n + 2, &bonds, cut), "{cut:?}");
        }
    }

    #[test]
    fn a_node_cut_loose_and_two_cuts_at_once_match_the_full_count() {
        let n = 6;
        // Node 5 (top, column 2) loses every bond; and the strip is cut at column 4 to 5.
        let cut = [[3, 5], [5, 7], [4, 5], [2, 5], [8, 10], [9, 11], [8, 11]];
        let (bonds, off, other, state) = strip(n, &cut);
        let graph = IntactGraph { adj_off: &off, other: &other, state: &state };
        let mut piece = vec![0u32; 2 * n + 2];
        assert!(split_pieces(&mut piece, &cut, &graph, usize::MAX).is_some());
        let expected = full(2 * n + 2, &bonds, &cut);
        assert_eq!(piece, expected);
        assert_eq!(expected.iter().max(), Some(&2), "three pieces: left, the loose node, right");
    }

    /// Two cuts around a middle column, taken away in the order that would leave the two
    /// outer parts with one label if the first search already went over the graph without
    /// both cuts: the middle column is carved out first, and the second cut must still
    /// separate left from right.
    #[test]
    fn a_piece_between_two_cuts_leaves_the_outer_parts_apart() {
        let n = 6;
        let cut = [[4, 6], [5, 7], [4, 7], [6, 8], [7, 9], [6, 9]];
        let (bonds, off, other, state) = strip(n, &cut);
        let graph = IntactGraph { adj_off: &off, other: &other, state: &state };
        for order in [cut, [cut[3], cut[4], cut[5], cut[0], cut[1], cut[2]]] {
            let mut piece = vec![0u32; 2 * n + 2];
            assert!(split_pieces(&mut piece, &order, &graph, usize::MAX).is_some());
            let expected = full(2 * n + 2, &bonds, &cut);
            assert_eq!(piece, expected, "{order:?}");
            assert_eq!(expected.iter().max(), Some(&2));
        }
    }

    /// Rounds of random breakage (a fixed-seed LCG), the partition carried from round to
    /// round, against the count from scratch every round.
    #[test]
    fn random_breakage_round_by_round_matches_the_count_from_scratch() {
        let n = 30;
        let (bonds, ..) = strip(n, &[]);
        let mut seed = 12345u64;
        let mut rand = |m: usize| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as usize % m
        };
        for trial in 0..20 {
            let mut broken: Vec<[usize; 2]> = Vec::new();
            let mut piece = vec![0u32; 2 * n + 2];
            for round in 0..12 {
                let cut: Vec<[usize; 2]> = (0..1 + rand(8)).map(|_| bonds[rand(bonds.len())]).collect();
                let cut: Vec<[usize; 2]> = cut.into_iter().filter(|b| !broken.contains(b)).collect();
                broken.extend(&cut);
                let (_, off, other, state) = strip(n, &broken);
                let graph = IntactGraph { adj_off: &off, other: &other, state: &state };
                let before = piece.clone();
                let split = split_pieces(&mut piece, &cut, &graph, usize::MAX);
                assert_eq!(piece, full(2 * n + 2, &bonds, &broken), "trial {trial} round {round}");
                assert_eq!(split, Some(piece != before), "trial {trial} round {round}: whether a piece split");
            }
        }
    }

    #[test]
    fn a_search_over_budget_says_so() {
        // A long strip cut at its middle: either side has 42 nodes, so the searches scan far
        // more than 50 incidences (an even split costs about every incidence once); with twice the
        // incidences they find the same two pieces.
        let n = 40;
        let cut = [[40, 42], [41, 43], [40, 43]];
        let (bonds, off, other, state) = strip(n, &cut);
        let graph = IntactGraph { adj_off: &off, other: &other, state: &state };
        let mut piece = vec![0u32; 2 * n + 2];
        assert!(split_pieces(&mut piece, &cut, &graph, 50).is_none());
        let mut piece = vec![0u32; 2 * n + 2];
        assert!(split_pieces(&mut piece, &cut, &graph, 2 * other.len()).is_some());
        assert_eq!(piece, full(2 * n + 2, &bonds, &cut));
    }
}
