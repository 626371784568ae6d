//! The fixed topology of the cells: unique edges with their cells, and the corners at every
//! node. Built once, in reference configuration; [`Surface`] is rebuilt from it per partition.

use crate::ContactError;
use math::Point;

/// One cell traversing one edge.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EdgeUse {
    pub cell: u32,
    /// True when the cell (counter-clockwise) runs the edge from `a` to `b` (so the cell lies on
    /// the left of a -> b).
    pub forward: bool,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Topology {
    pub n_nodes: usize,
    /// Cells, counter-clockwise in the reference configuration (CSR).
    pub cell_start: Vec<u32>,
    pub cell_nodes: Vec<u32>,
    /// False for cells of zero (or non-finite) reference area: never "full", so never a side
    /// of a surface.
    pub cell_ok: Vec<bool>,
    /// Unique undirected edges, `a < b`.
    pub edges: Vec<[u32; 2]>,
    /// Per edge, the cells using it (CSR).
    pub edge_use_start: Vec<u32>,
    pub edge_uses: Vec<EdgeUse>,
    /// Per node, the non-degenerate cells with a corner at it (CSR; the corner's neighbours
    /// are read from the cell, [`Topology::corner_neighbours`], rather than kept: 4 bytes a
    /// corner instead of 12).
    pub corner_start: Vec<u32>,
    pub corners: Vec<u32>,
    /// Cells skipped as degenerate (zero reference area).
    pub degenerate_cells: usize,
}

impl Topology {
    /// The topology of the cells as they come (each its node indices), so that a caller
    /// holding them in another form or order needs no copy of them all.
    pub fn from_cells<C: IntoIterator<Item = usize>>(
        reference: &[Point],
        cells: impl Iterator<Item = C>,
    ) -> Result<Self, ContactError> {
        let n = reference.len();
        let mut t = Topology { n_nodes: n, ..Default::default() };
        // Room for triangles at least, so that the arrays are not grown (and left) at twice.
        let (cells_hint, _) = cells.size_hint();
        t.cell_start.reserve_exact(cells_hint + 1);
        t.cell_ok.reserve_exact(cells_hint);
        t.cell_nodes.reserve_exact(3 * cells_hint);
        t.cell_start.push(0);
        let (mut nodes, mut tmp): (Vec<usize>, Vec<u32>) = (Vec::new(), Vec::new());
        for (c, cell) in cells.enumerate() {
            if c >= u32::MAX as usize - 1 {
                return Err(ContactError::Length { what: "cells", len: c + 1, expected: u32::MAX as usize - 1 });
            }
            nodes.clear();
            nodes.extend(cell);
            if nodes.len() < 3 {
                return Err(ContactError::CellSize { cell: c, len: nodes.len() });
            }
            tmp.clear();
            for &i in &nodes {
                if i >= n {
                    return Err(ContactError::NodeIndex { cell: c, node: i, n_nodes: n });
                }
                tmp.push(i as u32);
            }
            // Shoelace area; a clockwise cell is reversed so that every cell is CCW.
            let mut a2 = 0.0;
            for k in 0..tmp.len() {
                let p = reference[tmp[k] as usize];
                let q = reference[tmp[(k + 1) % tmp.len()] as usize];
                a2 += p.x * q.y - q.x * p.y;
            }
            if a2 < 0.0 {
                tmp.reverse();
            }
            let ok = a2.is_finite() && a2 != 0.0;
            if !ok {
                t.degenerate_cells += 1;
            }
            t.cell_ok.push(ok);
            t.cell_nodes.extend_from_slice(&tmp);
            t.cell_start.push(t.cell_nodes.len() as u32);
        }
        // Unique edges: (min, max, cell, forward), sorted.
        let n_cells = t.cell_ok.len();
        let mut uses: Vec<(u32, u32, u32, bool)> = Vec::with_capacity(t.cell_nodes.len());
        for c in 0..n_cells {
            let nodes = t.cell(c);
            for k in 0..nodes.len() {
                let (a, b) = (nodes[k], nodes[(k + 1) % nodes.len()]);
                if a == b {
                    continue; // a repeated node: no edge
                }
                uses.push((a.min(b), a.max(b), c as u32, a < b));
            }
        }
        uses.sort_unstable();
        uses.dedup_by(|x, y| (x.0, x.1, x.2) == (y.0, y.1, y.2));
        let unique = uses.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)).count();
        t.edges.reserve_exact(unique);
        t.edge_use_start.reserve_exact(unique + 1);
        t.edge_uses.reserve_exact(uses.len());
        t.edge_use_start.push(0);
        for (k, u) in uses.iter().enumerate() {
            if k == 0 || (uses[k - 1].0, uses[k - 1].1) != (u.0, u.1) {
                if k > 0 {
                    t.edge_use_start.push(t.edge_uses.len() as u32);
                }
                t.edges.push([u.0, u.1]);
            }
            t.edge_uses.push(EdgeUse { cell: u.2, forward: u.3 });
        }
        if !t.edges.is_empty() {
            t.edge_use_start.push(t.edge_uses.len() as u32);
        }
        drop(uses);
        // Corners per node (counting sort by node; cells in index order).
        let mut count = vec![0u32; n + 1];
        for c in 0..n_cells {
            if t.cell_ok[c] {
                for &i in t.cell(c) {
                    count[i as usize + 1] += 1;
                }
            }
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        t.corner_start = count.clone();
        t.corners = vec![0; count[n] as usize];
        for c in 0..n_cells {
            if !t.cell_ok[c] {
                continue;
            }
            let (start, end) = (t.cell_start[c] as usize, t.cell_start[c + 1] as usize);
            for &i in &t.cell_nodes[start..end] {
                t.corners[count[i as usize] as usize] = c as u32;
                count[i as usize] += 1;
            }
        }
        Ok(t)
    }

    pub fn n_cells(&self) -> usize {
        self.cell_ok.len()
    }

    pub fn cell(&self, c: usize) -> &[u32] {
        &self.cell_nodes[self.cell_start[c] as usize..self.cell_start[c + 1] as usize]
    }

    pub fn uses(&self, e: usize) -> &[EdgeUse] {
        &self.edge_uses[self.edge_use_start[e] as usize..self.edge_use_start[e + 1] as usize]
    }

    /// The cells with a corner at node `i`.
    pub fn corners_of(&self, i: usize) -> &[u32] {
        &self.corners[self.corner_start[i] as usize..self.corner_start[i + 1] as usize]
    }

    /// The predecessor and successor in cell `c`'s counter-clockwise order of the `nth`
    /// occurrence (from 0) of node `i` among the cell's nodes: a cell lists a node once, but
    /// a cell that lists it twice has two corners there. `None` if there is no such corner.
    pub fn corner_neighbours(&self, c: usize, i: u32, nth: usize) -> Option<[u32; 2]> {
        let nodes = self.cell(c);
        let m = nodes.len();
        let k = nodes.iter().enumerate().filter(|&(_, &j)| j == i).nth(nth)?.0;
        Some([nodes[(k + m - 1) % m], nodes[(k + 1) % m]])
    }
}

/// The pairs of nodes joined by a bond, whatever its state (CSR of sorted neighbours): a
/// broken or failed bond carries its pair's compression and friction itself, so the pair
/// needs no contact pass.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bonded {
    start: Vec<u32>,
    other: Vec<u32>,
}

impl Bonded {
    /// The bonds `pairs` over `n` nodes (indices checked by the caller).
    pub fn new(n: usize, pairs: &[[u32; 2]]) -> Self {
        let mut start = vec![0u32; n + 1];
        for &[a, b] in pairs {
            start[a as usize + 1] += 1;
            start[b as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start[..n].to_vec();
        let mut other = vec![0u32; start[n] as usize];
        for &[a, b] in pairs {
            for (u, w) in [(a, b), (b, a)] {
                other[fill[u as usize] as usize] = w;
                fill[u as usize] += 1;
            }
        }
        for i in 0..n {
            other[start[i] as usize..start[i + 1] as usize].sort_unstable();
        }
        Bonded { start, other }
    }

    /// Whether nodes `a` and `b` are joined by a bond (false before any bond is set).
    pub fn contains(&self, a: u32, b: u32) -> bool {
        let Some(r) = self.start.get(a as usize..a as usize + 2) else {
            return false;
        };
        self.other[r[0] as usize..r[1] as usize].binary_search(&b).is_ok()
    }
}

/// A surface edge of a piece, oriented: for a one-sided edge, the piece's material (its one
/// full cell) is on the left of `a -> b`, so the outward normal is the right-hand normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SurfEdge {
    pub a: u32,
    pub b: u32,
    pub piece: u32,
    pub one_sided: bool,
}

/// The contact surfaces of one partition into pieces.
#[derive(Clone, Debug, Default)]
pub(crate) struct Surface {
    /// Surface nodes (global indices, ascending): endpoints of surface edges and nodes in no
    /// full cell. They are both the contacting nodes and the vertices of the surfaces.
    pub nodes: Vec<u32>,
    /// Per global node, its index in `nodes`, or `u32::MAX`.
    pub local: Vec<u32>,
    /// Per surface node, its piece.
    pub piece: Vec<u32>,
    pub edges: Vec<SurfEdge>,
    /// Per surface node, the other endpoint of each incident surface edge (CSR, global).
    pub vedge_start: Vec<u32>,
    pub vedge_other: Vec<u32>,
    /// Per surface node, the (prev, next) of each full cell's corner at it (CSR, global).
    pub vcorner_start: Vec<u32>,
    pub vcorners: Vec<[u32; 2]>,
}

impl Surface {
    /// Surfaces of the partition `piece` (one label per node): every cell edge whose two
    /// nodes are in one piece and that has fewer than two *full* cells (cells whose nodes are
    /// all in that piece) beside it. Initially (one piece per body) these are the boundary
    /// edges; when bonds break, the edges between a piece's full cells and its torn cells.
    /// Linear in nodes + cells + edges.
    pub fn build(&mut self, topo: &Topology, piece: &[u32], full: &mut Vec<bool>) {
        let n = topo.n_nodes;
        full.clear();
        full.extend((0..topo.n_cells()).map(|c| {
            let nodes = topo.cell(c);
            topo.cell_ok[c] && nodes.iter().all(|&i| piece[i as usize] == piece[nodes[0] as usize])
        }));
        self.edges.clear();
        for (e, &[a, b]) in topo.edges.iter().enumerate() {
            let p = piece[a as usize];
            if piece[b as usize] != p {
                continue;
            }
            let mut n_full = 0;
            let mut forward = true;
            for u in topo.uses(e) {
                if full[u.cell as usize] {
                    n_full += 1;
                    forward = u.forward;
                }
            }
            match n_full {
                0 => self.edges.push(SurfEdge { a, b, piece: p, one_sided: false }),
                1 if forward => self.edges.push(SurfEdge { a, b, piece: p, one_sided: true }),
                1 => self.edges.push(SurfEdge { a: b, b: a, piece: p, one_sided: true }),
                _ => {}
            }
        }
        // Surface nodes: surface-edge endpoints, and nodes in no full cell.
        self.local.clear();
        self.local.resize(n, u32::MAX);
        let mut mark = vec![false; n];
        for e in &self.edges {
            mark[e.a as usize] = true;
            mark[e.b as usize] = true;
        }
        for (i, m) in mark.iter_mut().enumerate() {
            if !*m && !topo.corners_of(i).iter().any(|&c| full[c as usize]) {
                *m = true;
            }
        }
        self.nodes.clear();
        self.piece.clear();
        for (i, &m) in mark.iter().enumerate() {
            if m {
                self.local[i] = self.nodes.len() as u32;
                self.nodes.push(i as u32);
                self.piece.push(piece[i]);
            }
        }
        let ns = self.nodes.len();
        // Incident surface edges per surface node (counting sort, edge order).
        let mut count = vec![0u32; ns + 1];
        for e in &self.edges {
            count[self.local[e.a as usize] as usize + 1] += 1;
            count[self.local[e.b as usize] as usize + 1] += 1;
        }
        for k in 0..ns {
            count[k + 1] += count[k];
        }
        self.vedge_start.clone_from(&count);
        self.vedge_other.clear();
        self.vedge_other.resize(count[ns] as usize, 0);
        for e in &self.edges {
            for (v, w) in [(e.a, e.b), (e.b, e.a)] {
                let k = self.local[v as usize] as usize;
                self.vedge_other[count[k] as usize] = w;
                count[k] += 1;
            }
        }
        // Full corners per surface node.
        self.vcorner_start.clear();
        self.vcorners.clear();
        self.vcorner_start.push(0);
        for &i in &self.nodes {
            // A cell's corners at one node are listed together (in the cell's order).
            let corners = topo.corners_of(i as usize);
            for (k, &c) in corners.iter().enumerate() {
                let nth = corners[..k].iter().rev().take_while(|&&d| d == c).count();
                if full[c as usize]
                    && let Some(corner) = topo.corner_neighbours(c as usize, i, nth)
                {
                    self.vcorners.push(corner);
                }
            }
            self.vcorner_start.push(self.vcorners.len() as u32);
        }
    }

    pub fn clear(&mut self) {
        *self = Surface::default();
    }

    pub fn vertex_edges(&self, k: usize) -> &[u32] {
        &self.vedge_other[self.vedge_start[k] as usize..self.vedge_start[k + 1] as usize]
    }

    pub fn vertex_corners(&self, k: usize) -> &[[u32; 2]] {
        &self.vcorners[self.vcorner_start[k] as usize..self.vcorner_start[k + 1] as usize]
    }
}
