//! Section 6: the tunnel scene against mesh size over several Voronoi seeds (roof sag), and
//! the tunnel outcomes, groups and rows that section 7 compares its graded mesh with.

use super::common::{Choice, TOLERANCE, VALID_ENERGY_ERROR, cheapest_converged, failed_row, tag};
use super::plan::Plan;
use crate::measure;
use crate::report::{Report, mean_sd_text, pct, sig};
use crate::runner::{Run, Runner, Stages};
use crate::scenes;
use anyhow::Result;
use pictures::trade::Series;
use scenario::{MeshSize, Scenario};
use serde_json::{Value, json};
use std::path::Path;

#[derive(Clone, Debug)]
pub(crate) struct TunnelOutcome {
    pub(crate) bonds: f64,
    pub(crate) energy_error: f64,
    pub(crate) sag_max: f64,
    pub(crate) sag_mean: f64,
    pub(crate) broken_intra: f64,
    pub(crate) failed_inter: f64,
    pub(crate) fragments: f64,
    pub(crate) smashed: f64,
    pub(crate) static_s: f64,
    pub(crate) dynamic_s: f64,
    pub(crate) total_s: f64,
    pub(crate) peak_mb: Option<f64>,
}

pub(crate) fn tunnel_outcome(run: &Run) -> Result<TunnelOutcome> {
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

pub(crate) fn tunnel_within(a: &TunnelOutcome, b: &TunnelOutcome) -> bool {
    (a.sag_max - b.sag_max).abs() <= TOLERANCE * b.sag_max.abs()
        && (a.sag_mean - b.sag_mean).abs() <= TOLERANCE * b.sag_mean.abs()
}

/// The runs of one tunnel mesh over the plan's seeds: `name` for the scene's own seed (the
/// first), `name-seedN` for the others. Returns the outcomes and a row per failed run.
pub(crate) fn tunnel_group(
    r: &Runner,
    v: &Scenario,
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
pub(crate) fn tunnel_mean(outs: &[TunnelOutcome]) -> Option<TunnelOutcome> {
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
pub(crate) fn tunnel_group_row(label: String, outs: &[TunnelOutcome]) -> Vec<String> {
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

pub(crate) const TUNNEL_HEADER: [&str; 13] = [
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

pub(crate) fn tunnel_base(root: &Path, plan: &Plan) -> Result<Scenario> {
    scenes::shortened(root, "pipelines/tunnel/tunnel.json", plan.tunnel_duration)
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
    let default_h = scenes::mesh_size(&base);
    let duration = base.dynamic.as_ref().map_or(f64::NAN, |d| d.duration);
    let step = match base.dynamic.as_ref().map(|d| d.dt) {
        Some(scenario::TimeStep::Fixed(dt)) => format!("dt = {dt:e} s"),
        _ => "the automatic dt (0.9 of the stable bound)".to_string(),
    };
    let seeds = plan.tunnel_seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ");
    rep.para(&format!(
        "The roadway scene (pipelines/tunnel/tunnel.json: static stage with in-situ stresses and gravity, excavation, collapse \
         at {step}) at each mesh size, 400 blocks, Voronoi seeds {seeds}, over the first {duration} s of the \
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
        let v = scenes::with_mesh_size(base.clone(), MeshSize::Uniform(h));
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
pub struct TunnelRef(pub(crate) TunnelOutcome, pub(crate) Vec<TunnelOutcome>);
