//! Section 4: the inter-block compression cap m against the deepest embedment, the stable
//! time step and cost.

use super::common::failed_row;
use super::impact::{impact_base, outcome, outcome_json};
use super::plan::Plan;
use crate::measure;
use crate::report::{Report, pct, sig};
use crate::runner::{Runner, Stages};
use crate::scenes;
use anyhow::Result;
use pictures::trade::Series;
use scenario::TimeStep;
use serde_json::{Value, json};
use std::path::Path;

pub fn compression_cap(r: &Runner, root: &Path, plan: &Plan, rep: &mut Report) -> Result<()> {
    rep.heading("4. The compression cap m against embedment, stable dt and cost");
    let mut base = impact_base(root, "impact-fast", plan)?;
    // Frames every 20 us (the embedment is sampled at the frames).
    let dy = scenes::dynamic(&mut base)?;
    dy.output_interval = dy.duration / 50.0;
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
            scenes::dynamic(&mut v)?.dt = TimeStep::Fixed(0.9 * smallest_bound);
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
        let (depth, stretch) = measure::deepest_embedment(&run.model(v.thickness)?, &run.msh("dynamic.msh")?)?;
        let dc = scenes::inter_dc(&v);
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
