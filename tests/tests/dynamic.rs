//! solve-dynamic through the real stages: the stable bound enforced, the watchdog, the
//! impact scenes' breakage, no overlap of flyer and target, determinism across threads.

use chain_tests::*;
use math::Point;
use std::path::{Path, PathBuf};

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("json")
}

/// A copy of a scenario with edits, in `dir`.
fn edited(src: &str, dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let mut v = json(&root().join(src));
    edit(&mut v);
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}

fn dynamic(c: &Chain, dir: &Path, extra: &[&str]) -> (std::process::Output, PathBuf) {
    let out = dir.join("dynamic.msh");
    let mut args: Vec<&Path> = vec![&c.scenario, &c.model, Path::new("-o"), &out];
    for e in extra {
        args.push(Path::new(e));
    }
    (run("solve-dynamic", &args), out)
}

#[test]
fn the_stable_bound_is_enforced_and_the_watchdog_keeps_the_last_good_state() {
    let dir = scratch("dyn-stability");
    let base = geometry_chain(&root().join("tests/scenes/small-impact.json"), &dir);
    let (ok, out) = dynamic(&base, &dir, &[]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let bound = json(&out.with_extension("json"))["dt_stable"].as_f64().unwrap();

    // 0.9 of the bound runs.
    let s = edited("tests/scenes/small-impact.json", &dir, "dt09.json", |v| v["dynamic"]["dt"] = (0.9 * bound).into());
    let c = Chain { scenario: s, ..geometry_chain(&root().join("tests/scenes/small-impact.json"), &dir) };
    let (r, _) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "0.9 of the bound: {}", String::from_utf8_lossy(&r.stderr));

    // Twice the bound is refused, naming both numbers, and nothing is written.
    let s = edited("tests/scenes/small-impact.json", &dir, "dt2.json", |v| v["dynamic"]["dt"] = (2.0 * bound).into());
    let c = Chain { scenario: s, ..c };
    let _ = std::fs::remove_file(dir.join("dynamic.msh"));
    let (r, out) = dynamic(&c, &dir, &[]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("dynamic.dt") && err.contains("stable bound"), "{err}");
    assert!(!out.exists());

    // Forced, the watchdog stops it cleanly: exit 1, the last good state kept aside.
    let (r, out) = dynamic(&c, &dir, &["--allow-unstable"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(err.contains("unstable at step") && !err.contains("panicked"), "{err}");
    assert!(!out.exists(), "no dynamic.msh for make to take as up to date");
    let kept = dir.join("dynamic.last-good.msh");
    let m = mesh(&kept);
    let last = m.node_data.iter().rfind(|b| b.name == "displacement").expect("frames kept");
    assert!(last.values.iter().all(|v| v.is_finite()), "the last good frame is finite");
}

/// Broken intra and failed inter bonds at the end of a run, and the broken intra bonds'
/// mean height against the target's.
fn impact(scene: &str, name: &str) -> (u64, u64, Option<f64>, serde_json::Value, Chain, PathBuf) {
    let dir = scratch(name);
    let c = geometry_chain(&root().join(scene), &dir);
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "{scene}: {}", String::from_utf8_lossy(&r.stderr));
    let summary = json(&out.with_extension("json"));
    let last = summary["history"].as_array().unwrap().last().unwrap().clone();
    let (bi, fi) = (last["broken_intra"].as_u64().unwrap(), last["failed_inter"].as_u64().unwrap());
    // Where did intra bonds break? The state of the last frame, over the model's bonds.
    let model = chain_files::from_msh(&mesh(&c.model), 1.0).unwrap();
    let states = mesh(&out);
    let state = states.element_data.iter().rfind(|b| b.name == "state").unwrap();
    let index = states.element_index();
    let bond_tags: Vec<usize> = states.elements.iter().filter(|e| e.entity_dim == 1).map(|e| e.tag).collect();
    let mut ys = Vec::new();
    for (b, tag) in model.bonds.iter().zip(&bond_tags) {
        let v = state.value(state.tags.iter().position(|t| t == *tag).unwrap())[0];
        let _ = index.get(*tag);
        if v == 1.0 && b.kind == dvib::BondKind::Intra {
            ys.push(0.5 * (model.nodes[b.nodes[0]][1] + model.nodes[b.nodes[1]][1]));
        }
    }
    let mean = if ys.is_empty() { None } else { Some(ys.iter().sum::<f64>() / ys.len() as f64) };
    (bi, fi, mean, summary, c, out)
}

#[test]
fn the_paper_impact_separates_blocks() {
    let (_bi, fi, _, summary, c, out) = impact("pipelines/impact/impact.json", "dyn-impact");
    assert!(fi > 100, "inter-block bonds fail at 25 m/s: {fi}");
    assert!(summary["dt"].as_f64().unwrap() <= summary["dt_stable"].as_f64().unwrap());
    no_overlap(&c, &out);
}

#[test]
fn at_100_m_s_blocks_break_near_the_impact_face() {
    let (bi, fi, mean, _, _, _) = impact("pipelines/impact/impact-fast.json", "dyn-impact-fast");
    assert!(bi > 0 && fi > 0, "intra {bi}, inter {fi}");
    // The target spans y in [0, 0.1] and is struck at y = 0.1: breakage sits in its upper half.
    let y = mean.unwrap();
    assert!(y > 0.05, "broken intra bonds at mean height {y} m");
}

#[test]
fn elastic_twins_break_no_intra_block_bond() {
    for (scene, name) in [
        ("pipelines/impact/impact-elastic.json", "dyn-el"),
        ("pipelines/impact/impact-fast-elastic.json", "dyn-fast-el"),
    ] {
        let (bi, fi, _, _, _, _) = impact(scene, name);
        assert_eq!(bi, 0, "{scene}: beta null breaks nothing");
        assert!(fi > 0, "{scene}: blocks still separate");
    }
}

/// No flyer node inside a (deformed) target cell at any frame.
fn no_overlap(c: &Chain, out: &Path) {
    let model = chain_files::from_msh(&mesh(&c.model), 1.0).unwrap();
    let frames = mesh(out);
    let index = frames.node_index();
    for disp in frames.node_data.iter().filter(|b| b.name == "displacement") {
        let mut x = model.nodes.clone();
        for (t, v) in disp.iter() {
            if let Some(i) = index.get(t) {
                x[i] = Point::new(x[i].x + v[0], x[i].y + v[1]);
            }
        }
        for (i, p) in x.iter().enumerate().filter(|(i, _)| model.body[*i] == 1) {
            for cell in model.cells.iter().filter(|c| c.body == 0) {
                // The CGAL bridge takes coordinate arrays.
                let poly: Vec<[f64; 2]> = cell.nodes.iter().map(|&k| x[k].into()).collect();
                assert_ne!(
                    cgal_bridge::locate((*p).into(), &poly),
                    cgal_bridge::Side::Inside,
                    "flyer node {i} inside target cell {} at t = {}",
                    cell.tag,
                    disp.time
                );
            }
        }
    }
}

#[test]
fn outputs_are_identical_whatever_the_thread_count() {
    let dir = scratch("dyn-threads");
    let c = geometry_chain(&root().join("tests/scenes/small-impact.json"), &dir);
    let (a, out) = dynamic(&c, &dir, &["--threads", "1"]);
    assert!(a.status.success());
    let one = std::fs::read(&out).unwrap();
    let (b, out) = dynamic(&c, &dir, &["--threads", "2"]);
    assert!(b.status.success());
    assert_eq!(one, std::fs::read(&out).unwrap(), "dynamic.msh differs between 1 and 2 threads");
}

fn balance(summary: &serde_json::Value) -> f64 {
    summary["energy_balance_error"].as_f64().unwrap()
}

#[test]
fn two_elastic_bodies_colliding_keep_their_energy() {
    // The impact with an unbroken, linear elastic target (no blocks, beta null): kinetic +
    // strain + contact is conserved to 0.5 % (the bound; the penalty's kink at the
    // contact distance leaves an error second order in dt, 1e-4 here).
    let dir = scratch("dyn-elastic-energy");
    let scene = edited("pipelines/impact/impact.json", &dir, "elastic.json", |v| {
        v["bodies"][0].as_object_mut().unwrap().remove("blocks");
        v["materials"]["rock"]["intra"]["beta"] = serde_json::Value::Null;
        v["dynamic"]["duration"] = 3e-4.into();
    });
    let c = geometry_chain(&scene, &dir);
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s = json(&out.with_extension("json"));
    assert!(s["history"].as_array().unwrap().last().unwrap()["contact"].is_number());
    assert!(balance(&s) < 5e-3, "energy balance error {}", balance(&s));
    no_overlap(&c, &out);
}

#[test]
fn with_breakage_the_balance_closes_and_improves_with_a_smaller_step() {
    // docs/physics.md, section 6: breakage releases a bond's energy within one step, so the balance
    // error is first order in dt; the issue asks 2 % at the auto step and a smaller error at
    // half of it.
    let dir = scratch("dyn-fracture-energy");
    let scene =
        edited("pipelines/impact/impact-fast.json", &dir, "fast.json", |v| v["dynamic"]["duration"] = 3e-4.into());
    let c = geometry_chain(&scene, &dir);
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success());
    let auto = json(&out.with_extension("json"));
    let dt = auto["dt_final"].as_f64().unwrap();
    let last = &auto["history"].as_array().unwrap().last().unwrap().clone();
    assert!(last["broken_intra"].as_u64().unwrap() > 0, "bonds break in this run");
    assert!(balance(&auto) < 0.02, "auto step: {}", balance(&auto));
    let half = edited("pipelines/impact/impact-fast.json", &dir, "fast-half.json", |v| {
        v["dynamic"]["duration"] = 3e-4.into();
        v["dynamic"]["dt"] = (0.5 * dt).into();
    });
    let c = Chain { scenario: half, ..c };
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let halved = json(&out.with_extension("json"));
    assert!(balance(&halved) < balance(&auto), "dt/2: {} vs dt: {}", balance(&halved), balance(&auto));
}

/// fragment-report on a run of `scene`; returns report.json and the blocks.
fn report_of(scene: &str, name: &str) -> (serde_json::Value, geometry::BlockSet) {
    let dir = scratch(name);
    let c = geometry_chain(&root().join(scene), &dir);
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let report = dir.join("report.json");
    run_ok("fragment-report", &[&c.scenario, &c.model, &out, &c.blocks, Path::new("-o"), &report]);
    (json(&report), blocks(&c.blocks))
}

#[test]
fn smashed_blocks_lie_near_the_impact_and_elastic_twins_smash_none() {
    let (r, set) = report_of("pipelines/impact/impact-fast.json", "report-fast");
    let smashed: Vec<usize> =
        r["blocks"]["smashed_ids"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    assert!(!smashed.is_empty(), "blocks are smashed at 100 m/s");
    // The flyer strikes the middle of the top face, (0.05, 0.1).
    let dist = |id: usize| {
        let b = set.bodies[0].blocks.iter().find(|b| b.id == id).unwrap();
        let g = scenario::polygon::centroid(&b.polygon);
        (g[0] - 0.05).hypot(g[1] - 0.1)
    };
    let all: Vec<f64> = set.bodies[0].blocks.iter().map(|b| dist(b.id)).collect();
    let mean_all = all.iter().sum::<f64>() / all.len() as f64;
    let mean_smashed = smashed.iter().map(|&i| dist(i)).sum::<f64>() / smashed.len() as f64;
    assert!(mean_smashed < mean_all, "smashed blocks at {mean_smashed} m from the impact, all at {mean_all} m");

    for scene in ["pipelines/impact/impact-fast-elastic.json", "pipelines/impact/impact-elastic.json"] {
        let (r, set) = report_of(scene, "report-elastic");
        assert_eq!(r["blocks"]["smashed"].as_u64(), Some(0), "{scene}");
        // Every fragment is a union of whole blocks: each block is in exactly one fragment.
        let mut seen = std::collections::HashMap::new();
        for f in r["fragments"]["list"].as_array().unwrap() {
            for b in f["blocks"].as_array().unwrap() {
                *seen.entry(b.as_u64().unwrap()).or_insert(0) += 1;
            }
        }
        let n = set.bodies[0].blocks.len();
        assert_eq!(seen.len(), n, "{scene}: every block in a fragment");
        // Except the blocks the mesh does not resolve (nodes joined only by inter bonds),
        // which fragment-report lists as split by the mesh.
        let by_mesh: Vec<u64> =
            r["blocks"]["split_by_mesh_ids"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
        assert!(by_mesh.len() <= 3, "{scene}: {} blocks split by the mesh", by_mesh.len());
        assert!(seen.iter().all(|(b, &k)| k == 1 || by_mesh.contains(b)), "{scene}: a block split over fragments");
    }
}

#[test]
fn a_fine_body_near_a_coarse_one_starts_at_rest() {
    // A flyer meshed at 2 mm resting 1.5 mm above a target meshed at 3.5 mm: the default
    // contact distance (half the median bond length of the finest body, about 1 mm) leaves
    // them apart. With the median over all bonds (about 1.8 mm, the target's) they started
    // in contact and the penalty energy released at t = 0 ran away within 100 steps.
    let dir = scratch("dyn-mixed-sizes");
    let s = edited("pipelines/impact/impact.json", &dir, "mixed.json", |v| {
        v["bodies"][0]["mesh_size"] = 0.0035.into();
        v["bodies"][1]["initial_velocity"] = serde_json::json!([0.0, 0.0]);
        v["dynamic"]["duration"] = 2e-5.into();
        v["dynamic"]["output_interval"] = 1e-5.into();
    });
    let c = geometry_chain(&s, &dir);
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let summary = json(&out.with_extension("json"));
    // At rest and apart: no energy from nothing (the floor: round-off of a model at rest).
    for h in summary["history"].as_array().unwrap() {
        let e = h["kinetic"].as_f64().unwrap() + h["strain"].as_f64().unwrap() + h["contact"].as_f64().unwrap();
        assert!(e < 1e-9, "energy {e} J appeared at t = {}", h["time"]);
    }
}

#[test]
fn a_model_of_another_scenario_is_refused() {
    // layers.json has three materials, small-impact.json two: the model's material index 2
    // names nothing in small-impact (found by review of the fuzzers' report: excavation
    // indexed the materials with it and would have panicked).
    let dir = scratch("dyn-other-model");
    let layers = geometry_chain(&root().join("tests/scenes/layers.json"), &dir);
    let out = dir.join("dynamic.msh");
    for (stage, scene) in [("solve-dynamic", "small-impact.json"), ("solve-static", "static-patch-stress.json")] {
        let r = run(stage, &[&root().join("tests/scenes").join(scene), &layers.model, Path::new("-o"), &out]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{stage}: {err}");
        assert!(err.contains("material index") && err.lines().count() == 1 && !out.exists(), "{stage}: {err}");
    }
}

/// The 100 m/s impact at 1.41 mm with Voronoi seed `seed`, run to 0.6 ms (past the old
/// failures, at 0.44-0.47 ms): it must keep its energy to 1 % (the study's bound for a
/// valid run), smash blocks and keep the flyer out of the target. Returns dynamic.json.
fn fast_fine(seed: u64) -> serde_json::Value {
    let dir = scratch(&format!("dyn-fast-fine-{seed}"));
    let scene = edited("pipelines/impact/impact-fast.json", &dir, "fast-fine.json", |v| {
        let h = 2e-3 / 2f64.sqrt();
        v["bodies"][0]["mesh_size"] = h.into();
        v["bodies"][1]["mesh_size"] = h.into();
        v["bodies"][0]["blocks"]["seed"] = seed.into();
        v["dynamic"]["duration"] = 6e-4.into();
    });
    let c = geometry_chain(&scene, &dir);
    let (r, out) = dynamic(&c, &dir, &[]);
    assert!(r.status.success(), "seed {seed}: {}", String::from_utf8_lossy(&r.stderr));
    let s = json(&out.with_extension("json"));
    let last = s["history"].as_array().unwrap().last().unwrap().clone();
    assert!(last["broken_intra"].as_u64().unwrap() > 100, "seed {seed}: blocks are smashed at 100 m/s");
    assert!(balance(&s) < 0.01, "seed {seed}: energy balance error {}", balance(&s));
    no_overlap(&c, &out);
    s
}

#[test]
fn at_100_m_s_a_fine_mesh_keeps_its_energy() {
    // The case traced in issue 6: seed 3 ran away at 0.44 ms (4.7e4 J against 2.4e3 J at
    // the start: a node behind a face entered its edge's slab from the side, and a pass
    // appeared 0.48 mm deep). The signed-distance gap alone fixes it: no pass is cut
    // (measured: energy balance 0.55 %).
    let s = fast_fine(3);
    assert_eq!(s["contact"]["passes_cut"], 0);
}

#[test]
fn at_100_m_s_a_crushed_zone_no_longer_flips_a_pass() {
    // Seed 4 ran away with the signed-distance gap alone, at 0.47 ms: a pass whose in/out
    // sign flipped in the crushed zone, where a torn cell had turned inside out, appeared
    // 2 d_c deep (4.5e4 J in one step). Cutting passes that appear too deep saved it (7 cut
    // over the millisecond, balance 0.22 %; the cut itself is tested in the contact crate,
    // tests/behind.rs). Torn cells now keep their orientation (docs/physics.md section 8.10),
    // so the sign no longer flips: no pass needs cutting, and the balance holds (fast_fine).
    let s = fast_fine(4);
    println!("seed 4: balance {:.3e}, contact {}", balance(&s), s["contact"]);
    assert_eq!(s["contact"]["passes_cut"], 0, "{}", s["contact"]);
}
