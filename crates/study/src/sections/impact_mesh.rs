//! Section 2: both impact scenes against mesh size and Voronoi seed, and the cheapest mesh
//! size within 5 % of the finest.

use super::common::{Choice, VALID_ENERGY_ERROR, cheapest_converged, tag};
use super::impact::{Outcome, impact_base, impact_within, outcome, outcome_json};
use super::plan::Plan;
use crate::report::{Report, mean_sd_text, pct, sig};
use crate::runner::{Runner, Stages};
use crate::scenes;
use anyhow::Result;
use pictures::trade::Series;
use serde_json::{Value, json};
use std::path::Path;

pub fn impact_mesh_and_seeds(
    r: &Runner,
    root: &Path,
    plan: &Plan,
    rep: &mut Report,
    choices: &mut Vec<Choice>,
) -> Result<()> {
    rep.heading("2. The impact scene against mesh size and Voronoi seed");
    rep.para(&format!(
        "The impact scenes ({}: the paper's 25 m/s and 100 m/s, where blocks are smashed, and the same two with both bond \
         laws in the strength and fracture-energy form, `-soft`) at {} mesh sizes and {} Voronoi seeds each (100 blocks; the flyer meshed at the same size, at most its own 2 mm: the flyer starts 1.5 mm above the target, and the default contact distance is half the finest mesh size). Fragments: connected pieces at the last frame; smashed: blocks \
         split into pieces holding > 5 % of the block; x50: the median fragment size (equivalent diameter) of the mass passing \
         curve. Mean ± sample standard deviation over the seeds: the standard deviation is the scatter a user must expect \
         from the block pattern alone. 'Converged' compares each size's means with the finest size's: fragments and x50 \
         within 5 %, smashed blocks within 5 of 100, among the sizes where every seed ran with an energy balance error of \
         at most 1 %. 'Blocks the mesh splits': blocks whose nodes their own intra-block bonds do not connect (blocks \
         smaller than a few cells); such a block falls apart when its inter-block bonds fail, with no intra-block bond \
         broken, and fragment-report lists it as split by the mesh, not as smashed.",
        plan.impact_scenes.join(", "),
        plan.impact_sizes.len(),
        plan.seeds.len()
    ));
    let mut all = serde_json::Map::new();
    for &scene in &plan.impact_scenes {
        let base = impact_base(root, scene, plan)?;
        let default_h = scenes::mesh_size(&base);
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
        rep.para(&two_finest(&per_size, plan.seeds.len()));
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

/// The two finest sizes where every seed ran, compared: the relative difference of their mean
/// fragment count, x50 and smashed blocks, and whether all three are within 10 % (a smashed
/// count within 10 % of the blocks, since a few smashed blocks make a relative difference
/// meaningless).
fn two_finest(per_size: &[(f64, Vec<Outcome>)], seeds: usize) -> String {
    let full: Vec<&(f64, Vec<Outcome>)> = per_size.iter().filter(|(_, o)| o.len() == seeds).collect();
    let [.., (ha, a), (hb, b)] = full.as_slice() else {
        return "Two finest sizes: fewer than two sizes where every seed ran.".into();
    };
    let mean = |v: &[Outcome], f: &dyn Fn(&Outcome) -> f64| v.iter().map(f).sum::<f64>() / v.len() as f64;
    let rel = |f: &dyn Fn(&Outcome) -> f64| (mean(a, f) - mean(b, f)).abs() / mean(b, f).abs();
    let fragments = rel(&|o| o.fragments);
    let x50 = rel(&|o| o.x50.unwrap_or(f64::NAN));
    let blocks = b.first().map_or(f64::NAN, |o| o.blocks);
    let smashed = (mean(a, &|o| o.smashed) - mean(b, &|o| o.smashed)).abs();
    let within = fragments <= 0.1 && x50 <= 0.1 && smashed <= 0.1 * blocks;
    format!(
        "Two finest sizes ({} and {} mm, means over {seeds} seeds): fragments differ by {}, x50 by {}, smashed blocks by {} \
         ({} of the {} blocks): {}.",
        sig(Some(ha * 1e3), 3),
        sig(Some(hb * 1e3), 3),
        pct(Some(fragments)),
        pct(Some(x50)),
        sig(Some(smashed), 2),
        pct(Some(smashed / blocks)),
        blocks,
        if within { "converged (all three within 10 %)" } else { "not converged (not all within 10 %)" }
    )
}
