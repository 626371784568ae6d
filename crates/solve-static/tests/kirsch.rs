//! Kirsch (docs/physics.md, section 7): a quarter plate 1 m x 1 m with a circular hole of radius
//! a = 0.1 m (outer size 10 a), rollers on the symmetry lines, pressures 10 MPa on xmax and
//! 7.5 MPa on ymax (far-field sx = -10, sy = -7.5 MPa), no gravity, linear elastic bonds, no
//! blocks. At the wall the hoop stress is 3 sx - sy = -22.5 MPa at the crown (theta = 90 deg)
//! and 3 sy - sx = -12.5 MPa at the springline (theta = 0). sy / sx = 0.75 keeps both values
//! far from zero and makes the hoop stress's radial gradient small at both points (so that
//! cells, whose centroids lie a fraction of a mesh size off the wall, see nearly the wall
//! value).
//!
//! Two meshes, the quarter circle cut into 28 and 48 segments (mesh size = segment length,
//! 5.6 and 3.3 mm): the hoop stress averaged over the cells next to the wall within 15 deg
//! of each axis must be within 10 % of Kirsch's value, and the larger of the two errors must
//! shrink from the coarse to the fine mesh.
//!
//! The cell stress used here is the virial of each cell's own bonds, with a merged bond
//! (one bond for the two cells sharing an edge, summed stiffness) split between those cells
//! in proportion to their areas, i.e. the stress of the unmerged model. The file's `stress`
//! field (docs/files.md: a merged bond counts in its owning cell) puts the whole edge in one of
//! the two cells: its single-cell values scatter by tens of percent, and its averages over
//! the few cells at the wall are biased (+4 to +12 % here); this test prints them beside.
//! "Next to the wall": cells with at least one node on the wall (r < a + h / 10), averaged
//! with their areas as weights; the window's own averaging changes the exact value by less
//! than 1.1 %.

mod common;
use common::*;
use std::collections::HashMap;

struct Errors {
    crown: f64,
    springline: f64,
    owner_crown: f64,
    owner_springline: f64,
}

fn hoop_errors(name: &str, n_arc: usize) -> Errors {
    let s = scene_json(name);
    let run = solve(&s, name.trim_end_matches(".json"));
    let m = run.state();
    let (a, sx, sy) = (0.1, -10e6, -7.5e6);
    let h = std::f64::consts::FRAC_PI_2 * a / n_arc as f64;
    let index = m.node_index();
    let x = positions(&m);
    let u = displacements(&m);
    let force = field(&m, false, "force");
    let stress = field(&m, false, "stress");
    let cells: Vec<(usize, Vec<usize>)> = m
        .elements
        .iter()
        .enumerate()
        .filter(|(_, e)| e.entity_dim == 2)
        .map(|(k, e)| (k, e.nodes.iter().map(|t| index.get(*t).unwrap()).collect()))
        .collect();
    let area: Vec<f64> = cells
        .iter()
        .map(|(_, n)| {
            let (p, q, r) = (x[n[0]], x[n[1]], x[n[2]]);
            0.5 * ((q[0] - p[0]) * (r[1] - p[1]) - (r[0] - p[0]) * (q[1] - p[1])).abs()
        })
        .collect();
    let mut holders: HashMap<[usize; 2], Vec<usize>> = HashMap::new();
    for (c, (_, n)) in cells.iter().enumerate() {
        for k in 0..n.len() {
            let (i, j) = (n[k], n[(k + 1) % n.len()]);
            holders.entry([i.min(j), i.max(j)]).or_default().push(c);
        }
    }
    // The unmerged virial stress per cell.
    let mut sig = vec![[0.0f64; 3]; cells.len()];
    for (k, e) in m.elements.iter().enumerate().filter(|(_, e)| e.entity_dim == 1) {
        let (i, j) = (index.get(e.nodes[0]).unwrap(), index.get(e.nodes[1]).unwrap());
        let f = force.value(k)[0];
        let dx = [x[j][0] + u[j][0] - x[i][0] - u[i][0], x[j][1] + u[j][1] - x[i][1] - u[i][1]];
        let l = dx[0].hypot(dx[1]);
        let cs = &holders[&[i.min(j), i.max(j)]];
        let total: f64 = cs.iter().map(|&c| area[c]).sum();
        for &c in cs {
            let w = f / l * area[c] / total;
            sig[c][0] += w * dx[0] * dx[0];
            sig[c][1] += w * dx[0] * dx[1];
            sig[c][2] += w * dx[1] * dx[1];
        }
    }
    let on_wall: Vec<bool> = x.iter().map(|p| p[0].hypot(p[1]) < a + 0.1 * h).collect();
    let window = 15f64.to_radians();
    let (mut crown, mut spring, mut owner_c, mut owner_s) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    for (c, (k, n)) in cells.iter().enumerate() {
        if !n.iter().any(|&i| on_wall[i]) {
            continue;
        }
        let cx = n.iter().map(|&i| x[i][0]).sum::<f64>() / n.len() as f64;
        let cy = n.iter().map(|&i| x[i][1]).sum::<f64>() / n.len() as f64;
        let th = cy.atan2(cx);
        let (st, ct) = th.sin_cos();
        let hoop = |s: [f64; 3]| s[0] * st * st + s[2] * ct * ct - 2.0 * s[1] * st * ct;
        let v = [sig[c][0] / area[c], sig[c][1] / area[c], sig[c][2] / area[c]];
        let o = stress.value(*k);
        let own = [o[0], o[1], o[4]];
        let (acc, acc_o) = if th > std::f64::consts::FRAC_PI_2 - window {
            (&mut crown, &mut owner_c)
        } else if th < window {
            (&mut spring, &mut owner_s)
        } else {
            continue;
        };
        acc[0] += area[c] * hoop(v);
        acc[1] += area[c];
        // The file's field on the cells with an edge on the wall (its least noisy average).
        if n.iter().filter(|&&i| on_wall[i]).count() >= 2 {
            acc_o[0] += area[c] * hoop(own);
            acc_o[1] += area[c];
        }
    }
    let (kc, ks) = (3.0 * sx - sy, 3.0 * sy - sx);
    let e = Errors {
        crown: (crown[0] / crown[1] - kc) / kc,
        springline: (spring[0] / spring[1] - ks) / ks,
        owner_crown: (owner_c[0] / owner_c[1] - kc) / kc,
        owner_springline: (owner_s[0] / owner_s[1] - ks) / ks,
    };
    eprintln!(
        "{name} ({n_arc} cells on the quarter circle, {} cells): hoop at the crown {:.2} MPa (Kirsch {:.1}), error {:+.1} %; \
         at the springline {:.2} MPa (Kirsch {:.1}), error {:+.1} %; the file's owner-rule field on wall-edge cells: {:+.1} % / {:+.1} %",
        cells.len(),
        crown[0] / crown[1] / 1e6,
        kc / 1e6,
        100.0 * e.crown,
        spring[0] / spring[1] / 1e6,
        ks / 1e6,
        100.0 * e.springline,
        100.0 * e.owner_crown,
        100.0 * e.owner_springline
    );
    e
}

#[test]
fn hoop_stress_at_the_wall_matches_kirsch_and_converges() {
    let (coarse, fine) = std::thread::scope(|s| {
        let c = s.spawn(|| hoop_errors("static-kirsch-coarse.json", 28));
        let f = s.spawn(|| hoop_errors("static-kirsch-fine.json", 48));
        (c.join().unwrap(), f.join().unwrap())
    });
    for (name, e) in [("coarse", &coarse), ("fine", &fine)] {
        assert!(e.crown.abs() <= 0.10, "{name}: crown error {:.1} %", 100.0 * e.crown);
        assert!(e.springline.abs() <= 0.10, "{name}: springline error {:.1} %", 100.0 * e.springline);
    }
    let worst = |e: &Errors| e.crown.abs().max(e.springline.abs());
    assert!(
        worst(&fine) < worst(&coarse),
        "the error does not shrink: {:.2} % -> {:.2} %",
        100.0 * worst(&coarse),
        100.0 * worst(&fine)
    );
}
