//! Section 3: a fixed time step at fractions of the stable bound against energy error and
//! cost, and the largest fraction within 5 % of the smallest.

use super::common::{Choice, failed_row, tag};
use super::impact::{Outcome, impact_base, impact_within, outcome, outcome_json};
use super::plan::Plan;
use crate::report::{Report, pct, sig};
use crate::runner::{Runner, Stages};
use crate::scenes;
use anyhow::Result;
use pictures::trade::Series;
use scenario::TimeStep;
use serde_json::json;
use std::path::Path;

pub fn time_step(r: &Runner, root: &Path, plan: &Plan, rep: &mut Report, choices: &mut Vec<Choice>) -> Result<()> {
    rep.heading("3. Time step against energy error and cost");
    let base = impact_base(root, "impact-fast", plan)?;
    let h = scenes::mesh_size(&base);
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
        scenes::dynamic(&mut v)?.dt = TimeStep::Fixed(f * bound);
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
