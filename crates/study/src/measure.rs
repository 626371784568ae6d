//! What the study measures in the stages' output files: the closed-form checks (patch test,
//! bar wave speed, Kirsch hoop stress), the deepest block embedment and the tunnel roof's
//! sag. Each function takes parsed files and returns numbers; the runner does the I/O.

use anyhow::{Context, Result, anyhow, bail};
use msh::{DataBlock, Mesh};

/// Node coordinates (x, y) in file order.
pub fn positions(m: &Mesh) -> Vec<[f64; 2]> {
    m.nodes.iter().map(|n| [n.xyz[0], n.xyz[1]]).collect()
}

/// The `$NodeData` blocks of one field, in file order (one per frame).
pub fn node_frames<'a>(m: &'a Mesh, name: &str) -> Vec<&'a DataBlock> {
    m.node_data.iter().filter(|b| b.name == name).collect()
}

/// A 2-vector node field aligned with the file's node order.
pub fn aligned(m: &Mesh, b: &DataBlock) -> Result<Vec<[f64; 2]>> {
    let index = m.node_index();
    let mut out = vec![[f64::NAN; 2]; m.nodes.len()];
    for (tag, v) in b.iter() {
        let i = index.get(tag).ok_or_else(|| anyhow!("field `{}` names node {tag}, which the file lacks", b.name))?;
        out[i] = [v[0], v[1]];
    }
    if out.iter().any(|v| !v[0].is_finite() || !v[1].is_finite()) {
        bail!("field `{}` misses nodes or holds a non-finite value", b.name);
    }
    Ok(out)
}

/// The last frame of a node field.
pub fn last_node_field(m: &Mesh, name: &str) -> Result<Vec<[f64; 2]>> {
    let b = node_frames(m, name).pop().ok_or_else(|| anyhow!("no `{name}` node field"))?;
    aligned(m, b)
}

/// Patch test (docs/physics.md, section 7) on a plate lx x ly with rollers on xmin and ymin and a
/// pressure on xmax: (E_eff / E, nu_eff) in plane stress, from the mean displacements of the
/// loaded side and the top (a testing machine's global measurement).
pub fn patch(m: &Mesh, (lx, ly): (f64, f64), pressure: f64, e: f64) -> Result<(f64, f64)> {
    let x = positions(m);
    let u = last_node_field(m, "displacement")?;
    let mean = |pick: &dyn Fn(&[f64; 2]) -> bool, c: usize| -> Result<f64> {
        let v: Vec<f64> = x.iter().zip(&u).filter(|(p, _)| pick(p)).map(|(_, d)| d[c]).collect();
        if v.len() < 3 {
            bail!("too few nodes on a side of the patch");
        }
        Ok(v.iter().sum::<f64>() / v.len() as f64)
    };
    let tol = 1e-9 * lx.max(ly);
    let exx = mean(&|p| (p[0] - lx).abs() < tol, 0)? / lx;
    let eyy = mean(&|p| (p[1] - ly).abs() < tol, 1)? / ly;
    Ok((-pressure / exx / e, -eyy / exx))
}

/// Bar wave speed: a strip of length `l`, rollers at x = 0, a step pressure on x = l from
/// t = 0. The free end's mean displacement is a triangle wave between 0 and 2 p l / E of
/// period 4 l / c; its up-crossings of the middle level p l / E (linearly interpolated between
/// frames) are one period apart, so c = 4 l / period (the level's own error cancels between
/// two up-crossings). Returns (c, number of periods used).
pub fn wave_speed(m: &Mesh, l: f64, pressure: f64, e: f64) -> Result<(f64, usize)> {
    let x = positions(m);
    let end: Vec<usize> = (0..x.len()).filter(|&i| (x[i][0] - l).abs() < 1e-9 * l).collect();
    if end.len() < 2 {
        bail!("too few nodes at the free end");
    }
    let mut series = Vec::new();
    for b in node_frames(m, "displacement") {
        let u = aligned(m, b)?;
        series.push((b.time, end.iter().map(|&i| u[i][0]).sum::<f64>() / end.len() as f64));
    }
    // The end moves towards -x under pressure: use the magnitude.
    let level = pressure * l / e;
    let mut ups = Vec::new();
    for w in series.windows(2) {
        let ((t0, u0), (t1, u1)) = (w[0], w[1]);
        let (a, b) = (-u0 - level, -u1 - level);
        if a < 0.0 && b >= 0.0 {
            ups.push(t0 + (t1 - t0) * (-a) / (b - a));
        }
    }
    if ups.len() < 2 {
        bail!("the free end crossed its middle level {} times: the run is shorter than a period", ups.len());
    }
    let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    Ok((4.0 * l / period, ups.len() - 1))
}

/// Kirsch (docs/physics.md, section 7): a quarter plate with a hole of radius `a` at the origin,
/// far-field stresses sx, sy. The hoop stress averaged (area-weighted) over the cells with a
/// node on the wall (r < a + h/10) within 15 degrees of each axis, from the file's `stress`
/// field (the unmerged model's virial, dvib::Model::stress_shares). Returns the relative
/// errors at the crown (theta = 90 deg, Kirsch 3 sx - sy) and the springline (theta = 0,
/// 3 sy - sx).
pub fn kirsch(m: &Mesh, a: f64, h: f64, (sx, sy): (f64, f64)) -> Result<(f64, f64)> {
    let x = positions(m);
    let nodes = m.node_index();
    let stress = m.element_data.iter().rfind(|b| b.name == "stress").ok_or_else(|| anyhow!("no `stress` field"))?;
    let elements = m.element_index();
    let on_wall: Vec<bool> = x.iter().map(|p| p[0].hypot(p[1]) < a + 0.1 * h).collect();
    let window = 15f64.to_radians();
    let (mut crown, mut spring) = ([0.0f64; 2], [0.0f64; 2]);
    for (tag, s) in stress.iter() {
        let e = &m.elements[elements.get(tag).context("stress names an element the file lacks")?];
        if e.nodes.len() != 3 {
            continue;
        }
        let n: Vec<usize> =
            e.nodes.iter().map(|t| nodes.get(*t).context("element names a missing node")).collect::<Result<_>>()?;
        if !n.iter().any(|&i| on_wall[i]) {
            continue;
        }
        let (p, q, r) = (x[n[0]], x[n[1]], x[n[2]]);
        let area = 0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])).abs();
        let (cx, cy) = ((p[0] + q[0] + r[0]) / 3.0, (p[1] + q[1] + r[1]) / 3.0);
        let th = cy.atan2(cx);
        let (st, ct) = th.sin_cos();
        let hoop = s[0] * st * st + s[4] * ct * ct - 2.0 * s[1] * st * ct;
        let acc = if th > std::f64::consts::FRAC_PI_2 - window {
            &mut crown
        } else if th < window {
            &mut spring
        } else {
            continue;
        };
        acc[0] += area * hoop;
        acc[1] += area;
    }
    if crown[1] == 0.0 || spring[1] == 0.0 {
        bail!("no cell on the wall near an axis");
    }
    let (kc, ks) = (3.0 * sx - sy, 3.0 * sy - sx);
    Ok(((crown[0] / crown[1] - kc) / kc, (spring[0] / spring[1] - ks) / ks))
}

/// The deepest block embedment sampled at the frames: over every frame and every inter-block
/// bond (intact or failed: a failed bond keeps its compressive branch), the largest
/// shortening l0 - l (m) and the largest compressive stretch -D = (l0 - l) / l0.
pub fn deepest_embedment(model: &dvib::Model, frames: &Mesh) -> Result<(f64, f64)> {
    let index = frames.node_index();
    let at: Vec<usize> = model
        .node_tags
        .iter()
        .map(|&t| index.get(t).ok_or_else(|| anyhow!("the state lacks model node {t}")))
        .collect::<Result<_>>()?;
    let (mut depth, mut stretch) = (0.0f64, 0.0f64);
    for b in node_frames(frames, "displacement") {
        let u = aligned(frames, b)?;
        for bond in model.bonds.iter().filter(|b| b.kind == dvib::BondKind::Inter) {
            let [i, j] = bond.nodes;
            let (p, q) = (model.nodes[i], model.nodes[j]);
            let (ui, uj) = (u[at[i]], u[at[j]]);
            let l = (q[0] + uj[0] - p[0] - ui[0]).hypot(q[1] + uj[1] - p[1] - ui[1]);
            depth = depth.max(bond.l0 - l);
            stretch = stretch.max((bond.l0 - l) / bond.l0);
        }
    }
    Ok((depth, stretch))
}

/// Blocks that the mesh does not resolve: blocks whose nodes are not all connected by the
/// block's own (intra-block) bonds. Such a block falls apart when its inter-block bonds fail
/// although no intra-block bond breaks, and counts as smashed: a mesh too coarse for its
/// blocks.
pub fn unresolved_blocks(model: &dvib::Model) -> usize {
    let mut uf = fragments::UnionFind::new(model.nodes.len());
    for b in model.bonds.iter().filter(|b| b.kind == dvib::BondKind::Intra) {
        let [i, j] = b.nodes;
        if model.block[i] >= 0 && model.block[i] == model.block[j] {
            uf.union(i, j);
        }
    }
    // A block is unresolved when its nodes fall into more than one intra-bond component.
    let mut first: std::collections::BTreeMap<i64, usize> = std::collections::BTreeMap::new();
    let mut split = std::collections::BTreeSet::new();
    for (i, &b) in model.block.iter().enumerate() {
        if b < 0 {
            continue;
        }
        let r = uf.find(i);
        if *first.entry(b).or_insert(r) != r {
            split.insert(b);
        }
    }
    split.len()
}

/// The tunnel roof's sag during the collapse: over the nodes with x < x_max and
/// y0 <= y < y1 (above the opening), the largest and the mean downward displacement between
/// the first and the last frame of dynamic.msh (so the static state's settlement is not
/// counted). Returns (max, mean) in m.
pub fn roof_sag(frames: &Mesh, x_max: f64, (y0, y1): (f64, f64)) -> Result<(f64, f64)> {
    let all = node_frames(frames, "displacement");
    let (first, last) = match (all.first(), all.last()) {
        (Some(a), Some(b)) if all.len() >= 2 => (aligned(frames, a)?, aligned(frames, b)?),
        _ => bail!("fewer than two displacement frames"),
    };
    let x = positions(frames);
    let sag: Vec<f64> = (0..x.len())
        .filter(|&i| x[i][0] < x_max && (y0..y1).contains(&x[i][1]))
        .map(|i| first[i][1] - last[i][1])
        .collect();
    if sag.is_empty() {
        bail!("no node above the opening");
    }
    Ok((sag.iter().copied().fold(f64::NEG_INFINITY, f64::max), sag.iter().sum::<f64>() / sag.len() as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(tag: usize, x: f64, y: f64) -> msh::Node {
        msh::Node { tag, entity_dim: 2, entity_tag: 1, xyz: [x, y, 0.0] }
    }

    fn disp(m: &Mesh, t: f64, f: impl Fn(f64, f64) -> [f64; 2]) -> DataBlock {
        let mut b = DataBlock::new("displacement", t, 0, 3);
        for n in &m.nodes {
            let d = f(n.xyz[0], n.xyz[1]);
            b.push(n.tag, &[d[0], d[1], 0.0]);
        }
        b
    }

    fn square() -> Mesh {
        let mut m = Mesh::default();
        let mut tag = 1;
        for i in 0..5 {
            for j in 0..5 {
                m.nodes.push(node(tag, 0.025 * i as f64, 0.025 * j as f64));
                tag += 1;
            }
        }
        m
    }

    #[test]
    fn the_patch_reads_back_an_affine_field() {
        // u = (-p/E x, nu p/E y) with E = 2e10, nu = 0.3, p = 1e6.
        let mut m = square();
        let (e, nu, p) = (2e10, 0.3, 1e6);
        let b = disp(&m, 0.0, |x, y| [-p / e * x, nu * p / e * y]);
        m.node_data.push(b);
        let (r, n) = patch(&m, (0.1, 0.1), p, e).unwrap();
        assert!((r - 1.0).abs() < 1e-12 && (n - nu).abs() < 1e-12, "{r} {n}");
    }

    #[test]
    fn the_wave_speed_of_a_triangle_wave() {
        // Free end of a bar l = 1, c = 1000: u(l, t) = -(2 p l / E) tri(t / T), T = 4 l / c.
        let mut m = Mesh { nodes: vec![node(1, 0.0, 0.0), node(2, 1.0, 0.0), node(3, 1.0, 0.1)], ..Mesh::default() };
        let (l, c, p, e) = (1.0, 1000.0, 1e6, 1e10);
        let period = 4.0 * l / c;
        for k in 0..=300 {
            let t = k as f64 * period / 97.0; // frames that do not divide the period
            let ph = (t / period).fract();
            let tri = if ph < 0.5 { 2.0 * ph } else { 2.0 - 2.0 * ph };
            let b = disp(&m, t, |x, _| [-(2.0 * p * l / e) * tri * x, 0.0]);
            m.node_data.push(b);
        }
        let (got, periods) = wave_speed(&m, l, p, e).unwrap();
        assert!(periods >= 2);
        assert!((got - c).abs() / c < 1e-9, "{got}");
    }

    #[test]
    fn a_block_joined_only_by_inter_bonds_is_unresolved() {
        use dvib::{Bond, BondKind, Model};
        let bond = |i, j, kind| Bond { nodes: [i, j], kind, l0: 1.0, stiffness: 1.0, cell: 1, material: 0 };
        // Block 0: nodes 0-1 (intra) and node 3 (only an inter bond to 0); block 1: node 2.
        let m = Model {
            node_tags: vec![1, 2, 3, 4],
            nodes: math::points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]),
            mass: vec![1.0; 4],
            body: vec![0; 4],
            block: vec![0, 0, 1, 0],
            cells: Vec::new(),
            bonds: vec![bond(0, 1, BondKind::Intra), bond(1, 2, BondKind::Inter), bond(0, 3, BondKind::Inter)],
        };
        assert_eq!(unresolved_blocks(&m), 1);
        let mut joined = m.clone();
        joined.bonds.push(bond(1, 3, BondKind::Intra));
        assert_eq!(unresolved_blocks(&joined), 0);
    }

    #[test]
    fn the_roof_sag_counts_only_the_dynamic_motion() {
        let mut m = square();
        let a = disp(&m, 0.0, |_, _| [0.0, -0.5]);
        let b = disp(&m, 1.0, |x, _| [0.0, -0.5 - x]);
        m.node_data.push(a);
        m.node_data.push(b);
        let (max, mean) = roof_sag(&m, 0.06, (0.0, 1.0)).unwrap();
        assert!((max - 0.05).abs() < 1e-12 && (mean - 0.025).abs() < 1e-12, "{max} {mean}");
    }
}
