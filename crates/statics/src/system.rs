//! The discrete system: degrees of freedom (two per node, fixed ones eliminated), the sparse
//! pattern of the tangent over the free ones (compressed columns, both triangles), and the
//! assembly of the internal forces and of the consistent bond tangent
//!
//! ```text
//! K_b = k_t n (x) n + (f / l) (I - n (x) n)
//! ```
//!
//! (docs/physics.md, section 4) into the pattern's value array through positions computed once.

use crate::error::StaticError;
use dvib::{BondPotential, History, Model};
use math::Vector;

/// No equation: a fixed component.
pub(crate) const FIXED: u32 = u32::MAX;

/// The free-dof numbering and the tangent's sparse pattern.
pub struct System {
    /// Equation number of each global dof `2 * node + component`, [`FIXED`] where fixed.
    pub(crate) eq: Vec<u32>,
    /// Number of free dofs (equations).
    pub(crate) free: usize,
    /// Compressed-column pattern of the tangent over the free dofs (both triangles, rows
    /// sorted in each column).
    pub(crate) col_ptr: Vec<usize>,
    pub(crate) row_idx: Vec<usize>,
    /// Per bond, the 16 positions in the value array of its 4x4 block (local dofs
    /// `[ix, iy, jx, jy]`, column-major), [`FIXED`] where a dof is fixed.
    pub(crate) slots: Vec<u32>,
}

impl System {
    /// Number the free dofs in node order and build the pattern of the bonds' blocks.
    pub fn new(model: &Model, fixed: &[bool]) -> Result<Self, StaticError> {
        let n = model.nodes.len();
        let mut eq = vec![FIXED; 2 * n];
        let mut free = 0usize;
        for (g, e) in eq.iter_mut().enumerate() {
            if !fixed[g] {
                *e = free as u32;
                free += 1;
            }
        }
        // Node adjacency (with the node itself), sorted, as compressed rows.
        let mut degree = vec![1usize; n];
        for b in &model.bonds {
            degree[b.nodes[0]] += 1;
            degree[b.nodes[1]] += 1;
        }
        let mut start = Vec::with_capacity(n + 1);
        start.push(0usize);
        for d in &degree {
            start.push(start.last().unwrap() + d);
        }
        let mut adj = vec![0u32; *start.last().unwrap()];
        let mut fill = start[..n].to_vec();
        for i in 0..n {
            adj[fill[i]] = i as u32;
            fill[i] += 1;
        }
        for b in &model.bonds {
            let [i, j] = b.nodes;
            adj[fill[i]] = j as u32;
            fill[i] += 1;
            adj[fill[j]] = i as u32;
            fill[j] += 1;
        }
        let mut nbr_start = Vec::with_capacity(n + 1);
        let mut nbrs = Vec::with_capacity(adj.len());
        nbr_start.push(0usize);
        for i in 0..n {
            let s = &mut adj[start[i]..start[i + 1]];
            s.sort_unstable();
            let mut last = u32::MAX;
            for &v in s.iter() {
                if v != last {
                    nbrs.push(v);
                    last = v;
                }
            }
            nbr_start.push(nbrs.len());
        }
        // Columns of the free dofs in equation order (= global dof order).
        let mut col_ptr = Vec::with_capacity(free + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0usize);
        for g in 0..2 * n {
            if eq[g] == FIXED {
                continue;
            }
            let node = g / 2;
            for &m in &nbrs[nbr_start[node]..nbr_start[node + 1]] {
                for c in 0..2 {
                    let e = eq[2 * m as usize + c];
                    if e != FIXED {
                        row_idx.push(e as usize);
                    }
                }
            }
            col_ptr.push(row_idx.len());
        }
        if row_idx.len() >= FIXED as usize {
            return Err(StaticError::TooLarge(row_idx.len()));
        }
        let mut slots = Vec::with_capacity(16 * model.bonds.len());
        for b in &model.bonds {
            let [i, j] = b.nodes;
            let dofs = [2 * i, 2 * i + 1, 2 * j, 2 * j + 1];
            for q in 0..4 {
                for p in 0..4 {
                    let (r, c) = (eq[dofs[p]], eq[dofs[q]]);
                    if r == FIXED || c == FIXED {
                        slots.push(FIXED);
                        continue;
                    }
                    let col = &row_idx[col_ptr[c as usize]..col_ptr[c as usize + 1]];
                    let at = col.binary_search(&(r as usize)).expect("a bond's entry is in the pattern");
                    slots.push((col_ptr[c as usize] + at) as u32);
                }
            }
        }
        Ok(System { eq, free, col_ptr, row_idx, slots })
    }

    /// Number of stored entries of the tangent (both triangles).
    pub fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }

    /// Number of free dofs.
    pub fn free(&self) -> usize {
        self.free
    }
}

/// One bond's current geometry and force.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BondEval {
    /// Current vector from node i to node j (m).
    pub dx: Vector,
    /// Current length (m).
    pub l: f64,
    /// Strain D = l / l0 - 1.
    pub d: f64,
    /// Force (N, tension positive).
    pub f: f64,
}

/// What the bond loop needs of the model, flattened.
pub(crate) struct Bonds<'a, L> {
    pub model: &'a Model,
    pub laws: &'a [L],
    /// Law index of each bond.
    pub law: &'a [u32],
    /// Reference length `|X_j - X_i|` of each bond, from the node coordinates (m).
    pub ref_len: &'a [f64],
}

/// Reference lengths of the bonds from the node coordinates.
pub(crate) fn reference_lengths(model: &Model) -> Vec<f64> {
    model
        .bonds
        .iter()
        .map(|b| {
            let d = model.nodes[b.nodes[1]] - model.nodes[b.nodes[0]];
            d.x.hypot(d.y)
        })
        .collect()
}

impl<L: BondPotential> Bonds<'_, L> {
    /// The bond's geometry and force. The strain is computed from the displacements,
    /// `l - L = (2 dX.du + du.du) / (l + L)`, not as `l / l0 - 1` from positions: at the
    /// strains of statics (1e-4) the difference of two nearly equal lengths would lose four
    /// digits, and the Newton residual would stall near 1e-11 of the load instead of 1e-15.
    #[inline]
    pub fn eval(&self, b: usize, u: &[f64], state: History) -> BondEval {
        let bond = &self.model.bonds[b];
        let [i, j] = bond.nodes;
        let (pi, pj) = (self.model.nodes[i], self.model.nodes[j]);
        let big = pj - pi;
        let du = Vector::new(u[2 * j] - u[2 * i], u[2 * j + 1] - u[2 * i + 1]);
        let dx = big + du;
        let l = dx.x.hypot(dx.y);
        let lref = self.ref_len[b];
        // `du.x * du.x + du.y * du.y` written out: added one at a time, as in `l^2 - L^2`.
        let stretch = (2.0 * big.dot(&du) + du.x * du.x + du.y * du.y) / (l + lref);
        let d = (lref - bond.l0) / bond.l0 + stretch / bond.l0;
        let f = self.laws[self.law[b] as usize].force(bond.stiffness, bond.l0, d, state);
        BondEval { dx, l, d, f }
    }

    /// Internal forces `F_int(u)` at every global dof (N). Errors on a zero-length bond or a
    /// non-finite force (the bond index).
    pub fn internal_forces(&self, u: &[f64], states: &[History], out: &mut [f64]) -> Result<(), usize> {
        out.fill(0.0);
        for b in 0..self.model.bonds.len() {
            let e = self.eval(b, u, states[b]);
            if !(e.l > 0.0) || !e.f.is_finite() {
                return Err(b);
            }
            let [i, j] = self.model.bonds[b].nodes;
            let (fx, fy) = (e.f * e.dx.x / e.l, e.f * e.dx.y / e.l);
            out[2 * i] -= fx;
            out[2 * i + 1] -= fy;
            out[2 * j] += fx;
            out[2 * j + 1] += fy;
        }
        Ok(())
    }

    /// Internal forces and the consistent tangent's values (in the pattern of `sys`).
    pub fn assemble(
        &self,
        sys: &System,
        u: &[f64],
        states: &[History],
        forces: &mut [f64],
        values: &mut [f64],
    ) -> Result<(), usize> {
        forces.fill(0.0);
        values.fill(0.0);
        for b in 0..self.model.bonds.len() {
            let bond = &self.model.bonds[b];
            let e = self.eval(b, u, states[b]);
            if !(e.l > 0.0) || !e.f.is_finite() {
                return Err(b);
            }
            let [i, j] = bond.nodes;
            let n = e.dx / e.l;
            let (fx, fy) = (e.f * n.x, e.f * n.y);
            forces[2 * i] -= fx;
            forces[2 * i + 1] -= fy;
            forces[2 * j] += fx;
            forces[2 * j + 1] += fy;
            let kt = self.laws[self.law[b] as usize].tangent(bond.stiffness, bond.l0, e.d, states[b]);
            let g = e.f / e.l;
            if !kt.is_finite() {
                return Err(b);
            }
            // K_b = kt n n^T + g (I - n n^T)
            let kb = [
                [kt * n[0] * n[0] + g * (1.0 - n[0] * n[0]), (kt - g) * n[0] * n[1]],
                [(kt - g) * n[0] * n[1], kt * n[1] * n[1] + g * (1.0 - n[1] * n[1])],
            ];
            let slots = &sys.slots[16 * b..16 * b + 16];
            for q in 0..4 {
                for p in 0..4 {
                    let s = slots[4 * q + p];
                    if s == FIXED {
                        continue;
                    }
                    let sign = if (p < 2) == (q < 2) { 1.0 } else { -1.0 };
                    values[s as usize] += sign * kb[p % 2][q % 2];
                }
            }
        }
        Ok(())
    }
}
