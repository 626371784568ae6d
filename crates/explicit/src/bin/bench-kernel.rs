//! Benchmark of the explicit kernel: square plates of about 1e4, 1e5, 1e6 and 4e6 bonds, a
//! fixed number of steps after a warm-up, with 1 and 2 threads. Each (size, threads) runs in a
//! child process of its own so that its peak memory (VmHWM) is its own.
//!
//!     bench-kernel [--sizes 1e4,1e5,1e6,4e6] [--threads 1,2] [--steps N] [--blocks 8]
//!                  [--repeat 3] [--json]
//!
//! Prints per size and thread count: bonds, nodes, steps, wall time, bond updates per second
//! (a bonded pair counts once per step), nanoseconds per bond-step, and peak memory per bond
//! (whole process: the model the fixture builds, then the solver, which takes the model over).
//! Each configuration runs `--repeat` times (each in a fresh child); the table shows the best
//! run and the median's bond updates per second, since on a shared machine other processes
//! only ever slow a run down.
//!
//! The plate: right triangles, E = 10 GPa, rho = 2500 kg/m^3, elastobrittle intra-block bonds
//! (beta = 1.01, so the breakage branch is live but nothing breaks), `--blocks` blocks (default
//! 8) in vertical strips whose boundaries carry capped exponential inter-block bonds, a smooth initial
//! velocity field, dt = 0.9 of the stable bound.

use std::process::Command;
use std::time::Instant;

use dvib::BondLaw;
use explicit::fixtures::Plate;
use explicit::{ExplicitOptions, ExplicitSolver, TimeStep};
use math::Vector;

fn vm_hwm_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn parse_list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',').map(|t| t.trim().parse::<f64>().map_err(|e| format!("`{t}`: {e}"))).collect()
}

/// Squares per side so that a right-triangle plate has about `bonds` bonds (3 n^2 + 2 n).
fn side_for(bonds: f64) -> usize {
    (((4.0 + 12.0 * bonds).sqrt() - 2.0) / 6.0).round().max(2.0) as usize
}

fn child(bonds: f64, threads: usize, steps: u64, warmup: u64, blocks: usize) -> Result<String, String> {
    let n = side_for(bonds);
    let mut plate = Plate::new(n, n, 1.0, 1.0);
    plate.block_splits_x = (1..blocks.max(1)).map(|k| k as f64 / blocks as f64 + 0.5 / n as f64).collect();
    let model = plate.build();
    let model_peak = vm_hwm_bytes().unwrap_or(0);
    use std::f64::consts::PI;
    let v: Vec<Vector> = model
        .nodes
        .iter()
        .map(|p| Vector::new((PI * p.x).sin() * (PI * p.y).cos(), (PI * p.x).cos() * (2.0 * PI * p.y).sin()))
        .collect();
    let laws = vec![
        BondLaw::Elastobrittle(dvib::Elastobrittle { beta: Some(1.01) }),
        BondLaw::Exponential(dvib::Exponential { dc: 0.01, cap: Some(1.0), failure: 10.0 }),
    ];
    let opts = ExplicitOptions {
        dt: TimeStep::Auto { fraction: 0.9 },
        initial_velocity: v,
        threads: Some(threads),
        check_interval: 100,
        ..Default::default()
    };
    let t_build = Instant::now();
    let mut solver = ExplicitSolver::new(model, laws, opts).map_err(|e| e.to_string())?;
    let build_s = t_build.elapsed().as_secs_f64();
    solver.run(warmup).map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    solver.run(steps).map_err(|e| e.to_string())?;
    let wall = t0.elapsed().as_secs_f64();
    let e = solver.energies();
    let nb = solver.bond_count();
    let peak = vm_hwm_bytes().unwrap_or(0);
    Ok(format!(
        "{{\"bonds\": {nb}, \"nodes\": {}, \"threads\": {threads}, \"steps\": {steps}, \"warmup\": {warmup}, \
         \"wall_seconds\": {wall:.6}, \"bond_updates_per_second\": {:.6e}, \"ns_per_bond_step\": {:.4}, \
         \"build_seconds\": {build_s:.3}, \"peak_bytes\": {peak}, \"peak_bytes_per_bond\": {:.1}, \
         \"model_peak_bytes_per_bond\": {:.1}, \"broken\": {}, \"energy_total\": {:.6e}}}",
        solver.node_count(),
        nb as f64 * steps as f64 / wall,
        wall * 1e9 / (nb as f64 * steps as f64),
        peak as f64 / nb as f64,
        model_peak as f64 / nb as f64,
        e.broken_intra + e.failed_inter,
        e.total(),
    ))
}

fn field(line: &str, key: &str) -> f64 {
    let pat = format!("\"{key}\": ");
    line.find(&pat)
        .and_then(|i| line[i + pat.len()..].split([',', '}']).next())
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--child") {
        let p = |k: usize| args.get(k).and_then(|s| s.parse::<f64>().ok());
        let (Some(b), Some(t), Some(s), Some(w), Some(k)) = (p(2), p(3), p(4), p(5), p(6)) else {
            eprintln!("usage: bench-kernel --child BONDS THREADS STEPS WARMUP BLOCKS");
            std::process::exit(2);
        };
        match child(b, t as usize, s as u64, w as u64, k as usize) {
            Ok(line) => println!("{line}"),
            Err(e) => {
                eprintln!("bench-kernel: {e}");
                std::process::exit(1);
            }
        }
        return;
    }
    let mut sizes = vec![1e4, 1e5, 1e6, 4e6];
    let mut threads = vec![1usize, 2];
    let mut steps: Option<u64> = None;
    let mut json = false;
    let mut blocks = 8usize;
    let mut repeat = 3usize;
    let mut it = args.iter().skip(1);
    while let Some(a) = it.next() {
        let r = match a.as_str() {
            "--sizes" => {
                it.next().ok_or("--sizes needs a value".to_string()).and_then(|v| parse_list(v)).map(|v| sizes = v)
            }
            "--threads" => it
                .next()
                .ok_or("--threads needs a value".to_string())
                .and_then(|v| parse_list(v))
                .map(|v| threads = v.into_iter().map(|t| t as usize).collect()),
            "--steps" => it
                .next()
                .and_then(|v| v.parse().ok())
                .ok_or("--steps needs an integer".to_string())
                .map(|v| steps = Some(v)),
            "--blocks" => it
                .next()
                .and_then(|v| v.parse().ok())
                .ok_or("--blocks needs an integer".to_string())
                .map(|v| blocks = v),
            "--repeat" => it
                .next()
                .and_then(|v| v.parse().ok())
                .filter(|&v: &usize| v >= 1)
                .ok_or("--repeat needs an integer >= 1".to_string())
                .map(|v| repeat = v),
            "--json" => {
                json = true;
                Ok(())
            }
            other => Err(format!("unknown argument `{other}`")),
        };
        if let Err(e) = r {
            eprintln!("bench-kernel: {e}");
            std::process::exit(2);
        }
    }
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("bench-kernel: cannot find own executable: {e}");
            std::process::exit(1);
        }
    };
    if !json {
        println!(
            "{:>9} {:>8} {:>3} {:>6} {:>9} {:>12} {:>12} {:>9} {:>8} {:>9}",
            "bonds", "nodes", "thr", "steps", "wall s", "best upd/s", "median upd/s", "ns/bond", "B/bond", "model B/b"
        );
    }
    for &size in &sizes {
        // At least 100 timed steps, and about 2e8 bond updates for small plates.
        let s = steps.unwrap_or_else(|| ((2e8 / size) as u64).max(100));
        let w = (s / 10).max(10);
        for &t in &threads {
            let mut lines = Vec::new();
            for _ in 0..repeat {
                let out = Command::new(&exe)
                    .args([
                        "--child",
                        &size.to_string(),
                        &t.to_string(),
                        &s.to_string(),
                        &w.to_string(),
                        &blocks.to_string(),
                    ])
                    .output();
                match out {
                    Ok(o) if o.status.success() => lines.push(String::from_utf8_lossy(&o.stdout).trim().to_string()),
                    Ok(o) => eprintln!(
                        "bench-kernel: size {size} threads {t} failed: {}",
                        String::from_utf8_lossy(&o.stderr)
                    ),
                    Err(e) => eprintln!("bench-kernel: cannot run child: {e}"),
                }
            }
            if lines.is_empty() {
                continue;
            }
            if json {
                for line in &lines {
                    println!("{line}");
                }
                continue;
            }
            lines.sort_by(|a, b| field(b, "bond_updates_per_second").total_cmp(&field(a, "bond_updates_per_second")));
            let best = &lines[0];
            let median = field(&lines[lines.len() / 2], "bond_updates_per_second");
            println!(
                "{:>9} {:>8} {:>3} {:>6} {:>9.3} {:>12.3e} {:>12.3e} {:>9.2} {:>8.1} {:>9.1}",
                field(best, "bonds"),
                field(best, "nodes"),
                t,
                s,
                field(best, "wall_seconds"),
                field(best, "bond_updates_per_second"),
                median,
                field(best, "ns_per_bond_step"),
                field(best, "peak_bytes_per_bond"),
                field(best, "model_peak_bytes_per_bond"),
            );
        }
    }
}
