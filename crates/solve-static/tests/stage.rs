//! The stage's contract: bad input exits 2 with a message naming the key and writes nothing,
//! a solve that cannot finish exits 1, breakage is counted and irreversible, and the files
//! read back (meshio as the third-party reader, every element covered by every field).

mod common;
use common::*;
use std::path::Path;

fn solve_status(run: &Run) -> (i32, String) {
    let out = common::run("solve-static", &[&run.scenario, &run.model, Path::new("-o"), &run.output]);
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn nothing_written(run: &Run) {
    for p in [run.output.clone(), run.output.with_extension("json"), run.dir.join("static-stress.png")] {
        assert!(!p.exists(), "{} was written", p.display());
    }
}

#[test]
fn a_scene_without_a_static_section_is_refused() {
    let mut s = scene_json("static-small.json");
    s.as_object_mut().unwrap().remove("static");
    let run = model(&s, &scratch("no-static"));
    let (code, err) = solve_status(&run);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("scenario.json") && err.contains("static"), "{err}");
    nothing_written(&run);
}

#[test]
fn an_unsupported_body_is_a_mechanism_named_clearly() {
    let dir = scratch("mechanism");
    let mut s = scene_json("static-small.json");
    s["boundary"] = serde_json::json!([]);
    let run = model(&s, &dir);
    let (code, err) = solve_status(&run);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("mechanism")
            && err.contains("'plate'")
            && err.contains("translate in x")
            && err.contains("singular"),
        "{err}"
    );
    nothing_written(&run);
    // Rollers on ymin alone hold y and the rotation, not x.
    s["boundary"] = serde_json::json!([{"body": "plate", "side": "ymin", "fix": ["y"]}]);
    std::fs::write(&run.scenario, s.to_string()).unwrap();
    let (code, err) = solve_status(&run);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("translate in x") && !err.contains("translate in y"), "{err}");
    // Both components at one corner: the plate can still rotate about it.
    s["boundary"] = serde_json::json!([{"body": "plate", "side": "xmin", "fix": ["x", "y"]}]);
    std::fs::write(&run.scenario, s.to_string()).unwrap();
    assert_eq!(solve_status(&run).0, 0, "a clamped side holds the plate");
}

#[test]
fn newton_that_does_not_converge_exits_1_naming_step_iteration_and_residual() {
    let mut s = scene_json("static-nonlinear.json");
    s["static"]["max_iterations"] = 2.into();
    let run = model(&s, &scratch("not-converged"));
    let (code, err) = solve_status(&run);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("load step 1") && err.contains("2 iterations") && err.contains("residual"), "{err}");
    nothing_written(&run);
}

#[test]
fn bonds_break_irreversibly_and_are_counted() {
    let run = solve(&scene_json("static-breakage.json"), "breakage");
    let j = run.json();
    let steps = j["steps"].as_array().unwrap();
    let broken: Vec<u64> = steps.iter().map(|s| s["broken_intra"].as_u64().unwrap()).collect();
    eprintln!(
        "broken per step: {broken:?}; rounds per step: {:?}",
        steps.iter().map(|s| s["rounds"].as_array().unwrap().len()).collect::<Vec<_>>()
    );
    // Below the weak zone's strength (strain 1e-4) at load factors 0.25 and 0.5 (far-field
    // strain 4e-5, 8e-5 and concentrations under 25 %): nothing breaks.
    assert_eq!(&broken[..2], &[0, 0]);
    let total: u64 = broken.iter().sum();
    assert!(total > 0 && j["totals"]["broken_intra"] == total);
    // A step that breaks bonds solves its level again until none breaks.
    for s in steps {
        let rounds = s["rounds"].as_array().unwrap();
        assert_eq!(rounds.last().unwrap()["broken_intra"], 0, "the last round breaks nothing");
        if s["broken_intra"].as_u64().unwrap() > 0 {
            assert!(rounds.len() >= 2);
        }
    }
    // The file: as many bonds in state 1 as counted, all in the weak zone's material, none
    // carrying tension.
    let m = run.state();
    let model = run.model_mesh();
    let state = field(&m, false, "state");
    let force = field(&m, false, "force");
    let material = field(&model, false, "material");
    let weak = 1.0; // materials sorted by name: rock 0, weak 1
    let mut in_file = 0;
    for (k, e) in m.elements.iter().enumerate() {
        if e.entity_dim != 1 {
            assert_eq!(state.value(k)[0], -1.0);
            continue;
        }
        if state.value(k)[0] == 1.0 {
            in_file += 1;
            assert_eq!(material.value(k)[0], weak, "a bond broke outside the weak zone");
            assert!(force.value(k)[0] <= 0.0, "a broken bond carries tension");
        }
    }
    assert_eq!(in_file, total);
    assert!(j["totals"]["balance"].as_f64().unwrap() <= 1e-8);
}

#[test]
fn the_files_read_back_with_meshio_and_every_element_has_every_field() {
    let run = solve(&scene_json("static-small.json"), "files");
    let m = run.state();
    let ne = m.elements.len();
    for (name, comps) in [("state", 1), ("force", 1), ("stress", 9)] {
        let b = field(&m, false, name);
        assert_eq!(b.len(), ne, "{name} covers every element");
        assert_eq!(b.components, comps);
        assert_eq!(b.tags, m.elements.iter().map(|e| e.tag).collect::<Vec<_>>(), "{name} in file order");
    }
    for name in ["displacement", "velocity"] {
        let b = field(&m, true, name);
        assert_eq!((b.len(), b.components), (m.nodes.len(), 3));
    }
    assert!(field(&m, true, "velocity").values.iter().all(|v| *v == 0.0));
    // Fixed components stay at zero.
    let x = positions(&m);
    let u = displacements(&m);
    for (p, d) in x.iter().zip(&u) {
        if p[0].abs() < 1e-12 {
            assert_eq!(d[0], 0.0);
        }
        if p[1].abs() < 1e-12 {
            assert_eq!(d[1], 0.0);
        }
    }
    let out = python(
        "import sys, meshio\n\
         m = meshio.read(sys.argv[1])\n\
         n = sum(len(c.data) for c in m.cells)\n\
         print(m.point_data['displacement'].shape[1], len(m.cell_data['stress']), sum(len(s) for s in m.cell_data['stress']) == n)",
        &[&run.output],
    );
    assert_eq!(
        out.trim(),
        format!(
            "3 {} True",
            m.elements.iter().map(|e| (e.entity_dim, e.entity_tag)).collect::<std::collections::BTreeSet<_>>().len()
        ),
        "meshio: {out}"
    );
    let png = std::fs::read(run.dir.join("static-stress.png")).expect("the picture");
    assert_eq!(&png[1..4], b"PNG");
}

fn python(code: &str, args: &[&Path]) -> String {
    let out = std::process::Command::new("/usr/bin/python3")
        .arg("-c")
        .arg(code)
        .args(args)
        .output()
        .expect("/usr/bin/python3");
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}
