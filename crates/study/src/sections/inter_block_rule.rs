//! Section 5: the inter-block rule `bond` against `cell` on both impact scenes.

use super::common::{failed_row, tag};
use super::impact::{impact_base, outcome, outcome_json};
use super::plan::Plan;
use crate::report::{Report, pct, sig};
use crate::runner::{Runner, Stages};
use crate::scenes;
use anyhow::Result;
use scenario::InterBlockRule;
use serde_json::{Value, json};
use std::path::Path;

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
        for rule in [InterBlockRule::Bond, InterBlockRule::Cell] {
            let mut v = base.clone();
            v.inter_block_rule = rule;
            let rule = rule_name(rule);
            // The scene's own rule is the scene itself: the same run as section 2's seed 2020.
            let name = if v == base {
                format!("{scene}-{}-seed2020", tag(scenes::mesh_size(&v)))
            } else {
                format!("{scene}-rule-{rule}")
            };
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

/// The rule as the scenario file names it.
fn rule_name(rule: InterBlockRule) -> &'static str {
    match rule {
        InterBlockRule::Bond => "bond",
        InterBlockRule::Cell => "cell",
    }
}
