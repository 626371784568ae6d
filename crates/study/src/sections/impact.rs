//! What an impact run (or any dynamic run with a fragment report) gave, read from its output
//! files; when two groups of runs agree; and the impact scene each section starts from.

use super::common::TOLERANCE;
use super::plan::Plan;
use crate::measure;
use crate::report::mean_sd;
use crate::runner::Run;
use crate::scenes;
use anyhow::Result;
use scenario::Scenario;
use serde_json::{Value, json};
use std::path::Path;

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
    let thickness = run.scenario()?.thickness;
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

pub(crate) fn outcome_json(o: &Outcome) -> Value {
    json!({"bonds": o.bonds, "unresolved_blocks": o.unresolved, "inter_bonds": o.inter_bonds, "fragments": o.fragments, "smashed": o.smashed, "x50": o.x50,
           "broken_intra": o.broken_intra, "failed_inter": o.failed_inter, "energy_error": o.energy_error, "dt": o.dt,
           "dt_stable": o.dt_stable, "steps": o.steps, "solve_s": o.solve_s, "total_s": o.total_s, "peak_mb": o.peak_mb})
}

/// The impact results of several runs (seeds) agree with a reference within the tolerance:
/// mean fragment count and mean x50 within 5 %, mean smashed count within 5 % of the blocks.
pub(crate) fn impact_within(a: &[Outcome], reference: &[Outcome]) -> bool {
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
pub(crate) fn impact_base(root: &Path, scene: &str, plan: &Plan) -> Result<Scenario> {
    scenes::shortened(root, &format!("pipelines/impact/{scene}.json"), plan.impact_duration)
}
