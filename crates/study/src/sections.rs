//! The study's sweeps (issue 6), each a section of the report: what was run, a table of
//! every run, plots of result or error against cost, and what follows for the defaults.

use crate::measure;
use crate::report::{Report, mean_sd, mean_sd_text, pct, sig};
use crate::runner::{Run, Runner, Stages};
use crate::scenes;
use anyhow::Result;
use pictures::trade::Series;
use serde_json::{Value, json};
use std::path::Path;

/// What the study sweeps. `full` is `make study`; `quick` is the same code on small, short
/// runs (the test of the study).
pub struct Plan {
    pub patch_sizes: Vec<f64>,
    pub bar_sizes: Vec<f64>,
    pub kirsch_arcs: Vec<usize>,
    pub dt_fractions: Vec<f64>,
    pub caps: Vec<Option<f64>>,
    pub impact_sizes: Vec<f64>,
    pub seeds: Vec<u64>,
    pub tunnel_sizes: Vec<f64>,
    /// Shortened durations for the quick plan (None: the scene's own).
    pub impact_duration: Option<f64>,
    pub tunnel_duration: Option<f64>,
    /// Voronoi seeds of the tunnel runs (the first is the scene's own).
    pub tunnel_seeds: Vec<u64>,
    /// The impact target's graded mesh: (near, far) sizes; the tunnel's.
    pub impact_field: (f64, f64),
    pub tunnel_field: (f64, f64),
    /// Steps of the bare-kernel benchmark in section 8.
    pub kernel_steps: usize,
}

const R2: f64 = std::f64::consts::SQRT_2;

impl Plan {
    pub fn full() -> Plan {
        Plan {
            patch_sizes: vec![0.01, 0.01 / R2, 0.005, 0.005 / R2, 0.0025],
            bar_sizes: vec![0.004, 0.004 / R2, 0.002, 0.002 / R2, 0.001],
            kirsch_arcs: vec![20, 28, 40, 56],
            dt_fractions: vec![0.1, 0.25, 0.5, 0.7, 0.9],
            caps: vec![Some(1.0), Some(3.0), Some(6.0), None],
            impact_sizes: vec![0.004, 0.004 / R2, 0.002, 0.002 / R2, 0.001],
            seeds: vec![2020, 1, 2, 3, 4],
            tunnel_sizes: vec![0.4, 0.4 / R2, 0.2, 0.2 / R2, 0.1],
            impact_duration: None,
            tunnel_duration: None,
            tunnel_seeds: vec![2020, 1, 2],
            impact_field: (0.001, 0.004 / R2),
            tunnel_field: (0.1, 0.4 / R2),
            kernel_steps: 1000,
        }
    }

    pub fn quick() -> Plan {
        Plan {
            patch_sizes: vec![0.02, 0.02 / R2],
            bar_sizes: vec![0.005, 0.005 / R2],
            kirsch_arcs: vec![10, 14],
            dt_fractions: vec![0.5, 0.9],
            caps: vec![Some(1.0), None],
            impact_sizes: vec![0.005, 0.005 / R2],
            seeds: vec![2020, 1],
            tunnel_sizes: vec![0.8, 0.8 / R2],
            impact_duration: Some(3e-4),
            tunnel_duration: Some(2e-3),
            tunnel_seeds: vec![2020],
            impact_field: (0.005 / R2, 0.005),
            tunnel_field: (0.8 / R2, 0.8),
            kernel_steps: 100,
        }
    }
}

/// How close "within 5 %" is, and the share of the blocks a smashed-block count may differ by.
pub const TOLERANCE: f64 = 0.05;

/// A run whose energy balance error is larger than this is not a valid reference or
/// candidate for the defaults (its numbers are shown, marked).
pub const VALID_ENERGY_ERROR: f64 = 0.01;

fn tag(h: f64) -> String {
    format!("{:.0}um", h * 1e6)
}

fn failed_row(run: &Run, lead: Vec<String>, width: usize) -> Vec<String> {
    let mut r = lead;
    r.push(format!("failed: {}", run.failed.as_deref().unwrap_or("?").replace('|', "/")));
    while r.len() < width {
        r.push(String::new());
    }
    r
}

// ---------------------------------------------------------------- closed forms

pub fn closed_forms(r: &Runner, plan: &Plan, rep: &mut Report) -> Result<()> {
    rep.heading("1. Mesh size against the closed forms");
    rep.para(
        "Each size is about 1/sqrt(2) of the last. Patch test: a 0.1 m plate, plane stress, rollers on two sides, 10 MPa on the \
         third; E_eff and nu_eff from the mean displacements of the loaded side and the top (target E and 1/3). Wave speed: a \
         0.2 m x 0.02 m strip, rollers at one end, a 1 MPa step on the other; c = 4 L / period of the free end (target \
         sqrt(E / rho) = 5000 m/s). Kirsch: a quarter plate 1 m with a 0.1 m hole, far field -10 / -7.5 MPa; hoop stress \
         averaged over the wall cells within 15 degrees of each axis (target -22.5 MPa at the crown, -12.5 MPa at the \
         springline). Cost: wall time of all stages (geometry, classify, solve) and the solve alone; bonds from model.json.",
    );
    let mut rows = Vec::new();
    let (mut s_e, mut s_nu, mut s_c, mut s_kc, mut s_ks) = (vec![], vec![], vec![], vec![], vec![]);
    let (mut t_e, mut t_c, mut t_k) = (vec![], vec![], vec![]);
    let mut data = Vec::new();
    let header = ["check", "h (mm)", "bonds", "error", "second error", "solve (s)", "all stages (s)", "peak (MB)"];
    for &h in &plan.patch_sizes {
        let run = r.run(&format!("patch-{}", tag(h)), &scenes::patch(h), Stages::STATIC)?;
        let lead = vec!["patch E, nu".into(), sig(Some(h * 1e3), 3)];
        if !run.ok() {
            rows.push(failed_row(&run, lead, header.len()));
            continue;
        }
        let (e, nu) = measure::patch(
            &run.msh("static.msh")?,
            (scenes::PATCH_SIZE, scenes::PATCH_SIZE),
            scenes::PATCH_PRESSURE,
            scenes::E,
        )?;
        let b = run.bonds().unwrap_or(f64::NAN);
        let (ee, en) = (e - 1.0, nu - 1.0 / 3.0);
        s_e.push((b, ee.abs()));
        s_nu.push((b, en.abs() * 3.0));
        t_e.push((run.total_seconds(), ee.abs()));
        rows.push(vec![
            "patch E, nu".into(),
            sig(Some(h * 1e3), 3),
            sig(Some(b), 6),
            format!("E {}", pct(Some(ee))),
            format!("nu {:+.4}", en),
            sig(run.seconds.get("solve-static").copied(), 3),
            sig(Some(run.total_seconds()), 3),
            sig(run.peak(), 3),
        ]);
        data.push(json!({"check": "patch", "h": h, "bonds": b, "E_ratio": e, "nu": nu, "seconds": run.seconds, "peak_mb": run.peak_mb}));
    }
    let c0 = (scenes::E / scenes::RHO).sqrt();
    for &h in &plan.bar_sizes {
        let run = r.run(&format!("bar-{}", tag(h)), &scenes::bar(h), Stages::DYNAMIC)?;
        let lead = vec!["wave speed".into(), sig(Some(h * 1e3), 3)];
        if !run.ok() {
            rows.push(failed_row(&run, lead, header.len()));
            continue;
        }
        let (c, periods) =
            measure::wave_speed(&run.msh("dynamic.msh")?, scenes::BAR_LENGTH, scenes::BAR_PRESSURE, scenes::E)?;
        let b = run.bonds().unwrap_or(f64::NAN);
        let err = c / c0 - 1.0;
        s_c.push((b, err.abs()));
        t_c.push((run.total_seconds(), err.abs()));
        rows.push(vec![
            "wave speed".into(),
            sig(Some(h * 1e3), 3),
            sig(Some(b), 6),
            format!("c {}", pct(Some(err))),
            format!("{periods} periods"),
            sig(run.seconds.get("solve-dynamic").copied(), 3),
            sig(Some(run.total_seconds()), 3),
            sig(run.peak(), 3),
        ]);
        data.push(json!({"check": "wave", "h": h, "bonds": b, "c": c, "c0": c0, "seconds": run.seconds, "peak_mb": run.peak_mb}));
    }
    for &n in &plan.kirsch_arcs {
        let h = scenes::kirsch_h(n);
        let run = r.run(&format!("kirsch-{n}"), &scenes::kirsch(n), Stages::STATIC)?;
        let lead = vec!["Kirsch crown, springline".into(), sig(Some(h * 1e3), 3)];
        if !run.ok() {
            rows.push(failed_row(&run, lead, header.len()));
            continue;
        }
        let (crown, spring) = measure::kirsch(&run.msh("static.msh")?, scenes::KIRSCH_A, h, scenes::KIRSCH_FAR)?;
        let b = run.bonds().unwrap_or(f64::NAN);
        s_kc.push((b, crown.abs()));
        s_ks.push((b, spring.abs()));
        t_k.push((run.total_seconds(), crown.abs().max(spring.abs())));
        rows.push(vec![
            format!("Kirsch ({n} segments)"),
            sig(Some(h * 1e3), 3),
            sig(Some(b), 6),
            format!("crown {}", pct(Some(crown))),
            format!("springline {}", pct(Some(spring))),
            sig(run.seconds.get("solve-static").copied(), 3),
            sig(Some(run.total_seconds()), 3),
            sig(run.peak(), 3),
        ]);
        data.push(json!({"check": "kirsch", "segments": n, "h": h, "bonds": b, "crown": crown, "springline": spring, "seconds": run.seconds, "peak_mb": run.peak_mb}));
    }
    rep.table(&header, &rows);
    let s = |label: &str, points: Vec<(f64, f64)>| Series { label: label.into(), points };
    rep.plot(
        "closed-forms-vs-bonds.png",
        "Error against the closed forms vs model size",
        ("bonds", true),
        ("|relative error|", true),
        vec![
            s("patch E", s_e),
            s("patch nu", s_nu),
            s("wave speed", s_c),
            s("Kirsch crown", s_kc),
            s("Kirsch springline", s_ks),
        ],
    );
    rep.plot(
        "closed-forms-vs-time.png",
        "Error against the closed forms vs wall time (all stages)",
        ("wall time (s)", true),
        ("|relative error|", true),
        vec![s("patch E", t_e), s("wave speed", t_c), s("Kirsch (larger of crown, springline)", t_k)],
    );
    rep.data.insert("closed_forms".into(), Value::Array(data));
    Ok(())
}

// ---------------------------------------------------------------- impact results

/// What an impact (or any dynamic + report) run gave.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub bonds: f64,
    /// Blocks whose nodes the block's intra bonds do not connect (measure::unresolved_blocks).
    pub unresolved: usize,
    pub inter_bonds: f64,
    pub fragments: f64,
    pub smashed: f64,
    pub blocks: f64,
    pub x50: Option<f64>,
    pub broken_intra: f64,
    pub failed_inter: f64,
    pub energy_error: f64,
    pub dt: f64,
    pub dt_stable: f64,
    pub steps: f64,
    pub solve_s: f64,
    pub total_s: f64,
    pub peak_mb: Option<f64>,
}

pub fn outcome(run: &Run) -> Result<Outcome> {
    let model = run.json("model.json")?;
    let dy = run.json("dynamic.json")?;
    let rp = run.json("report.json")?;
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let thickness = run.json("scenario.json")?["thickness"].as_f64().unwrap_or(1.0);
    Ok(Outcome {
        unresolved: measure::unresolved_blocks(&run.model(thickness)?),
        bonds: f(&model["bonds"]["total"]),
        inter_bonds: f(&model["bonds"]["inter"]),
        fragments: f(&rp["fragments"]["count"]),
        smashed: f(&rp["blocks"]["smashed"]),
        blocks: f(&rp["blocks"]["count"]),
        x50: rp["distribution"]["x50"].as_f64(),
        broken_intra: f(&rp["broken_bonds"]["intra"]),
        failed_inter: f(&rp["broken_bonds"]["inter"]),
        energy_error: f(&dy["energy_balance_error"]),
        dt: f(&dy["dt"]),
        dt_stable: f(&dy["dt_stable"]),
        steps: f(&dy["steps"]),
        solve_s: run.seconds.get("solve-dynamic").copied().unwrap_or(f64::NAN),
        total_s: run.total_seconds(),
        peak_mb: run.peak(),
    })
}

fn outcome_json(o: &Outcome) -> Value {
    json!({"bonds": o.bonds, "unresolved_blocks": o.unresolved, "inter_bonds": o.inter_bonds, "fragments": o.fragments, "smashed": o.smashed, "x50": o.x50,
           "broken_intra": o.broken_intra, "failed_inter": o.failed_inter, "energy_error": o.energy_error, "dt": o.dt,
           "dt_stable": o.dt_stable, "steps": o.steps, "solve_s": o.solve_s, "total_s": o.total_s, "peak_mb": o.peak_mb})
}

/// The impact results of several runs (seeds) agree with a reference within the tolerance:
/// mean fragment count and mean x50 within 5 %, mean smashed count within 5 % of the blocks.
fn impact_within(a: &[Outcome], reference: &[Outcome]) -> bool {
    let mean = |v: &[Outcome], f: &dyn Fn(&Outcome) -> f64| mean_sd(&v.iter().map(f).collect::<Vec<_>>()).map(|m| m.0);
    let close =
        |x: Option<f64>, y: Option<f64>| matches!((x, y), (Some(x), Some(y)) if (x - y).abs() <= TOLERANCE * y.abs());
    let x50 = |o: &Outcome| o.x50.unwrap_or(f64::NAN);
    let blocks = reference.first().map_or(f64::NAN, |o| o.blocks);
    close(mean(a, &|o| o.fragments), mean(reference, &|o| o.fragments))
        && close(mean(a, &x50), mean(reference, &x50))
        && matches!((mean(a, &|o| o.smashed), mean(reference, &|o| o.smashed)), (Some(x), Some(y)) if (x - y).abs() <= TOLERANCE * blocks)
}

/// The impact scene variant: the scene with its duration shortened in the quick plan.
fn impact_base(root: &Path, scene: &str, plan: &Plan) -> Result<Value> {
    let mut v = scenes::load(root, &format!("pipelines/impact/{scene}.json"))?;
    if let Some(d) = plan.impact_duration {
        v["dynamic"]["duration"] = d.into();
        v["dynamic"]["output_interval"] = (d / 4.0).into();
    }
    Ok(v)
}

fn scene_mesh_size(v: &Value) -> f64 {
    v["bodies"][0]["mesh_size"].as_f64().unwrap_or(f64::NAN)
}

/// The cheapest entry (in the given order, coarse first) from which every entry up to the
/// last (the finest) agrees with the last.
fn cheapest_converged<T>(items: &[T], within: impl Fn(&T, &T) -> bool) -> Option<usize> {
    let finest = items.last()?;
    let mut best = items.len() - 1;
    for i in (0..items.len()).rev() {
        if within(&items[i], finest) {
            best = i;
        } else {
            break;
        }
    }
    Some(best)
}

pub struct Choice {
    pub scene: String,
    pub knob: String,
    pub default: String,
    pub chosen: String,
    /// Whether the study's choice is the pipeline's default.
    pub same: bool,
    pub why: String,
}

pub fn impact_mesh_and_seeds(
    r: &Runner,
    root: &Path,
    plan: &Plan,
    rep: &mut Report,
    choices: &mut Vec<Choice>,
) -> Result<()> {
    rep.heading("2. The impact scene against mesh size and Voronoi seed");
    rep.para(&format!(
        "Both impact scenes (the paper's 25 m/s and 100 m/s, where blocks are smashed) at {} mesh sizes and {} Voronoi seeds \
         each (100 blocks; the flyer meshed at the same size, at most its own 2 mm: the flyer starts 1.5 mm above the target, and the default contact distance is half the finest mesh size). Fragments: connected pieces at the last frame; smashed: blocks \
         split into pieces holding > 5 % of the block; x50: the median fragment size (equivalent diameter) of the mass passing \
         curve. Mean ± sample standard deviation over the seeds: the standard deviation is the scatter a user must expect \
         from the block pattern alone. 'Converged' compares each size's means with the finest size's: fragments and x50 \
         within 5 %, smashed blocks within 5 of 100, among the sizes where every seed ran with an energy balance error of \
         at most 1 %. 'Blocks the mesh splits': blocks whose nodes their own intra-block bonds do not connect (blocks \
         smaller than a few cells); such a block falls apart when its inter-block bonds fail, with no intra-block bond \
         broken, and fragment-report lists it as split by the mesh, not as smashed.",
        plan.impact_sizes.len(),
        plan.seeds.len()
    ));
    let mut all = serde_json::Map::new();
    for scene in ["impact", "impact-fast"] {
        let base = impact_base(root, scene, plan)?;
        let default_h = scene_mesh_size(&base);
        let mut per_size: Vec<(f64, Vec<Outcome>)> = Vec::new();
        let mut rows = Vec::new();
        let header = [
            "h (mm)",
            "bonds",
            "blocks the mesh splits",
            "fragments",
            "smashed",
            "x50 (mm)",
            "intra broken",
            "energy error (max)",
            "solve (s)",
            "all stages (s)",
            "peak (MB)",
            "failed runs",
        ];
        let mut by_seed: Vec<Vec<(f64, f64)>> = vec![vec![]; plan.seeds.len()];
        let mut x50_seed: Vec<Vec<(f64, f64)>> = vec![vec![]; plan.seeds.len()];
        let mut jsn = Vec::new();
        for &h in &plan.impact_sizes {
            let mut outs = Vec::new();
            let mut failed = Vec::new();
            for (k, &seed) in plan.seeds.iter().enumerate() {
                let v = scenes::with_seed(scenes::impact_mesh(base.clone(), h), seed);
                let run = r.run(&format!("{scene}-{}-seed{seed}", tag(h)), &v, Stages::IMPACT)?;
                if !run.ok() {
                    failed.push(format!("seed {seed}: {}", run.failed.clone().unwrap_or_default()));
                    continue;
                }
                let o = outcome(&run)?;
                by_seed[k].push((o.bonds, o.fragments));
                if let Some(x) = o.x50 {
                    x50_seed[k].push((o.bonds, x * 1e3));
                }
                jsn.push(json!({"h": h, "seed": seed, "outcome": outcome_json(&o)}));
                outs.push(o);
            }
            let col = |f: &dyn Fn(&Outcome) -> f64, d| mean_sd_text(&outs.iter().map(f).collect::<Vec<_>>(), d);
            rows.push(vec![
                sig(Some(h * 1e3), 3),
                col(&|o| o.bonds, 6),
                col(&|o| o.unresolved as f64, 3),
                col(&|o| o.fragments, 4),
                col(&|o| o.smashed, 3),
                col(&|o| o.x50.unwrap_or(f64::NAN) * 1e3, 3),
                col(&|o| o.broken_intra, 4),
                pct(outs.iter().map(|o| o.energy_error).reduce(f64::max)),
                col(&|o| o.solve_s, 3),
                col(&|o| o.total_s, 3),
                sig(outs.iter().filter_map(|o| o.peak_mb).reduce(f64::max), 3),
                if failed.is_empty() { "0".into() } else { failed.join("; ").replace('|', "/") },
            ]);
            per_size.push((h, outs));
        }
        rep.para(&format!(
            "**{scene}** (pipelines/impact/{scene}.json; its default mesh size {} mm):",
            sig(Some(default_h * 1e3), 3)
        ));
        rep.table(&header, &rows);
        let series = |v: &[Vec<(f64, f64)>]| {
            v.iter()
                .zip(&plan.seeds)
                .map(|(p, s)| Series { label: format!("seed {s}"), points: p.clone() })
                .collect::<Vec<_>>()
        };
        rep.plot(
            &format!("{scene}-fragments-vs-bonds.png"),
            &format!("{scene}: fragment count vs model size, per seed"),
            ("bonds", true),
            ("fragments", false),
            series(&by_seed),
        );
        rep.plot(
            &format!("{scene}-x50-vs-bonds.png"),
            &format!("{scene}: x50 vs model size, per seed"),
            ("bonds", true),
            ("x50 (mm)", false),
            series(&x50_seed),
        );
        // Sizes where every seed ran and kept its energy balance within 1 %.
        let usable: Vec<&(f64, Vec<Outcome>)> = per_size
            .iter()
            .filter(|(_, o)| {
                o.len() == plan.seeds.len() && o.iter().all(|x| x.energy_error.abs() <= VALID_ENERGY_ERROR)
            })
            .collect();
        if let Some(i) = cheapest_converged(&usable, |a, b| impact_within(&a.1, &b.1)) {
            let h = usable[i].0;
            let finest = usable[usable.len() - 1].0;
            let converged = i + 1 < usable.len();
            choices.push(Choice {
                scene: scene.into(),
                knob: "mesh_size".into(),
                default: format!("{} mm", sig(Some(default_h * 1e3), 3)),
                chosen: if converged { format!("{} mm", sig(Some(h * 1e3), 3)) } else { "none: not converged".into() },
                same: converged && (h - default_h).abs() < 1e-9,
                why: if converged {
                    format!(
                        "the coarsest size from which every finer valid one is within 5 % of the finest valid ({} mm)",
                        sig(Some(finest * 1e3), 3)
                    )
                } else {
                    format!(
                        "no coarser size is within 5 % of the finest valid one ({} mm); see section 2",
                        sig(Some(finest * 1e3), 3)
                    )
                },
            });
        }
        all.insert(scene.into(), Value::Array(jsn));
    }
    rep.data.insert("impact_mesh_seeds".into(), Value::Object(all));
    Ok(())
}

// ---------------------------------------------------------------- time step

pub fn time_step(r: &Runner, root: &Path, plan: &Plan, rep: &mut Report, choices: &mut Vec<Choice>) -> Result<()> {
    rep.heading("3. Time step against energy error and cost");
    let base = impact_base(root, "impact-fast", plan)?;
    let h = scene_mesh_size(&base);
    rep.para(&format!(
        "The 100 m/s impact (seed 2020, {} mm), a fixed dt at a fraction of the stable bound that the automatic run reports \
         (dt_stable in dynamic.json; `auto` takes 0.9 of it). Energy error: the largest drift of the energy balance over the \
         frames, relative to the input energy. Reference for 'within 5 %': the smallest fraction.",
        sig(Some(h * 1e3), 3)
    ));
    let auto = r.run(&format!("impact-fast-{}-seed2020", tag(h)), &base, Stages::IMPACT)?;
    if !auto.ok() {
        rep.para(&format!("The automatic run failed: {}", auto.failed.clone().unwrap_or_default()));
        return Ok(());
    }
    let bound = outcome(&auto)?.dt_stable;
    let mut rows = Vec::new();
    let mut pts = Vec::new();
    let mut outs: Vec<(f64, Outcome)> = Vec::new();
    let mut jsn = Vec::new();
    let header = [
        "dt / bound",
        "dt (s)",
        "steps",
        "energy error",
        "intra broken",
        "inter failed",
        "fragments",
        "smashed",
        "x50 (mm)",
        "solve (s)",
    ];
    for &f in &plan.dt_fractions {
        let mut v = base.clone();
        v["dynamic"]["dt"] = (f * bound).into();
        let run = r.run(&format!("impact-fast-dt{:.0}pc", 100.0 * f), &v, Stages::IMPACT)?;
        if !run.ok() {
            rows.push(failed_row(&run, vec![sig(Some(f), 2), sig(Some(f * bound), 3)], header.len()));
            continue;
        }
        let o = outcome(&run)?;
        pts.push((o.solve_s, o.energy_error.abs()));
        rows.push(vec![
            sig(Some(f), 2),
            sig(Some(o.dt), 3),
            sig(Some(o.steps), 6),
            pct(Some(o.energy_error)),
            sig(Some(o.broken_intra), 4),
            sig(Some(o.failed_inter), 4),
            sig(Some(o.fragments), 4),
            sig(Some(o.smashed), 3),
            sig(o.x50.map(|x| x * 1e3), 3),
            sig(Some(o.solve_s), 3),
        ]);
        jsn.push(json!({"fraction": f, "outcome": outcome_json(&o)}));
        outs.push((f, o));
    }
    rep.table(&header, &rows);
    rep.plot(
        "dt-energy-vs-time.png",
        "Energy balance error vs solve time (dt a fraction of the bound)",
        ("solve-dynamic wall time (s)", true),
        ("|energy balance error|", true),
        vec![Series { label: "impact 100 m/s".into(), points: pts }],
    );
    // Largest fraction (cheapest) whose results agree with the smallest fraction's.
    if let Some((f0, o0)) = outs.first() {
        let ok: Vec<f64> = outs
            .iter()
            .filter(|(_, o)| impact_within(std::slice::from_ref(o), std::slice::from_ref(o0)))
            .map(|p| p.0)
            .collect();
        let best = ok.iter().copied().fold(f64::NAN, f64::max);
        choices.push(Choice {
            scene: "impact".into(),
            knob: "dynamic.dt".into(),
            default: "auto (0.9 of the bound)".into(),
            chosen: format!("{} of the bound", sig(Some(best), 2)),
            same: (best - 0.9).abs() < 1e-9,
            why: format!(
                "the largest fraction whose fragments, smashed blocks and x50 are within 5 % of dt = {} of the bound",
                sig(Some(*f0), 2)
            ),
        });
    }
    rep.data.insert("time_step".into(), json!({"bound": bound, "runs": jsn}));
    Ok(())
}

// ---------------------------------------------------------------- compression cap

pub fn compression_cap(r: &Runner, root: &Path, plan: &Plan, rep: &mut Report) -> Result<()> {
    rep.heading("4. The compression cap m against embedment, stable dt and cost");
    let mut base = impact_base(root, "impact-fast", plan)?;
    // Frames every 20 us (the embedment is sampled at the frames).
    let d = base["dynamic"]["duration"].as_f64().unwrap_or(1e-3);
    base["dynamic"]["output_interval"] = (d / 50.0).into();
    rep.para(
        "The 100 m/s impact (seed 2020) with the inter-block compression cap m (in units of dc) at 1 (the default), 3, 6 and \
         none (the pure exponential); dt automatic (0.9 of the bound) with a cap, and without one 0.9 of the smallest capped bound (no bound exists: the tangent grows without limit in compression). Deepest embedment: over 50 frames and every inter-block bond, the largest \
         shortening l0 - l, and the same as a compressive stretch in units of dc = B - 1 = 1e-4. A larger m lets the \
         exponential stiffen further before it goes linear: less embedment, a smaller stable dt.",
    );
    let mut rows = Vec::new();
    let header = [
        "m",
        "dt_stable (s)",
        "dt (s)",
        "steps",
        "deepest embedment (um)",
        "deepest stretch / dc",
        "energy error",
        "fragments",
        "smashed",
        "x50 (mm)",
        "solve (s)",
    ];
    let mut jsn = Vec::new();
    let mut pts = Vec::new();
    // Without a cap no stable bound exists (solve-dynamic refuses `auto`): the pure
    // exponential runs at 0.9 of the smallest bound of the capped runs, under the watchdog.
    let mut smallest_bound = f64::INFINITY;
    let mut caps = plan.caps.clone();
    caps.sort_by_key(|m| m.is_none());
    for &m in &caps {
        let name = m.map_or("none".to_string(), |m| format!("{m}"));
        let mut v = scenes::with_cap(base.clone(), m);
        if m.is_none() && smallest_bound.is_finite() {
            v["dynamic"]["dt"] = (0.9 * smallest_bound).into();
        }
        let run = r.run(&format!("impact-fast-cap-{name}"), &v, Stages::IMPACT)?;
        if !run.ok() {
            rows.push(failed_row(&run, vec![name], header.len()));
            continue;
        }
        let o = outcome(&run)?;
        if m.is_some() {
            smallest_bound = smallest_bound.min(o.dt_stable);
        }
        let thickness = v["thickness"].as_f64().unwrap_or(1.0);
        let (depth, stretch) = measure::deepest_embedment(&run.model(thickness)?, &run.msh("dynamic.msh")?)?;
        let dc = v["materials"]["rock"]["inter"]["B"].as_f64().unwrap_or(f64::NAN) - 1.0;
        pts.push((o.dt, depth * 1e6));
        rows.push(vec![
            name.clone(),
            if m.is_some() { sig(Some(o.dt_stable), 3) } else { "none".into() },
            sig(Some(o.dt), 3),
            sig(Some(o.steps), 6),
            sig(Some(depth * 1e6), 3),
            sig(Some(stretch / dc), 3),
            pct(Some(o.energy_error)),
            sig(Some(o.fragments), 4),
            sig(Some(o.smashed), 3),
            sig(o.x50.map(|x| x * 1e3), 3),
            sig(Some(o.solve_s), 3),
        ]);
        jsn.push(
            json!({"cap": m, "deepest_embedment": depth, "deepest_stretch": stretch, "outcome": outcome_json(&o)}),
        );
    }
    rep.table(&header, &rows);
    rep.plot(
        "cap-embedment-vs-dt.png",
        "Deepest block embedment vs stable dt (compression cap m)",
        ("dt (s)", true),
        ("deepest embedment (um)", true),
        vec![Series { label: "m = 1, 3, 6, none".into(), points: pts }],
    );
    rep.data.insert("compression_cap".into(), Value::Array(jsn));
    Ok(())
}

// ---------------------------------------------------------------- inter-block rule

pub fn inter_block_rule(r: &Runner, root: &Path, plan: &Plan, rep: &mut Report) -> Result<()> {
    rep.heading("5. inter_block_rule `bond` against `cell`");
    rep.para(
        "`bond`: a bond is inter-block when its two nodes lie in different blocks; `cell`: every bond of a cell that a block \
         boundary cuts (docs/physics.md, section 2). Both impact scenes, seed 2020, the scene's mesh size.",
    );
    let header = [
        "scene",
        "rule",
        "inter bonds",
        "intra broken",
        "inter failed",
        "fragments",
        "smashed",
        "x50 (mm)",
        "energy error",
        "solve (s)",
    ];
    let mut rows = Vec::new();
    let mut jsn = Vec::new();
    for scene in ["impact", "impact-fast"] {
        let base = impact_base(root, scene, plan)?;
        for rule in ["bond", "cell"] {
            let mut v = base.clone();
            v["inter_block_rule"] = rule.into();
            // The default rule is the scene itself: the same run as section 2's seed 2020.
            let name = if rule == "bond" {
                format!("{scene}-{}-seed2020", tag(scene_mesh_size(&v)))
            } else {
                format!("{scene}-rule-cell")
            };
            let v = if rule == "bond" { base.clone() } else { v };
            let run = r.run(&name, &v, Stages::IMPACT)?;
            if !run.ok() {
                rows.push(failed_row(&run, vec![scene.into(), rule.into()], header.len()));
                continue;
            }
            let o = outcome(&run)?;
            rows.push(vec![
                scene.into(),
                rule.into(),
                sig(Some(o.inter_bonds), 6),
                sig(Some(o.broken_intra), 4),
                sig(Some(o.failed_inter), 4),
                sig(Some(o.fragments), 4),
                sig(Some(o.smashed), 3),
                sig(o.x50.map(|x| x * 1e3), 3),
                pct(Some(o.energy_error)),
                sig(Some(o.solve_s), 3),
            ]);
            jsn.push(json!({"scene": scene, "rule": rule, "outcome": outcome_json(&o)}));
        }
    }
    rep.table(&header, &rows);
    rep.data.insert("inter_block_rule".into(), Value::Array(jsn));
    Ok(())
}

// ---------------------------------------------------------------- tunnel

#[derive(Clone, Debug)]
struct TunnelOutcome {
    bonds: f64,
    energy_error: f64,
    sag_max: f64,
    sag_mean: f64,
    broken_intra: f64,
    failed_inter: f64,
    fragments: f64,
    smashed: f64,
    static_s: f64,
    dynamic_s: f64,
    total_s: f64,
    peak_mb: Option<f64>,
}

fn tunnel_outcome(run: &Run) -> Result<TunnelOutcome> {
    let model = run.json("model.json")?;
    let rp = run.json("report.json")?;
    let dy = run.json("dynamic.json")?;
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    // Above the opening (x < 4 m, 8 m <= y < 11 m): the roof layer's first 2 m.
    let (sag_max, sag_mean) = measure::roof_sag(&run.msh("dynamic.msh")?, 4.0, (11.0, 13.0))?;
    Ok(TunnelOutcome {
        bonds: f(&model["bonds"]["total"]),
        energy_error: f(&dy["energy_balance_error"]),
        sag_max,
        sag_mean,
        broken_intra: f(&rp["broken_bonds"]["intra"]),
        failed_inter: f(&rp["broken_bonds"]["inter"]),
        fragments: f(&rp["fragments"]["count"]),
        smashed: f(&rp["blocks"]["smashed"]),
        static_s: run.seconds.get("solve-static").copied().unwrap_or(f64::NAN),
        dynamic_s: run.seconds.get("solve-dynamic").copied().unwrap_or(f64::NAN),
        total_s: run.total_seconds(),
        peak_mb: run.peak(),
    })
}

fn tunnel_within(a: &TunnelOutcome, b: &TunnelOutcome) -> bool {
    (a.sag_max - b.sag_max).abs() <= TOLERANCE * b.sag_max.abs()
        && (a.sag_mean - b.sag_mean).abs() <= TOLERANCE * b.sag_mean.abs()
}

/// The runs of one tunnel mesh over the plan's seeds: `name` for the scene's own seed (the
/// first), `name-seedN` for the others. Returns the outcomes and a row per failed run.
fn tunnel_group(
    r: &Runner,
    v: &Value,
    name: &str,
    plan: &Plan,
    label: &str,
    width: usize,
) -> Result<(Vec<TunnelOutcome>, Vec<Vec<String>>)> {
    let (mut outs, mut failed) = (Vec::new(), Vec::new());
    for (k, &seed) in plan.tunnel_seeds.iter().enumerate() {
        let run_name = if k == 0 { name.to_string() } else { format!("{name}-seed{seed}") };
        let run = r.run(&run_name, &scenes::with_seed(v.clone(), seed), Stages::TUNNEL)?;
        if run.ok() {
            outs.push(tunnel_outcome(&run)?);
        } else {
            failed.push(failed_row(&run, vec![format!("{label}, seed {seed}")], width));
        }
    }
    Ok((outs, failed))
}

/// The mean of each number over a group of runs; the energy error is the largest in
/// magnitude (a group is valid when every run is).
fn tunnel_mean(outs: &[TunnelOutcome]) -> Option<TunnelOutcome> {
    let n = outs.len() as f64;
    let m = |f: &dyn Fn(&TunnelOutcome) -> f64| outs.iter().map(f).sum::<f64>() / n;
    let first = outs.first()?;
    Some(TunnelOutcome {
        bonds: m(&|o| o.bonds),
        energy_error: outs
            .iter()
            .map(|o| o.energy_error)
            .fold(first.energy_error, |a, b| if b.abs() > a.abs() { b } else { a }),
        sag_max: m(&|o| o.sag_max),
        sag_mean: m(&|o| o.sag_mean),
        broken_intra: m(&|o| o.broken_intra),
        failed_inter: m(&|o| o.failed_inter),
        fragments: m(&|o| o.fragments),
        smashed: m(&|o| o.smashed),
        static_s: m(&|o| o.static_s),
        dynamic_s: m(&|o| o.dynamic_s),
        total_s: m(&|o| o.total_s),
        peak_mb: outs.iter().filter_map(|o| o.peak_mb).reduce(f64::max),
    })
}

/// A table row for a group of tunnel runs: mean ± sample standard deviation over the seeds.
fn tunnel_group_row(label: String, outs: &[TunnelOutcome]) -> Vec<String> {
    let col = |f: &dyn Fn(&TunnelOutcome) -> f64, d| mean_sd_text(&outs.iter().map(f).collect::<Vec<_>>(), d);
    vec![
        label,
        col(&|o| o.bonds, 6),
        col(&|o| o.sag_max * 1e3, 3),
        col(&|o| o.sag_mean * 1e3, 3),
        col(&|o| o.broken_intra, 4),
        col(&|o| o.failed_inter, 4),
        col(&|o| o.fragments, 3),
        col(&|o| o.smashed, 3),
        pct(tunnel_mean(outs).map(|o| o.energy_error)),
        col(&|o| o.static_s, 3),
        col(&|o| o.dynamic_s, 3),
        col(&|o| o.total_s, 3),
        sig(outs.iter().filter_map(|o| o.peak_mb).reduce(f64::max), 3),
    ]
}

const TUNNEL_HEADER: [&str; 13] = [
    "mesh",
    "bonds",
    "roof sag max (mm)",
    "roof sag mean (mm)",
    "intra broken",
    "inter failed",
    "fragments",
    "smashed",
    "energy error",
    "static (s)",
    "dynamic (s)",
    "all stages (s)",
    "peak (MB)",
];

fn tunnel_base(root: &Path, plan: &Plan) -> Result<Value> {
    let mut v = scenes::load(root, "pipelines/tunnel/tunnel.json")?;
    if let Some(d) = plan.tunnel_duration {
        v["dynamic"]["duration"] = d.into();
        v["dynamic"]["output_interval"] = (d / 4.0).into();
    }
    Ok(v)
}

pub fn tunnel_mesh(
    r: &Runner,
    root: &Path,
    plan: &Plan,
    rep: &mut Report,
    choices: &mut Vec<Choice>,
) -> Result<Vec<(f64, Option<TunnelRef>)>> {
    rep.heading("6. The tunnel scene against mesh size");
    let base = tunnel_base(root, plan)?;
    let default_h = scene_mesh_size(&base);
    let duration = base["dynamic"]["duration"].as_f64().unwrap_or(f64::NAN);
    let seeds = plan.tunnel_seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ");
    rep.para(&format!(
        "The roadway scene (pipelines/tunnel/tunnel.json: static stage with in-situ stresses and gravity, excavation, collapse \
         at the paper's dt = 1e-6 s) at each mesh size, 400 blocks, Voronoi seeds {seeds}, over the first {duration} s of the \
         collapse (the whole scene in the full plan). Roof sag: the downward motion during the collapse (last frame minus \
         first) of the nodes above the opening (x < 4 m, 11 m <= y < 13 m); mean ± sample standard deviation over the seeds. \
         'Within 5 %': the means of both the largest and the mean sag within 5 % of the finest size's, among the sizes where \
         every seed's energy balance error is at most 1 %."
    ));
    let mut rows = Vec::new();
    let mut outs: Vec<(f64, TunnelOutcome)> = Vec::new();
    let mut groups: Vec<Vec<TunnelOutcome>> = Vec::new();
    let mut jsn = Vec::new();
    let mut pts = (vec![], vec![]);
    for &h in &plan.tunnel_sizes {
        let v = scenes::with_mesh_size(base.clone(), h.into());
        let label = format!("uniform {} m", sig(Some(h), 3));
        let (group, failed) = tunnel_group(r, &v, &format!("tunnel-{}", tag(h)), plan, &label, TUNNEL_HEADER.len())?;
        rows.extend(failed);
        let Some(o) = tunnel_mean(&group) else { continue };
        pts.0.push((o.total_s, o.sag_max * 1e3));
        pts.1.push((o.total_s, o.sag_mean * 1e3));
        rows.push(tunnel_group_row(label, &group));
        let runs: Vec<Value> = group.iter().map(|o| json!({"bonds": o.bonds, "sag_max": o.sag_max, "sag_mean": o.sag_mean, "broken_intra": o.broken_intra, "failed_inter": o.failed_inter, "fragments": o.fragments, "smashed": o.smashed, "energy_error": o.energy_error, "total_s": o.total_s})).collect();
        jsn.push(json!({"h": h, "seeds": plan.tunnel_seeds, "runs": runs}));
        if group.len() == plan.tunnel_seeds.len() {
            outs.push((h, o));
            groups.push(group);
        }
    }
    rep.table(&TUNNEL_HEADER, &rows);
    rep.plot(
        "tunnel-sag-vs-time.png",
        "Tunnel roof sag (mean over seeds) vs wall time (uniform mesh sizes)",
        ("wall time, all stages (s)", true),
        ("roof sag (mm)", false),
        vec![Series { label: "largest".into(), points: pts.0 }, Series { label: "mean".into(), points: pts.1 }],
    );
    let valid: Vec<(f64, TunnelOutcome)> =
        outs.iter().filter(|(_, o)| o.energy_error.abs() <= VALID_ENERGY_ERROR).cloned().collect();
    if let Some(i) = cheapest_converged(&valid, |a, b| tunnel_within(&a.1, &b.1)) {
        let outs = &valid;
        let converged = i + 1 < outs.len();
        let finest = outs[outs.len() - 1].0;
        choices.push(Choice {
            scene: "tunnel".into(),
            knob: "mesh_size".into(),
            default: format!("{} m", sig(Some(default_h), 3)),
            chosen: if converged { format!("{} m", sig(Some(outs[i].0), 3)) } else { "none: not converged".into() },
            same: converged && (outs[i].0 - default_h).abs() < 1e-9,
            why: if converged {
                format!("the coarsest size from which every finer valid one has the mean largest and mean roof sag within 5 % of the finest ({} m)", sig(Some(finest), 3))
            } else {
                format!("no coarser size has both mean roof sags within 5 % of the finest valid one ({} m); see section 6", sig(Some(finest), 3))
            },
        });
    }
    rep.data.insert("tunnel_mesh".into(), Value::Array(jsn));
    Ok(outs.into_iter().zip(groups).map(|((h, o), g)| (h, Some(TunnelRef(o, g)))).collect())
}

/// A tunnel mesh's mean outcome over the seeds and its runs, for the size-field comparison.
pub struct TunnelRef(TunnelOutcome, Vec<TunnelOutcome>);

// ---------------------------------------------------------------- size fields

pub fn size_fields(
    r: &Runner,
    root: &Path,
    plan: &Plan,
    tunnel: &[(f64, Option<TunnelRef>)],
    rep: &mut Report,
) -> Result<()> {
    rep.heading("7. Size fields: fine where it matters, coarse elsewhere");
    let (near, far) = plan.impact_field;
    rep.para(&format!(
        "Impact (100 m/s): the target graded from {} mm within 10 mm of the impact face under the flyer (the segment y = 0.1 m, \
         0.03 <= x <= 0.07 m) to {} mm beyond 50 mm, the flyer at {} mm; against the uniform meshes at both sizes, over the \
         same seeds as section 2.",
        sig(Some(near * 1e3), 3),
        sig(Some(far * 1e3), 3),
        sig(Some(near * 1e3), 3)
    ));
    let base = impact_base(root, "impact-fast", plan)?;
    let field = scenes::size_field(near, far, 0.01, 0.05, json!([{ "segment": [[0.03, 0.1], [0.07, 0.1]] }]));
    let header = [
        "mesh",
        "bonds",
        "fragments",
        "smashed",
        "x50 (mm)",
        "intra broken",
        "energy error (max)",
        "solve (s)",
        "all stages (s)",
        "within 5 % of the uniform fine mesh",
    ];
    let mut rows = Vec::new();
    let mut groups: Vec<(String, Vec<Outcome>)> = Vec::new();
    for (label, mesh) in [
        (format!("uniform {} mm", sig(Some(far * 1e3), 3)), Value::from(far)),
        (format!("graded {}-{} mm", sig(Some(near * 1e3), 3), sig(Some(far * 1e3), 3)), field.clone()),
        (format!("uniform {} mm", sig(Some(near * 1e3), 3)), Value::from(near)),
    ] {
        let mut outs = Vec::new();
        for &seed in &plan.seeds {
            let v = if mesh.is_object() {
                scenes::impact_with_field(base.clone(), mesh.clone(), near)
            } else {
                scenes::impact_mesh(base.clone(), mesh.as_f64().unwrap_or(near))
            };
            let v = scenes::with_seed(v, seed);
            let name = if let Some(h) = mesh.as_f64() {
                format!("impact-fast-{}-seed{seed}", tag(h))
            } else {
                format!("impact-fast-graded-seed{seed}")
            };
            let run = r.run(&name, &v, Stages::IMPACT)?;
            if run.ok() {
                outs.push(outcome(&run)?);
            } else {
                rows.push(failed_row(&run, vec![format!("{label}, seed {seed}")], header.len()));
            }
        }
        groups.push((label, outs));
    }
    let fine = groups.last().map(|g| g.1.clone()).unwrap_or_default();
    let mut jsn = Vec::new();
    for (label, outs) in &groups {
        let col = |f: &dyn Fn(&Outcome) -> f64, d| mean_sd_text(&outs.iter().map(f).collect::<Vec<_>>(), d);
        rows.push(vec![
            label.clone(),
            col(&|o| o.bonds, 6),
            col(&|o| o.fragments, 4),
            col(&|o| o.smashed, 3),
            col(&|o| o.x50.unwrap_or(f64::NAN) * 1e3, 3),
            col(&|o| o.broken_intra, 4),
            pct(outs.iter().map(|o| o.energy_error).reduce(f64::max)),
            col(&|o| o.solve_s, 3),
            col(&|o| o.total_s, 3),
            if outs.is_empty() {
                "-".into()
            } else if outs.iter().any(|o| o.energy_error.abs() > VALID_ENERGY_ERROR) {
                "invalid: energy balance error above 1 %".into()
            } else if impact_within(outs, &fine) {
                "yes".into()
            } else {
                "no".into()
            },
        ]);
        jsn.push(json!({"mesh": label, "runs": outs.iter().map(outcome_json).collect::<Vec<_>>()}));
    }
    rep.table(&header, &rows);

    let (tn, tf) = plan.tunnel_field;
    rep.para(&format!(
        "Tunnel: graded from {} m within 1 m of the excavation's outline to {} m beyond 6 m; against the uniform meshes at both \
         sizes (section 6), over the same seeds.",
        sig(Some(tn), 3),
        sig(Some(tf), 3)
    ));
    let tb = tunnel_base(root, plan)?;
    let tfield = scenes::size_field(tn, tf, 1.0, 6.0, json!(["excavation"]));
    let glabel = format!("graded {}-{} m", sig(Some(tn), 3), sig(Some(tf), 3));
    let (graded, failed) =
        tunnel_group(r, &scenes::with_mesh_size(tb, tfield), "tunnel-graded", plan, &glabel, TUNNEL_HEADER.len() + 1)?;
    let find = |h: f64| tunnel.iter().find(|(x, _)| (x - h).abs() < 1e-12 * h).and_then(|(_, o)| o.as_ref());
    let fine_t = find(tn).map(|t| t.0.clone());
    let within = |o: &TunnelOutcome| match &fine_t {
        Some(f) if tunnel_within(o, f) => "yes".to_string(),
        Some(_) => "no".into(),
        None => "-".into(),
    };
    let mut trows = failed;
    for h in [tf, tn] {
        if let Some(t) = find(h) {
            let mut row = tunnel_group_row(format!("uniform {} m", sig(Some(h), 3)), &t.1);
            row.push(within(&t.0));
            trows.push(row);
        }
        if h == tf
            && let Some(o) = tunnel_mean(&graded)
        {
            jsn.push(json!({"mesh": "tunnel graded", "bonds": o.bonds, "sag_max": o.sag_max, "sag_mean": o.sag_mean, "total_s": o.total_s, "runs": graded.len()}));
            let mut row = tunnel_group_row(glabel.clone(), &graded);
            row.push(within(&o));
            trows.push(row);
        }
    }
    let mut th: Vec<&str> = TUNNEL_HEADER.to_vec();
    th.push("within 5 % of the uniform fine mesh");
    rep.table(&th, &trows);
    rep.data.insert("size_fields".into(), Value::Array(jsn));
    Ok(())
}

// ---------------------------------------------------------------- unused features

pub fn unused_features(r: &Runner, root: &Path, plan: &Plan, bins: &Path, rep: &mut Report) -> Result<()> {
    rep.heading("8. Features a scene does not use cost nothing");
    let mut rows = Vec::new();
    let mut jsn = Vec::new();
    let mut one_body_rate = None;
    let mut bonds_one = None;
    let cases = [
        ("one body, no blocks", scenes::cost_plate(false)),
        ("the same and a second body 1 m away", scenes::cost_plate(true)),
    ];
    for (k, (label, v)) in cases.iter().enumerate() {
        // The best of three runs: the machine is shared, and a rate can only be slowed down.
        let mut best: Option<(f64, Run)> = None;
        let mut failed = None;
        for rep in 0..3 {
            let run =
                r.run(&format!("cost-plate-{k}-run{rep}"), &scenes::named(v.clone(), "study-cost"), Stages::DYNAMIC)?;
            if !run.ok() {
                failed = Some(run);
                break;
            }
            let rate = run.json("dynamic.json")?["bond_updates_per_second"].as_f64().unwrap_or(f64::NAN);
            if best.as_ref().is_none_or(|(b, _)| rate > *b) {
                best = Some((rate, run));
            }
        }
        if let Some(run) = failed {
            rows.push(failed_row(&run, vec![label.to_string()], 7));
            continue;
        }
        let Some((rate, run)) = best else { continue };
        let model = run.json("model.json")?;
        let dy = run.json("dynamic.json")?;
        let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        if k == 0 {
            one_body_rate = Some(rate);
            bonds_one = model["bonds"]["total"].as_f64();
        }
        rows.push(vec![
            label.to_string(),
            sig(Some(f(&model["bonds"]["total"])), 6),
            sig(Some(f(&model["bonds"]["inter"])), 3),
            format!("{}", dy["contact"]["active"]),
            sig(Some(f(&dy["steps"])), 6),
            sig(Some(rate), 3),
            sig(one_body_rate.map(|r0| rate / r0), 3),
        ]);
        jsn.push(json!({"case": label, "bonds": model["bonds"]["total"], "inter": model["bonds"]["inter"], "contact_active": dy["contact"]["active"], "steps": dy["steps"], "bond_updates_per_second": rate}));
    }
    // The bare kernel (no loads, no contact stage, no watchdog, no frames) at the same size.
    if let (Some(b), Some(r0)) = (bonds_one, one_body_rate) {
        match kernel_rate(bins, b, plan.kernel_steps) {
            Ok(k) => {
                rows.push(vec![
                    "bench-kernel: the bond kernel alone".into(),
                    sig(Some(b), 6),
                    "-".into(),
                    "-".into(),
                    sig(Some(plan.kernel_steps as f64), 6),
                    sig(Some(k), 3),
                    sig(Some(k / r0), 3),
                ]);
                jsn.push(json!({"case": "bench-kernel", "bonds": b, "bond_updates_per_second": k}));
            }
            Err(e) => rows.push(vec![
                format!("bench-kernel failed: {e}"),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
            ]),
        }
    }
    rep.para(
        "Contact and inter-block bonds: a plate of about 7e4 bonds (one body, no blocks; a 1 MPa step load, 5e-4 s, two \
         frames) against the same plate with a small second body far away, which turns the contact stage on, and against \
         `bench-kernel` (the bond kernel alone) at the same bond count. Without blocks there is no inter-block bond; with \
         one body and no broken bond the contact stage does no search. The rate is solve-dynamic's bond updates per second \
         over its stepping loop (frames included), the best of three runs; bench-kernel's is its best step. The last column \
         is each rate over the one-body run's.",
    );
    rep.table(
        &["case", "bonds", "inter bonds", "contact active", "steps", "bond updates/s", "rate / one-body rate"],
        &rows,
    );

    // Static stage: only in pipelines whose scene has initial loads.
    let mut srows = Vec::new();
    for (dir, scene) in pipeline_scenes(root)? {
        let v = scenes::load(root, &format!("pipelines/{dir}/{scene}.json"))?;
        let g = v["gravity"].as_array().is_some_and(|g| g.iter().any(|x| x.as_f64().unwrap_or(0.0) != 0.0));
        let p = v["boundary"].as_array().is_some_and(|b| b.iter().any(|x| x["pressure"].is_number()));
        let planned = pipeline_has_static(root, &scene)?;
        srows.push(vec![
            scene.clone(),
            format!("{}", g || p),
            format!("{planned}"),
            if (g || p) == planned { "yes".into() } else { "NO".into() },
        ]);
        jsn.push(json!({"scene": scene, "initial_loads": g || p, "static_stage": planned}));
    }
    rep.para("Static stage: a scene's pipeline runs solve-static exactly when the scene has initial loads (gravity or a boundary pressure); from `make -n` of each pipeline.");
    rep.table(&["scene", "initial loads", "pipeline runs solve-static", "as it should"], &srows);
    rep.data.insert("unused_features".into(), Value::Array(jsn));
    Ok(())
}

/// The best bond updates per second of `bench-kernel` at `bonds` bonds, 2 threads.
fn kernel_rate(bins: &Path, bonds: f64, steps: usize) -> Result<f64> {
    let out = std::process::Command::new(bins.join("bench-kernel"))
        .args(["--sizes", &format!("{bonds:.0}"), "--threads", "2", "--steps", &steps.to_string()])
        .output()?;
    anyhow::ensure!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    // The table's data row: bonds nodes threads steps wall best median ...; the best step's
    // rate, as the solver runs are the best of three.
    let row = text.lines().rfind(|l| l.split_whitespace().next().is_some_and(|w| w.parse::<f64>().is_ok()));
    let best = row.and_then(|l| l.split_whitespace().nth(5)).and_then(|w| w.parse::<f64>().ok());
    best.ok_or_else(|| anyhow::anyhow!("no rate in bench-kernel's output: {text}"))
}

/// The scenes that pipelines/*/ hold: (folder, scene name).
pub fn pipeline_scenes(root: &Path) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    for d in std::fs::read_dir(root.join("pipelines"))? {
        let d = d?.path();
        if !d.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&d)? {
            let f = f?.path();
            if f.extension().is_some_and(|e| e == "json") {
                let dir = d.file_name().unwrap_or_default().to_string_lossy().into_owned();
                out.push((dir, f.file_stem().unwrap_or_default().to_string_lossy().into_owned()));
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Whether `make -n` of a scene's report plans a solve-static command.
pub fn pipeline_has_static(root: &Path, scene: &str) -> Result<bool> {
    let out = std::process::Command::new("make")
        .arg("-n")
        .arg("-B")
        .arg("-C")
        .arg(root)
        .arg(format!("build/{scene}/report.json"))
        .output()?;
    anyhow::ensure!(
        out.status.success(),
        "make -n build/{scene}/report.json failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(String::from_utf8_lossy(&out.stdout).lines().any(|l| l.contains("/solve-static ")))
}
