//! Factorisation and solve times of the static solver against problem size.
//!
//!     cargo run --release -p statics --example factor_bench [-- DOFS...]
//!
//! Builds DVIB plates in memory (a jittered triangulated grid, calibrated as classify-bonds
//! does, linear elastic bonds, plane stress), with rollers on two sides and a pressure on a
//! third, for about 1e4, 1e5 and 5e5 degrees of freedom (or the sizes given), and times one
//! static load step (symbolic analysis, numeric Cholesky per Newton iteration, triangular
//! solve, assembly), then one numeric LU of the same tangent for comparison. Prints a table
//! and the growth exponent of each time between sizes (t ~ n^p).

use dvib::calibrate::{CellSpec, MaterialConstants, Rule, calibrate};
use dvib::{BondLaw, Model};
use math::{Point, Vector};
use statics::{FixedDof, LinearSolver, Method, StaticOptions, StaticSolver};
use std::time::Instant;

/// A square plate of side 1 m with `nx * nx` nodes, jittered by up to 0.2 h, each grid square
/// split along a pseudo-random diagonal (a portable LCG: the same plate everywhere).
fn plate(nx: usize) -> Model {
    let h = 1.0 / (nx - 1) as f64;
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut pts = Vec::with_capacity(nx * nx);
    for j in 0..nx {
        for i in 0..nx {
            let (mut x, mut y) = (i as f64 * h, j as f64 * h);
            if i > 0 && i < nx - 1 {
                x += 0.4 * h * (next() - 0.5);
            }
            if j > 0 && j < nx - 1 {
                y += 0.4 * h * (next() - 0.5);
            }
            pts.push(Point::new(x, y));
        }
    }
    let mut cells = Vec::with_capacity(2 * (nx - 1) * (nx - 1));
    for j in 0..nx - 1 {
        for i in 0..nx - 1 {
            let (a, b, c, d) = (j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i);
            let tris = if next() < 0.5 { [[a, b, c], [a, c, d]] } else { [[a, b, d], [b, c, d]] };
            for t in tris {
                cells.push(CellSpec { tag: cells.len() + 1, nodes: t.to_vec(), body: 0, material: 0 });
            }
        }
    }
    let n = pts.len();
    let mat = MaterialConstants { density: 2400.0, e_intra: 60e9, e_inter: None, law_key: [0, 0] };
    let (model, _) =
        calibrate(&pts, (1..=n).collect(), vec![-1; n], &cells, &[mat], 3.0, 1.0, Rule::Bond).expect("a valid plate");
    model
}

struct Row {
    dofs: usize,
    nnz: usize,
    build: f64,
    symbolic: f64,
    cholesky: f64,
    solve: f64,
    assemble: f64,
    iterations: usize,
    lu: Option<f64>,
}

fn run(nx: usize, with_lu: bool) -> Row {
    let model = plate(nx);
    let n = model.nodes.len();
    let mut fixed = Vec::new();
    let mut load = vec![Vector::zeros(); n];
    let h = 1.0 / (nx - 1) as f64;
    for j in 0..nx {
        fixed.push(FixedDof { node: j * nx, component: 0 }); // xmin: x
        load[j * nx + nx - 1][0] = -10e6 * h * if j == 0 || j == nx - 1 { 0.5 } else { 1.0 }; // xmax: 10 MPa
    }
    for i in 0..nx {
        fixed.push(FixedDof { node: i, component: 1 }); // ymin: y
    }
    let laws = vec![BondLaw::Elastobrittle(dvib::Elastobrittle { beta: None }); 2];
    let t = Instant::now();
    let mut solver = StaticSolver::new(model, laws, &fixed, load).expect("a supported plate");
    let build = t.elapsed().as_secs_f64();
    let options = StaticOptions { load_steps: 1, tolerance: 1e-8, max_iterations: 20, line_search: Default::default() };
    let rec = solver.solve_level(1, 1.0, &options).expect("the plate converges");
    let (dofs, nnz) = solver.system_size();
    let it = rec.newton_iterations.max(1);
    let lu = with_lu.then(|| {
        let k = solver.tangent().expect("tangent");
        let mut lin = LinearSolver::new(k.n, k.col_ptr, k.row_idx);
        let mut rhs = vec![1.0; k.n];
        lin.solve(&k.values, &mut rhs, Method::Lu).expect("LU solves the plate");
        lin.times.factorize
    });
    Row {
        dofs,
        nnz,
        build,
        symbolic: rec.times.symbolic,
        cholesky: rec.times.factorize / it as f64,
        solve: rec.times.solve / it as f64,
        assemble: rec.times.assemble / it as f64,
        iterations: rec.newton_iterations,
        lu,
    }
}

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let targets = if args.is_empty() { vec![10_000, 100_000, 500_000] } else { args };
    println!(
        "static solver benchmark: DVIB plates (jittered triangle grid), plane stress, linear bonds, faer sequential"
    );
    println!(
        "{:>9} {:>10} {:>9} {:>10} {:>11} {:>9} {:>10} {:>5} {:>10}",
        "dofs", "nonzeros", "setup s", "symbolic s", "cholesky s", "solve s", "assemble s", "iter", "lu s"
    );
    let mut rows: Vec<Row> = Vec::new();
    for &target in &targets {
        let nx = ((target as f64 / 2.0).sqrt().round() as usize).max(3);
        let r = run(nx, target <= 200_000);
        println!(
            "{:>9} {:>10} {:>9.3} {:>10.3} {:>11.3} {:>9.4} {:>10.4} {:>5} {:>10}",
            r.dofs,
            r.nnz,
            r.build,
            r.symbolic,
            r.cholesky,
            r.solve,
            r.assemble,
            r.iterations,
            r.lu.map_or("-".into(), |t| format!("{t:.3}"))
        );
        rows.push(r);
    }
    for w in rows.windows(2) {
        let p = |a: f64, b: f64| (b / a).ln() / (w[1].dofs as f64 / w[0].dofs as f64).ln();
        println!(
            "{} -> {} dofs: cholesky ~ n^{:.2}, solve ~ n^{:.2}, symbolic ~ n^{:.2}, assemble ~ n^{:.2}",
            w[0].dofs,
            w[1].dofs,
            p(w[0].cholesky, w[1].cholesky),
            p(w[0].solve, w[1].solve),
            p(w[0].symbolic, w[1].symbolic),
            p(w[0].assemble, w[1].assemble)
        );
    }
}
