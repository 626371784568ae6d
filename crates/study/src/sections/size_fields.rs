//! Section 7: size fields (fine where it matters, coarse elsewhere) on the fast impact and
//! the tunnel, against the uniform meshes at both ends.

use super::common::{VALID_ENERGY_ERROR, failed_row, tag};
use super::impact::{Outcome, impact_base, impact_within, outcome, outcome_json};
use super::plan::Plan;
use super::tunnel::{
    TUNNEL_HEADER, TunnelOutcome, TunnelRef, tunnel_base, tunnel_group, tunnel_group_row, tunnel_mean, tunnel_within,
};
use crate::report::{Report, mean_sd_text, pct, sig};
use crate::runner::{Runner, Stages};
use crate::scenes;
use anyhow::Result;
use scenario::{Feature, MeshSize};
use serde_json::{Value, json};
use std::path::Path;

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
    let field = scenes::size_field(near, far, 0.01, 0.05, vec![Feature::Segment([[0.03, 0.1], [0.07, 0.1]])]);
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
        (format!("uniform {} mm", sig(Some(far * 1e3), 3)), MeshSize::Uniform(far)),
        (format!("graded {}-{} mm", sig(Some(near * 1e3), 3), sig(Some(far * 1e3), 3)), field.clone()),
        (format!("uniform {} mm", sig(Some(near * 1e3), 3)), MeshSize::Uniform(near)),
    ] {
        let mut outs = Vec::new();
        for &seed in &plan.seeds {
            let (v, name) = match &mesh {
                MeshSize::Uniform(h) => {
                    (scenes::impact_mesh(base.clone(), *h), format!("impact-fast-{}-seed{seed}", tag(*h)))
                }
                MeshSize::Field(_) => (
                    scenes::impact_with_field(base.clone(), mesh.clone(), near),
                    format!("impact-fast-graded-seed{seed}"),
                ),
            };
            let v = scenes::with_seed(v, seed);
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
    let tfield = scenes::size_field(tn, tf, 1.0, 6.0, vec![Feature::Excavation]);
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
