//! The per-chunk kernels of the explicit solver. Each works on one fixed chunk of nodes,
//! sequentially, so that the solver's results do not depend on the thread count. They are
//! separate, non-inlined functions so that profiles name them.
//!
//! Forces are gathered "full-neighbour": every node evaluates each of its bonds from its own
//! copy of the bond's data (see `layout`). The two ends of a bond compute the same length,
//! strain, state transition and `f / l` bit for bit (IEEE subtraction is antisymmetric, so
//! `x_j - x_i` at one end is exactly minus the other's), which keeps Newton's third law and
//! the two state copies exact, while no per-bond force array has to be written and read back.
//! Each bond costs two evaluations but the step one pass over memory, with six independent
//! evaluations per node for the processor to overlap: measured faster than evaluating each
//! bond once (see the crate README).

use std::sync::atomic::{AtomicU8, AtomicU64, Ordering::Relaxed};

use dvib::{BondPotential, BondState, History, IntactLine};
use math::{Point, Vector};
use wide::f64x2;

use crate::kicks::{Damping, damping_of, damping_work, half_kick};
pub(crate) use crate::stats::NodeStats;
use crate::stats::{PartStats, empty_box, widen};
use crate::straight::{FastLine, PairTable, pair_at};

/// The bit of an incidence's state byte that says its history value is not zero (the value
/// is then in the `value` array). With it clear and the state intact the byte is 0, the only
/// case the fast path takes, so the fast path never reads the value array.
pub(crate) const VALUE_BIT: u8 = 0x80;

/// The incidence byte of a history (state code, and [`VALUE_BIT`] when the value is not 0).
#[inline]
pub(crate) fn code_of(h: History) -> u8 {
    h.state.code() | if h.value != 0.0 { VALUE_BIT } else { 0 }
}

/// The history of an incidence byte and, read only when the byte says so, its value bits.
#[inline]
pub(crate) fn decode(code: u8, value_bits: impl FnOnce() -> u64) -> History {
    let state = BondState::from_code(code & !VALUE_BIT).unwrap_or(BondState::Broken);
    let value = if code & VALUE_BIT != 0 { f64::from_bits(value_bits()) } else { 0.0 };
    History { state, value }
}

/// The history of incidence `p`.
#[inline]
pub(crate) fn history_at(code: u8, value: &[AtomicU64], p: usize) -> History {
    decode(code, || value[p].load(Relaxed))
}

/// Shared read-only data of the force pass.
pub(crate) struct ForceData<'a, L> {
    pub laws: &'a [L],
    /// Per law slot: the straight intact branch of the fast path.
    pub fast: &'a [FastLine],
    /// The same per pair of slots.
    pub pair: &'a PairTable,
    /// Per law slot: the intact branch is `g = D` with no state change for all
    /// `D <= linear_limit` (`-inf` where the law has no such branch).
    pub linear_limit: &'a [f64],
    /// Whether the pairs take their force factors from `pair` (both straight branches in one
    /// packed form) or as `g = D` (the linear branch only, a joint's lane to the lane-by-lane
    /// path): the first where many incidences are joints on their cap line, the second where
    /// few are (see [`crate::straight::lines_pay`]).
    pub lines: bool,
    /// Per law slot: for an intact bond with no history at `D <= steady_limit` the law's
    /// step is its force alone (`BondPotential::steady_intact_limit`; `-inf` where none).
    pub steady_limit: &'a [f64],
    /// Per law slot: below `line.below` an intact bond with no history gets `line.g(D)`
    /// (`BondPotential::intact_line_below`; `IntactLine::NONE` where none).
    pub line: &'a [IntactLine],
    /// Per law slot: [`BondPotential::free_apart`] and no bond friction (`ExplicitSolver`'s).
    pub free_apart: &'a [bool],
    pub x: &'a [Point],
    /// `v_{n+1/2}` when `previous`: the positions of the step before are `x - dt v`.
    pub v: &'a [Vector],
    pub dt: f64,
    pub previous: bool,
    pub adj_off: &'a [u32],
    pub other: &'a [u32],
    pub l0inv: &'a [f64],
    pub kl0: &'a [f64],
    pub law: &'a [u16],
    /// Incidence states ([`code_of`]); each is written only by its own node.
    pub state: &'a [AtomicU8],
    /// Incidence history values (f64 bits), valid where the state byte has [`VALUE_BIT`];
    /// each is written only by its own node.
    pub value: &'a [AtomicU64],
    pub fext: &'a [Vector],
    pub minv: &'a [Vector],
    pub mass: &'a [f64],
    /// Per node, the dashpots' half-kick factors `exp(-c h / m)`; empty without dashpots.
    pub quiet: &'a [Vector],
    /// Coulomb friction coefficient of broken and failed bonds in compression (0 for none).
    pub friction: f64,
    /// Whether loose grains rotate; then `w` (half-step angular velocities, rad/s) and `iinv`
    /// (inverse moments of inertia, 0 where a node is not loose) have an entry per node.
    pub rotation: bool,
    pub w: &'a [f64],
    pub iinv: &'a [f64],
    /// With rotation: the external (contact friction) torque per node (N m).
    pub text: &'a [f64],
    /// With rotation: the rolling resistance coefficient `mu_r` of broken bonds in
    /// compression (their relative spin resisted by a torque up to `mu_r (l / 2) |f_n|`).
    pub rolling: f64,
}

impl<L> Clone for ForceData<'_, L> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<L> Copy for ForceData<'_, L> {}

/// Force pass modes.
pub(crate) const FORCES: u8 = 0;
/// Forces, then the second half kick into `v_next`: the end of a full step.
pub(crate) const FINAL: u8 = 1;
/// Forces, both half kicks into `v_next` and the drift into `x_next` (a step inside a run).
pub(crate) const FUSED: u8 = 2;
/// `FUSED`, and the chunk's bounding box after the drift (`NodeStats::low`, `high`), so that
/// the walls' scan of the next step reads only the chunks that reach a wall instead of every
/// node (the tunnel's two roller walls were 7 % of its instructions).
pub(crate) const FUSED_WALLS: u8 = 3;

/// The law's view of a history: a broken or failed bond's value is its tangential force
/// (the frictional contact's, docs/physics.md section 8), not the law's.
#[inline]
pub(crate) fn law_history(h: History) -> History {
    if h.state.is_intact() { h } else { History { value: 0.0, ..h } }
}

/// The tangential force (N) of a broken or failed bond at `i`'s end after this step, and half
/// the work its slip dissipated (J): a spring of the bond's stiffness `k` on the relative
/// tangential displacement `delta`, limited to `mu |f_n|`, zero once the pair separates
/// (`f_n >= 0`). `delta` and `f_n` are the same bits at both ends, so `f_t` is too.
#[inline]
fn tangential(ft_old: f64, delta: f64, f_n: f64, k: f64, mu: f64) -> (f64, f64) {
    let ft = if f_n < 0.0 {
        let limit = mu * -f_n;
        (ft_old + k * delta).clamp(-limit, limit)
    } else {
        0.0
    };
    // The trapezoid work the pair's tangential forces absorbed, less the spring's energy change.
    let slip = 0.5 * (ft_old + ft) * delta - (ft * ft - ft_old * ft_old) / (2.0 * k);
    (ft, 0.5 * slip)
}

/// The rolling resistance of a broken bond in compression (`f_n < 0`) between spinning
/// grains, on `i` (N m): `contact::rolling_resistance` against the relative spin `w_i - w_o`,
/// lever `l / 2`, `count` the larger of the two ends' incidence counts and the contact
/// friction's default regularisation. The other end gets exactly the opposite bits.
#[inline]
fn rolling_torque<L>(data: &ForceData<'_, L>, i: usize, o: usize, l: f64, f_n: f64) -> f64 {
    let iinv = data.iinv[i] + data.iinv[o];
    if !(f_n < 0.0 && iinv > 0.0 && data.rolling > 0.0) {
        return 0.0;
    }
    let deg = |n: usize| data.adj_off[n + 1] - data.adj_off[n];
    let count = deg(i).max(deg(o)) as f64;
    let eta = contact::DEFAULT_FRICTION_REGULARISATION;
    contact::rolling_resistance(data.rolling, 0.5 * l, f_n, data.w[i] - data.w[o], iinv, count, data.dt, eta)
}

/// The slow path of one incidence: the law proper and, when the law's history changed, the
/// energy that change released (half of it: the other end adds the other half) and, for a
/// bond that left the intact state, the count; for a broken or failed bond with friction,
/// its tangential force. Returns the incidence's force on `i` (N), its torque on `i` (N m)
/// and the part of that torque that is rolling resistance (both 0 unless grains rotate).
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn slow_incidence<L: BondPotential>(
    data: &ForceData<'_, L>,
    i: usize,
    o: u32,
    p: usize,
    code: u8,
    (li, kl, lw): (f64, f64, u16),
    (dx, dy, l, d): (f64, f64, f64, f64),
    st: &mut PartStats,
) -> (Vector, f64, f64) {
    let stored = history_at(code, data.value, p);
    let old = law_history(stored);
    let law = &data.laws[lw as usize];
    let l0 = 1.0 / li;
    let mut new = old;
    let g = law.step(d, l0, &mut new);
    let (va, vb) = (data.v[i], data.v[o as usize]);
    if new != old {
        let released = if data.previous {
            let dxn = dx - data.dt * (vb.x - va.x);
            let dyn_ = dy - data.dt * (vb.y - va.y);
            let ln = (dxn * dxn + dyn_ * dyn_).sqrt();
            let dn = ln * li - 1.0;
            kl / li * (law.energy_factor(dn, l0, old) - law.energy_factor(d, l0, new))
                + 0.5 * kl * (law.force_factor(dn, l0, old) + g) * (l - ln)
        } else {
            kl / li * (law.energy_factor(d, l0, old) - law.energy_factor(d, l0, new))
        };
        st.released.add(0.5 * released);
        if old.state == BondState::Intact && new.state != BondState::Intact && (i as u32) < o {
            if lw & 1 == 0 {
                st.broken_intra += 1;
            } else {
                st.failed_inter += 1;
            }
        }
    }
    let s = kl * g / l;
    let mut f = Vector::new(s * dx, s * dy);
    let mut next = new;
    let (mut torque, mut roll) = (0.0, 0.0);
    if !new.state.is_intact() && (data.friction > 0.0 || stored.value != 0.0) {
        // perp(dx) / l: the tangent, and the relative tangential displacement of the step:
        // of the contact point (the midpoint), so with grains that spin, less their surface
        // speed there, l / 2 (w_i + w_o) (the same bits at both ends).
        let (tx, ty) = (-dy / l, dx / l);
        let mut rate = (vb.x - va.x) * tx + (vb.y - va.y) * ty;
        if data.rotation {
            rate -= 0.5 * l * (data.w[i] + data.w[o as usize]);
        }
        let delta = if data.previous { data.dt * rate } else { 0.0 };
        let ft_old = if old.state.is_intact() { 0.0 } else { stored.value };
        let (ft, slip) = tangential(ft_old, delta, kl * g, kl * li, data.friction);
        st.slip.add(slip);
        next.value = ft;
        f += Vector::new(ft * tx, ft * ty);
        // The force f_t t at the midpoint, lever l / 2: the same torque on both ends.
        torque = 0.5 * l * ft;
        if data.rotation {
            roll = rolling_torque(data, i, o as usize, l, kl * g);
            torque += roll;
        }
    }
    if next != stored {
        let c = code_of(next);
        data.state[p].store(c, Relaxed);
        if c & VALUE_BIT != 0 {
            data.value[p].store(next.value.to_bits(), Relaxed);
        }
    }
    (f, torque, roll)
}

/// An incidence off the linear fast path: an intact bond before any change of its history
/// gets its law's force alone, the same bits as the law's step: from the law's kept straight
/// branch where it is on one (the exponential cohesion's compression cap, whose `e^m` would
/// otherwise be evaluated at every incidence of every step), else from the law (the
/// exponential cohesion before its peak); anything else the slow path.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn other_incidence<L: BondPotential>(
    data: &ForceData<'_, L>,
    i: usize,
    o: u32,
    p: usize,
    (li, kl, lw): (f64, f64, u16),
    dx: Vector,
    (l, d): (f64, f64),
    st: &mut PartStats,
) -> (Vector, f64, f64) {
    let code = data.state[p].load(Relaxed);
    let line = &data.line[lw as usize];
    if code == 0 && d < line.below {
        ((kl * line.g(d) / l) * dx, 0.0, 0.0)
    } else if code == 0 && d <= data.steady_limit[lw as usize] {
        let g = data.laws[lw as usize].force_factor(d, 1.0 / li, decode(0, || 0));
        ((kl * g / l) * dx, 0.0, 0.0)
    } else if code != 0 && code & VALUE_BIT == 0 && d >= 0.0 && data.free_apart[lw as usize] {
        // Broken or failed and apart, without friction: the law's force is +0 and nothing
        // changes (`BondPotential::free_apart`), so this is `slow_incidence`'s result, bit for
        // bit, without its call and its dispatch to the law. (With friction the slot's flag is
        // off: the slow path keeps the tangential account's bits.)
        ((kl * 0.0 / l) * dx, 0.0, 0.0)
    } else {
        slow_incidence(data, i, o, p, code, (li, kl, lw), (dx.x, dx.y, l, d), st)
    }
}

/// A node's incidences `per_incidence[r]` without a bounds check: the CSR offsets rise and
/// end at the number of incidences (checked once, by `layout::build`), and every
/// per-incidence array has one entry per incidence.
#[inline(always)]
fn incidences<'a, T>(per_incidence: &'a [T], r: &std::ops::Range<usize>) -> &'a [T] {
    debug_assert!(r.start <= r.end && r.end <= per_incidence.len());
    // SAFETY: `start <= end <= len`, checked for every node by `layout::build`.
    unsafe { per_incidence.get_unchecked(r.clone()) }
}

/// `x[o]` without a bounds check: every incidence's other node is an internal node
/// (checked once, by `layout::build`), and `x` has one entry per node.
#[inline(always)]
fn node_at(x: &[Point], o: u32) -> Point {
    debug_assert!((o as usize) < x.len());
    // SAFETY: `o < x.len()`, checked for every incidence by `layout::build`.
    unsafe { *x.get_unchecked(o as usize) }
}

/// `per_slot[lw]` without a bounds check: every incidence's law slot is below the number of
/// laws (checked once, by `layout::build`), and `per_slot` has one entry per law.
#[inline(always)]
fn slot_at<T: Copy>(per_slot: &[T], lw: u16) -> T {
    debug_assert!((lw as usize) < per_slot.len());
    // SAFETY: `lw < per_slot.len()`, checked for every incidence by `layout::build`.
    unsafe { *per_slot.get_unchecked(lw as usize) }
}

/// Whether both lanes of `d` are at most their `limit`'s (false for a NaN lane): on x86-64
/// one compare and its mask (`cmpnlepd`, `movmskpd`), where wide's `simd_le(..).all()` costs
/// two instructions more per pair (the compiler negates the mask with integer compares).
#[inline(always)]
fn both_at_most(d: f64x2, limit: f64x2) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128d, _mm_cmpnle_pd, _mm_movemask_pd};
        let (d, limit): (__m128d, __m128d) = (bytemuck::cast(d), bytemuck::cast(limit));
        // SAFETY: SSE2 is part of the x86-64 baseline, so both instructions exist.
        unsafe { _mm_movemask_pd(_mm_cmpnle_pd(d, limit)) == 0 }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        d.simd_le(limit).all()
    }
}

/// The total force on internal node `i`: its external load plus `(f / l) (x_other - x_i)`
/// over its incidences in CSR order, updating their states; the torque of its broken bonds'
/// tangential forces and rolling resistance (N m), and the rolling resistance's part.
///
/// The incidences go two at a time: their square roots and divisions, the kernel's costly
/// operations, as one packed square root and one packed division (SSE2 on x86-64, two lanes
/// that round exactly as the scalar operations do), each lane's force factor from its law
/// slot's [`FastLine`](crate::straight::FastLine), then the forces are added in CSR order, so the bits are those of one
/// incidence at a time.
#[inline(always)]
fn node_force<L: BondPotential, const LINES: bool>(
    data: &ForceData<'_, L>,
    i: usize,
    st: &mut PartStats,
) -> (Vector, f64, f64) {
    let x = data.x;
    let xi = x[i];
    let mut f = data.fext[i];
    let mut torque = if data.rotation { data.text[i] } else { 0.0 };
    let mut roll = 0.0;
    let (start, end) = (data.adj_off[i] as usize, data.adj_off[i + 1] as usize);
    let r = start..end;
    let (other, l0inv, kl0) = (incidences(data.other, &r), incidences(data.l0inv, &r), incidences(data.kl0, &r));
    let (law, state) = (incidences(data.law, &r), incidences(data.state, &r));
    let limit_at = |lw: u16| if LINES { slot_at(data.fast, lw).limit } else { slot_at(data.linear_limit, lw) };
    let fast = |q: usize, d: f64| state[q].load(Relaxed) == 0 && d <= limit_at(law[q]);
    let (pair, shift) = (&data.pair.pairs[..], data.pair.shift);
    let pairs = other.chunks_exact(2).zip(l0inv.chunks_exact(2)).zip(kl0.chunks_exact(2));
    let pairs = pairs.zip(law.chunks_exact(2)).zip(state.chunks_exact(2));
    for (k, ((((o, li), kl), lw), sb)) in pairs.enumerate() {
        let q = 2 * k;
        let (a, b) = (node_at(x, o[0]) - xi, node_at(x, o[1]) - xi);
        // Written out, not `norm()`: nalgebra's adds the sum to 0 first, which costs an add.
        let l = f64x2::from_array([a.x * a.x + a.y * a.y, b.x * b.x + b.y * b.y]).sqrt();
        let d = l * f64x2::from_array([li[0], li[1]]) - f64x2::ONE;
        let (g, limit) = if LINES {
            let c = pair_at(pair, shift, lw[0], lw[1]);
            // `IntactLine::g`'s operations, lane by lane.
            (c.offset + c.slope * (d - c.below), c.limit)
        } else {
            (d, f64x2::from_array([limit_at(lw[0]), limit_at(lw[1])]))
        };
        let s = f64x2::from_array([kl[0], kl[1]]) * g / l;
        // Both intact with no history and on their straight branches: one test for the pair.
        let intact = sb[0].load(Relaxed) | sb[1].load(Relaxed) == 0;
        if intact && both_at_most(d, limit) {
            let s = s.to_array();
            f += s[0] * a;
            f += s[1] * b;
        } else {
            let (l, d, s) = (l.to_array(), d.to_array(), s.to_array());
            for (r, dx) in [(0, a), (1, b)] {
                if fast(q + r, d[r]) {
                    f += s[r] * dx;
                } else {
                    let k = (l0inv[q + r], kl0[q + r], law[q + r]);
                    let (fs, ts, rs) = other_incidence(data, i, other[q + r], start + q + r, k, dx, (l[r], d[r]), st);
                    f += fs;
                    torque += ts;
                    roll += rs;
                }
            }
        }
    }
    if other.len() % 2 == 1 {
        let q = other.len() - 1;
        let dx = x[other[q] as usize] - xi;
        let l = (dx.x * dx.x + dx.y * dx.y).sqrt();
        let d = l * l0inv[q] - 1.0;
        if fast(q, d) {
            let g = if LINES { slot_at(data.fast, law[q]).line.g(d) } else { d };
            f += (kl0[q] * g / l) * dx;
        } else {
            let k = (l0inv[q], kl0[q], law[q]);
            let (fs, ts, rs) = other_incidence(data, i, other[q], start + q, k, dx, (l, d), st);
            f += fs;
            torque += ts;
            roll += rs;
        }
    }
    (f, torque, roll)
}

/// The force pass over the nodes of `f` from internal node `base`, a node chunk or a part of
/// one (see `stats`; its report goes to `st`, and `base` says whether the part starts its
/// chunk), in `MODE` (see the modes). `f` receives the forces (in `FUSED` mode only at nodes
/// with a fixed component, whose reactions are needed); `v_next` and `x_next` as the mode says. With rotating grains,
/// `spin` receives the torques and the angular velocities after the mode's kicks (as `f`
/// and `v_next`), and holds each node's rolling resistance torque of the last pass, replaced
/// by this one's (their mean's work over the drift is the dissipation, the trapezoid rule as
/// for contact friction); otherwise its slices are empty.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn force_chunk<L: BondPotential, const MODE: u8>(
    data: ForceData<'_, L>,
    base: usize,
    f: &mut [Vector],
    v_next: &mut [Vector],
    x_next: &mut [Point],
    spin: (&mut [f64], &mut [f64], &mut [f64]),
    h: f64,
    dt: f64,
    damp: Damping,
    st: &mut PartStats,
) {
    st.start(base.is_multiple_of(crate::solver::NODE_CHUNK));
    let (mut low, mut high) = empty_box();
    let len = f.len();
    let (tq, w_next, roll_last) = spin;
    // The chunk's own nodes as slices of its length, so that reading them needs no bounds checks.
    let r = base..base + len;
    let (v_next, x_next) = (&mut v_next[..len], &mut x_next[..len]);
    let (vs, xs, minvs, masses) = (&data.v[r.clone()], &data.x[r.clone()], &data.minv[r.clone()], &data.mass[r]);
    for k in 0..len {
        let i = base + k;
        let (fi, ti, ri) =
            if data.lines { node_force::<L, true>(&data, i, st) } else { node_force::<L, false>(&data, i, st) };
        if data.rotation {
            if data.previous {
                // `slip - x` is `slip + -x`, bit for bit.
                st.slip.add(-(0.5 * (roll_last[k] + ri) * data.w[i] * data.dt));
            }
            roll_last[k] = ri;
            tq[k] = ti;
            let ii = data.iinv[i];
            w_next[k] = match MODE {
                FORCES => data.w[i],
                FINAL => data.w[i] + h * ti * ii,
                _ => data.w[i] + h * ti * ii + h * ti * ii,
            };
        }
        match MODE {
            FORCES => f[k] = fi,
            FINAL => {
                f[k] = fi;
                let w = vs[k];
                let mut v = w;
                let (damp, q) = damping_of(damp, data.quiet.get(i).copied());
                let removed = half_kick(&mut v, fi, minvs[k], h, damp, q);
                if damp.active {
                    st.damping.add(damping_work(removed, w, masses[k]));
                }
                v_next[k] = v;
            }
            _ => {
                let (mi, m) = (minvs[k], masses[k]);
                if mi.x == 0.0 || mi.y == 0.0 {
                    f[k] = fi;
                }
                let w = vs[k];
                let mut v = w;
                let (damp, q) = damping_of(damp, data.quiet.get(i).copied());
                let removed = half_kick(&mut v, fi, mi, h, damp, q);
                let removed_next = half_kick(&mut v, fi, mi, h, damp, q);
                if damp.active {
                    st.damping.add(damping_work(removed, w, m));
                    st.damping_next.add(damping_work(removed_next, v, m));
                }
                v_next[k] = v;
                x_next[k] = xs[k] + dt * v;
                if MODE == FUSED_WALLS {
                    widen(&mut low, &mut high, x_next[k]);
                }
            }
        }
    }
    (st.low, st.high) = (low, high);
}

/// Strain energy of the bonds owned (lower end) by the node chunk at `base` (J).
#[inline(never)]
pub(crate) fn strain_chunk<L: BondPotential>(data: ForceData<'_, L>, base: usize, len: usize) -> f64 {
    let mut e = 0.0;
    for i in base..base + len {
        let xi = data.x[i];
        for p in data.adj_off[i] as usize..data.adj_off[i + 1] as usize {
            let o = data.other[p];
            if (o as usize) < i {
                continue;
            }
            let dx = data.x[o as usize] - xi;
            let d = (dx.x * dx.x + dx.y * dx.y).sqrt() * data.l0inv[p] - 1.0;
            let h = history_at(data.state[p].load(Relaxed), data.value, p);
            let l0 = 1.0 / data.l0inv[p];
            e += data.kl0[p] / data.l0inv[p] * data.laws[data.law[p] as usize].energy_factor(d, l0, law_history(h));
            if !h.state.is_intact() && h.value != 0.0 {
                // The tangential spring of a broken bond in contact: f_t^2 / (2 k).
                e += h.value * h.value / (2.0 * data.kl0[p] * data.l0inv[p]);
            }
        }
    }
    e
}
