//! Conversion of a [`Model`] into the solver's structure-of-arrays, with validation.
//!
//! Internal order: nodes in scanline bands of their reference positions (ties by model
//! index). Bonds live in a CSR of node -> incident bonds ("incidences"): every bond appears
//! twice, once at each end, with its own copy of `1 / l0`, `k l0`, law slot and state; a
//! node's incidences are sorted by the other node's internal index. The incidence data are separate arrays (structure of arrays:
//! measured twice as fast at 4e6 bonds as one 24-byte record per incidence). The model is
//! taken by value and its parts are dropped as soon as they have been converted, which keeps the peak
//! memory of the conversion low.

use std::sync::Arc;
use std::sync::atomic::AtomicU8;

use dvib::{BondKind, Model};

use crate::error::SolveError;
use crate::huge;

/// The law slot of a bond ([`dvib::law_slot`]), `None` on overflow.
fn slot(material: usize, kind: BondKind) -> Option<usize> {
    material.checked_mul(2)?.checked_add(kind as usize)
}

/// Node -> incident bonds (CSR), each bond once at each end with its own copy of what the
/// kernel reads, in internal node order.
pub(crate) struct Incidences {
    /// CSR offsets into the incidence arrays, one per internal node plus one.
    pub adj_off: Vec<u32>,
    /// The other node (internal index).
    pub other: Vec<u32>,
    /// 1 / l0 (1/m).
    pub l0inv: Vec<f64>,
    /// k l0 (N).
    pub kl0: Vec<f64>,
    /// Law slot.
    pub law: Vec<u16>,
    /// History byte (`kernel::code_of`); each written only by its own node.
    pub state: Vec<AtomicU8>,
    /// History value (f64 bits), valid where the byte says so; each written only by its own
    /// node. Allocated zeroed and never written where the byte has no value, so that the
    /// pages of a region without history values are never resident (most of a model, where
    /// only what is broken and in contact has one).
    pub value: huge::ZeroedAtomics,
}

impl Incidences {
    /// What the force pass relies on when it reads without bounds checks (the kernel's
    /// `incidences`, `node_at` and `slot_at`): the offsets rise from 0 to the number of
    /// incidences, one per node plus one; every per-incidence array has one entry per
    /// incidence; every other node is below `n_nodes` and every law slot below `n_laws`.
    pub(crate) fn is_sound(&self, n_nodes: usize, n_laws: usize) -> bool {
        let m = self.other.len();
        self.adj_off.len() == n_nodes + 1
            && self.adj_off.first() == Some(&0)
            && self.adj_off.last().map(|&e| e as usize) == Some(m)
            && self.adj_off.windows(2).all(|w| w[0] <= w[1])
            && [self.l0inv.len(), self.kl0.len(), self.law.len(), self.state.len(), self.value.len()]
                .iter()
                .all(|&l| l == m)
            && self.other.iter().all(|&o| (o as usize) < n_nodes)
            && self.law.iter().all(|&l| (l as usize) < n_laws)
    }
}

/// Model bond -> where the solver keeps it.
pub(crate) struct BondIndex {
    /// Its incidence at the end with the lower internal index.
    pub pos: Vec<u32>,
    /// Its incidence at the other end (whose other node is the one that owns `pos`: the
    /// lower end, [`BondIndex::lower`]).
    pub mirror: Vec<u32>,
}

impl BondIndex {
    /// The internal node at model bond `b`'s lower end, which owns its incidence `pos[b]`.
    #[inline]
    pub fn lower(&self, inc: &Incidences, b: usize) -> usize {
        inc.other[self.mirror[b] as usize] as usize
    }
}

pub(crate) struct Layout {
    /// Internal node -> model node.
    pub node_of: Vec<u32>,
    /// Model node -> internal node.
    pub node_at: Vec<u32>,
    /// Reference positions (m), internal order.
    pub x0: Arc<[math::Point]>,
    /// Lumped masses (kg), internal order.
    pub mass: Arc<[f64]>,
    pub inc: Incidences,
    pub bonds: BondIndex,
}

/// The median initial length of (up to 65536 evenly spaced) bonds (m); 0 without bonds.
fn typical_length(model: &Model) -> f64 {
    let nb = model.bonds.len();
    if nb == 0 {
        return 0.0;
    }
    let stride = nb.div_ceil(65536);
    let mut l: Vec<f64> =
        model.bonds.iter().step_by(stride).map(|b| b.l0).filter(|l| l.is_finite() && *l > 0.0).collect();
    if l.is_empty() {
        return 0.0;
    }
    let mid = l.len() / 2;
    *l.select_nth_unstable_by(mid, f64::total_cmp).1
}

pub(crate) fn build(mut model: Model, n_laws: usize) -> Result<Layout, SolveError> {
    let n = model.nodes.len();
    let nb = model.bonds.len();
    if model.mass.len() != n {
        return Err(SolveError::InvalidModel { what: format!("{} nodes but {} masses", n, model.mass.len()) });
    }
    if n >= u32::MAX as usize || nb >= (u32::MAX / 2) as usize || model.cells.len() >= u32::MAX as usize {
        return Err(SolveError::InvalidModel {
            what: format!("{n} nodes, {nb} bonds: at most 2^32 - 2 nodes and 2^31 - 1 bonds are supported"),
        });
    }
    for (i, (p, &m)) in model.nodes.iter().zip(&model.mass).enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(SolveError::InvalidNode { node: i, what: format!("position {p:?} is not finite") });
        }
        if !(m.is_finite() && m > 0.0) {
            return Err(SolveError::InvalidNode {
                node: i,
                what: format!("mass {m} kg: a lumped mass must be finite and > 0"),
            });
        }
    }

    // Cells: keep only a tag table (bonds name their cell by tag).
    let mut tags: Vec<(usize, u32)> = Vec::with_capacity(model.cells.len());
    for (c, cell) in model.cells.iter().enumerate() {
        if !(cell.volume.is_finite() && cell.volume > 0.0) {
            return Err(SolveError::InvalidCell {
                cell: c,
                what: format!("volume {} m^3 must be finite and > 0", cell.volume),
            });
        }
        tags.push((cell.tag, c as u32));
    }
    model.cells = Vec::new();
    tags.sort_unstable();
    if let Some(w) = tags.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(SolveError::InvalidCell {
            cell: w[1].1 as usize,
            what: format!("tag {} is used by cells {} and {}", w[0].0, w[0].1, w[1].1),
        });
    }
    // Whether a tag is a cell's: a flag per tag where the tags are dense (a model file's run
    // from 1 to the number of cells), else a search of the sorted tags (a search per bond was
    // most of this function's time at 1e6 bonds).
    let top = tags.last().map_or(0, |t| t.0);
    let flags = (top <= 4 * tags.len() + 1024).then(|| {
        let mut flags = vec![false; top + 1];
        for &(t, _) in &tags {
            flags[t] = true;
        }
        flags
    });
    let is_cell = |tag: usize| match &flags {
        Some(flags) => flags.get(tag).copied().unwrap_or(false),
        None => tags.binary_search_by_key(&tag, |&(t, _)| t).is_ok(),
    };

    // Node order: scanlines. Bands one typical bond length wide across the longer side of
    // the bounding box, nodes sorted along each band: the neighbours of a node then lie in
    // its own and the two adjacent bands, a window of three short rows that stays in cache
    // and that the hardware prefetchers follow. (Measured against a Hilbert curve on the
    // 4e6-bond plate: 20 % faster; see the README of the crate.)
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &model.nodes {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    // The band axis is the longer side, so that the rows along the other side are short.
    let (band_axis, row_axis) = if hi[0] - lo[0] >= hi[1] - lo[1] { (0, 1) } else { (1, 0) };
    let band = typical_length(&model);
    let inv_band = if band > 0.0 && band.is_finite() { 1.0 / band } else { 0.0 };
    let row_span = hi[row_axis] - lo[row_axis];
    let row_scale = if row_span > 0.0 && row_span.is_finite() { 4294967295.0 / row_span } else { 0.0 };
    let mut keys: Vec<(u64, u32)> = model
        .nodes
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // Rounded, not floored: on a structured mesh a row of nodes sits exactly on a band
            // centre and round-off cannot split it.
            let b = ((p[band_axis] - lo[band_axis]) * inv_band + 0.5).floor().clamp(0.0, u32::MAX as f64) as u64;
            let r = ((p[row_axis] - lo[row_axis]) * row_scale).clamp(0.0, 4294967295.0) as u64;
            ((b << 32) | r, i as u32)
        })
        .collect();
    keys.sort_unstable();
    let node_of: Vec<u32> = keys.iter().map(|&(_, i)| i).collect();
    drop(keys);
    let mut node_at = vec![0u32; n];
    for (k, &i) in node_of.iter().enumerate() {
        node_at[i as usize] = k as u32;
    }
    // Shared with contact, which reads them too.
    let x0: Arc<[math::Point]> = node_of.iter().map(|&i| model.nodes[i as usize]).collect();
    let mass: Arc<[f64]> = node_of.iter().map(|&i| model.mass[i as usize]).collect();
    model.nodes = Vec::new();
    model.mass = Vec::new();
    model.node_tags = Vec::new();
    model.body = Vec::new();
    model.block = Vec::new();

    // Bonds: validate, then order by internal end nodes (lower first).
    let mut order: Vec<(u64, u32)> = Vec::with_capacity(nb);
    for (b, bond) in model.bonds.iter().enumerate() {
        let [a, c] = bond.nodes;
        if a >= n || c >= n {
            return Err(SolveError::InvalidBond {
                bond: b,
                what: format!("node {} does not exist ({n} nodes)", a.max(c)),
            });
        }
        if a == c {
            return Err(SolveError::InvalidBond { bond: b, what: format!("both ends are node {a}") });
        }
        if !(bond.l0.is_finite() && bond.l0 > 0.0) {
            return Err(SolveError::InvalidBond {
                bond: b,
                what: format!("initial length l0 = {} m must be finite and > 0", bond.l0),
            });
        }
        if !(bond.stiffness.is_finite() && bond.stiffness >= 0.0) {
            return Err(SolveError::InvalidBond {
                bond: b,
                what: format!("stiffness {} N/m must be finite and >= 0", bond.stiffness),
            });
        }
        match slot(bond.material, bond.kind) {
            Some(s) if s < n_laws => {}
            _ => {
                return Err(SolveError::InvalidBond {
                    bond: b,
                    what: format!(
                        "material {} ({:?}) needs law slot 2 * material + kind, but {n_laws} laws \
                         were given",
                        bond.material, bond.kind
                    ),
                });
            }
        }
        if !is_cell(bond.cell) {
            return Err(SolveError::InvalidBond {
                bond: b,
                what: format!("cell tag {} is not a cell of the model", bond.cell),
            });
        }
        let (ia, ic) = (node_at[a], node_at[c]);
        let (p, q) = if ia < ic { (ia, ic) } else { (ic, ia) };
        order.push(((u64::from(p) << 32) | u64::from(q), b as u32));
    }
    order.sort_unstable();

    // CSR: walking the bonds in this order fills each node's incidences by increasing other
    // node (first those from lower nodes, then its own bonds to higher ones).
    let mut adj_off = huge::filled(n + 1, 0u32);
    for &(key, _) in &order {
        adj_off[(key >> 32) as usize + 1] += 1;
        adj_off[(key as u32) as usize + 1] += 1;
    }
    for k in 0..n {
        adj_off[k + 1] += adj_off[k];
    }
    let mut fill: Vec<u32> = adj_off[..n].to_vec();
    let mut other = huge::filled(2 * nb, 0u32);
    let mut l0inv = huge::filled(2 * nb, 0.0f64);
    let mut kl0 = huge::filled(2 * nb, 0.0f64);
    let mut law = huge::filled(2 * nb, 0u16);
    let mut bond_pos = huge::filled(nb, 0u32);
    let mut bond_mirror = huge::filled(nb, 0u32);
    for &(key, b) in &order {
        let bond = &model.bonds[b as usize];
        let (i, j) = ((key >> 32) as u32, key as u32);
        let (li, kl) = (1.0 / bond.l0, bond.stiffness * bond.l0);
        // In range: checked above, and n_laws <= 65536 is checked by the caller.
        let lw = slot(bond.material, bond.kind).unwrap_or(0) as u16;
        let (pi, pj) = (fill[i as usize], fill[j as usize]);
        fill[i as usize] += 1;
        fill[j as usize] += 1;
        for (pos, o) in [(pi, j), (pj, i)] {
            let pos = pos as usize;
            other[pos] = o;
            l0inv[pos] = li;
            kl0[pos] = kl;
            law[pos] = lw;
        }
        bond_pos[b as usize] = pi;
        bond_mirror[b as usize] = pj;
    }
    drop(order);
    drop(fill);
    model.bonds = Vec::new();

    let state = huge::collect((0..2 * nb).map(|_| AtomicU8::new(0)));
    let value = huge::ZeroedAtomics::new(2 * nb);
    let inc = Incidences { adj_off, other, l0inv, kl0, law, state, value };
    // True by construction; checked because the force pass reads on it without bounds checks.
    assert!(inc.is_sound(n, n_laws), "the incidence layout breaks the force pass's invariants");
    Ok(Layout { node_of, node_at, x0, mass, inc, bonds: BondIndex { pos: bond_pos, mirror: bond_mirror } })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::Plate;

    /// A plate's layout holds the force pass's invariants, and each kind of breach is seen.
    #[test]
    fn incidences_are_sound_and_breaches_are_seen() {
        let model = Plate::new(3, 2, 1.0, 1.0).build();
        let n = model.nodes.len();
        let mut inc = build(model, 2).expect("a valid plate").inc;
        assert!(inc.is_sound(n, 2));
        assert!(!inc.is_sound(n + 1, 2), "one offset per node plus one");
        assert!(!inc.is_sound(n, 0), "law slots below the number of laws");
        let o = inc.other[0];
        inc.other[0] = n as u32;
        assert!(!inc.is_sound(n, 2), "other nodes below the number of nodes");
        inc.other[0] = o;
        inc.adj_off.swap(1, 2);
        assert!(inc.adj_off[1] > inc.adj_off[2]);
        assert!(!inc.is_sound(n, 2), "rising offsets");
        inc.adj_off.swap(1, 2);
        inc.kl0.pop();
        assert!(!inc.is_sound(n, 2), "one entry per incidence in every array");
    }
}
