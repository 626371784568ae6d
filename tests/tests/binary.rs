//! Binary MSH 4.1 through the real stages (`--format binary`, docs/files.md): classify-bonds,
//! solve-static and solve-dynamic write the same numbers in either format, bit for bit, and
//! every stage that reads a model or a state file reads both, so that plot-model and
//! fragment-report write the same bytes from either. A truncated binary file is refused with
//! exit status 2 and one line naming it, and make's `FORMAT` passes the choice to a pipeline's
//! stages. Restarts from binary files: restart.rs; meshio, gmsh and the VTU converter on binary
//! files: files.rs.

use chain_tests::*;
use msh::DataSection;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// One data block: section, name, frame index, time bits, tags, value bits.
type Block = (DataSection, String, i64, u64, Vec<usize>, Vec<u64>);

/// What an MSH file holds, every number as its bits: the mesh without its data, the node
/// coordinates, and the data blocks in file order.
fn decoded(path: &Path) -> (msh::Mesh, Vec<[u64; 3]>, Vec<Block>) {
    let mut m = mesh(path);
    let bits = |section, b: &msh::DataBlock| {
        let values = b.values.iter().map(|v| v.to_bits()).collect();
        (section, b.name.clone(), b.step, b.time.to_bits(), b.tags.to_vec(), values)
    };
    let node_data = m.node_data.iter().map(|b| bits(DataSection::Node, b));
    let blocks = node_data.chain(m.element_data.iter().map(|b| bits(DataSection::Element, b))).collect();
    let xyz = m.nodes.iter().map(|n| n.xyz.map(f64::to_bits)).collect();
    m.node_data.clear();
    m.element_data.clear();
    (m, xyz, blocks)
}

/// `ascii` is ASCII, `binary` binary, and both hold the same mesh and numbers.
fn same_numbers(ascii: &Path, binary: &Path) {
    assert!(!is_binary(ascii), "{} is not ASCII", ascii.display());
    assert!(is_binary(binary), "{} is not binary", binary.display());
    let (a, b) = (decoded(ascii), decoded(binary));
    assert!(a.0 == b.0, "{} and {}: other meshes", ascii.display(), binary.display());
    assert!(a.1 == b.1, "{} and {}: other node coordinates", ascii.display(), binary.display());
    assert_eq!(a.2.len(), b.2.len(), "{} and {}: data blocks", ascii.display(), binary.display());
    for (x, y) in a.2.iter().zip(&b.2) {
        assert!(x == y, "{}: block {} of frame {} differs", binary.display(), x.1, x.2);
    }
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A JSON file without the keys that hold timings (and, for the restart file, the model's
/// fingerprint: the bytes of model.msh, which differ between the formats).
fn json_without(path: &Path, keys: &[&str]) -> Value {
    let mut v = json(path);
    for k in keys {
        v.as_object_mut().unwrap().remove(*k);
    }
    v
}

use chain_tests::DYNAMIC_TIMINGS as TIMINGS;

fn same_bytes(a: &Path, b: &Path) {
    assert!(std::fs::read(a).unwrap() == std::fs::read(b).unwrap(), "{} and {} differ", a.display(), b.display());
}

#[test]
fn the_small_impact_in_binary_gives_the_ascii_frames_and_report() {
    let dir = scratch("binary-impact");
    let c = geometry_chain(&root().join("tests/scenes/small-impact.json"), &dir);
    let (o, format, binary) = (Path::new("-o"), Path::new("--format"), Path::new("binary"));
    let model_bin = dir.join("model-bin.msh");
    run_ok("classify-bonds", &[&c.scenario, &c.mesh, &c.blocks, o, &model_bin, format, binary]);
    same_numbers(&c.model, &model_bin);
    same_bytes(&c.model.with_extension("json"), &model_bin.with_extension("json"));
    let pictures = [dir.join("model.png"), dir.join("model-bin.png")];
    run_ok("plot-model", &[&c.scenario, &c.model, &c.blocks, o, &pictures[0]]);
    run_ok("plot-model", &[&c.scenario, &model_bin, &c.blocks, o, &pictures[1]]);
    same_bytes(&pictures[0], &pictures[1]);

    // ASCII throughout, binary throughout, and a binary run of the ASCII model.
    let runs = [dir.join("ascii.msh"), dir.join("binary.msh"), dir.join("mixed.msh")];
    run_ok("solve-dynamic", &[&c.scenario, &c.model, o, &runs[0]]);
    run_ok("solve-dynamic", &[&c.scenario, &model_bin, o, &runs[1], format, binary]);
    run_ok("solve-dynamic", &[&c.scenario, &c.model, o, &runs[2], format, binary]);
    for run in &runs[1..] {
        same_numbers(&runs[0], run);
        let (a, b) = (runs[0].with_extension("json"), run.with_extension("json"));
        assert_eq!(json_without(&a, TIMINGS), json_without(&b, TIMINGS), "{}", b.display());
        let (a, b) = (runs[0].with_extension("restart.json"), run.with_extension("restart.json"));
        assert_eq!(json_without(&a, &["model"]), json_without(&b, &["model"]), "{}", b.display());
    }

    // The report of either, from the model in either format: the same bytes.
    let reports = [dir.join("ascii/report.json"), dir.join("binary/report.json"), dir.join("mixed/report.json")];
    for (report, (model, run)) in
        reports.iter().zip([(&c.model, &runs[0]), (&model_bin, &runs[1]), (&model_bin, &runs[0])])
    {
        std::fs::create_dir_all(report.parent().unwrap()).unwrap();
        run_ok("fragment-report", &[&c.scenario, model, run, &c.blocks, o, report]);
    }
    for report in &reports[1..] {
        for name in ["report.json", "fragments.csv", "distribution.csv", "fragments.png", "distribution.png"] {
            same_bytes(&reports[0].with_file_name(name), &report.with_file_name(name));
        }
    }
}

/// make's `FORMAT` through a real pipeline: the paper's impact in a scratch build directory,
/// with the binaries `make test` built (`CARGO=true`: the pipeline's rule for a binary would
/// run cargo, whose lock the running tests hold).
#[test]
fn make_s_format_writes_the_pipeline_s_msh_files_and_switching_it_remakes_the_scene() {
    let build = scratch("make-format");
    let make = |format: &str| {
        let out = std::process::Command::new("make")
            .args(["-s", "-C"])
            .arg(root())
            .args(["CARGO=true", "QUIET=--quiet", &format!("FORMAT={format}"), &format!("BUILD={}", build.display())])
            .arg("impact")
            .output()
            .expect("run make");
        assert!(out.status.success(), "make impact FORMAT={format}: {}", String::from_utf8_lossy(&out.stderr));
    };
    let scene = build.join("impact");
    let (model, dynamic, report) = (scene.join("model.msh"), scene.join("dynamic.msh"), scene.join("report.json"));
    make("binary");
    assert!(is_binary(&model) && is_binary(&dynamic), "FORMAT=binary wrote ASCII");
    let binary_report = std::fs::read(&report).unwrap();
    make("ascii");
    assert!(!is_binary(&model) && !is_binary(&dynamic), "switching to FORMAT=ascii did not remake the scene");
    assert!(std::fs::read(&report).unwrap() == binary_report, "the report differs between the two formats");
    let made = std::fs::metadata(&dynamic).unwrap().modified().unwrap();
    make("ascii");
    assert_eq!(std::fs::metadata(&dynamic).unwrap().modified().unwrap(), made, "the same FORMAT remade dynamic.msh");
}

#[test]
fn a_binary_static_state_starts_the_dynamic_stage_as_the_ascii_one() {
    // The small plate under its static loads, a hole excavated from it after the static stage:
    // the dynamic stage's state holds a part of the model.
    let dir = scratch("binary-static");
    let mut v = json(&root().join("tests/scenes/static-small.json"));
    v["excavation"] = serde_json::json!({"polygon": [[0.006, 0.006], [0.014, 0.006], [0.014, 0.014], [0.006, 0.014]]});
    v["dynamic"] = serde_json::json!({"dt": "auto", "duration": 1e-5, "output_interval": 2.5e-6});
    let scene = dir.join("scene.json");
    std::fs::write(&scene, v.to_string()).unwrap();
    let c = geometry_chain(&scene, &dir);
    let (o, format, binary, initial) =
        (Path::new("-o"), Path::new("--format"), Path::new("binary"), Path::new("--initial"));
    let statics = [dir.join("static.msh"), dir.join("static-bin.msh")];
    run_ok("solve-static", &[&c.scenario, &c.model, o, &statics[0]]);
    run_ok("solve-static", &[&c.scenario, &c.model, o, &statics[1], format, binary]);
    same_numbers(&statics[0], &statics[1]);
    same_bytes(&dir.join("static-stress.png"), &dir.join("static-bin-stress.png"));
    let runs = [dir.join("ascii.msh"), dir.join("binary.msh")];
    run_ok("solve-dynamic", &[&c.scenario, &c.model, initial, &statics[0], o, &runs[0]]);
    run_ok("solve-dynamic", &[&c.scenario, &c.model, initial, &statics[1], o, &runs[1], format, binary]);
    same_numbers(&runs[0], &runs[1]);
    assert!(mesh(&runs[1]).nodes.len() < mesh(&c.model).nodes.len(), "the excavation removed nodes");
    let (a, b) = (runs[0].with_extension("json"), runs[1].with_extension("json"));
    assert_eq!(json_without(&a, TIMINGS), json_without(&b, TIMINGS));
}

#[test]
fn a_truncated_binary_file_is_refused_naming_it() {
    let dir = scratch("binary-truncated");
    let c = geometry_chain(&root().join("tests/scenes/small-impact.json"), &dir);
    let (o, format, binary) = (Path::new("-o"), Path::new("--format"), Path::new("binary"));
    let (model_bin, dynamic) = (dir.join("model-bin.msh"), dir.join("dynamic.msh"));
    run_ok("classify-bonds", &[&c.scenario, &c.mesh, &c.blocks, o, &model_bin, format, binary]);
    run_ok("solve-dynamic", &[&c.scenario, &model_bin, o, &dynamic, format, binary]);
    let cut = |from: &Path, name: &str| -> PathBuf {
        let bytes = std::fs::read(from).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, &bytes[..bytes.len() * 2 / 3]).unwrap();
        path
    };
    let refused = |stage: &str, args: &[&Path], file: &Path, output: &Path| {
        let mut all = args.to_vec();
        all.extend([o, output]);
        let out = run(stage, &all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stage}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{stage}: one line: {err}");
        assert!(err.contains(&file.display().to_string()), "{stage} does not name {}: {err}", file.display());
        assert!(!err.contains("panicked"), "{stage}: {err}");
        assert!(!output.exists(), "{stage} wrote {}", output.display());
    };
    let report = dir.join("report.json");
    let cut_dynamic = cut(&dynamic, "cut-dynamic.msh");
    refused("fragment-report", &[&c.scenario, &model_bin, &cut_dynamic, &c.blocks], &cut_dynamic, &report);
    let cut_model = cut(&model_bin, "cut-model.msh");
    refused("fragment-report", &[&c.scenario, &cut_model, &dynamic, &c.blocks], &cut_model, &report);
    refused("solve-dynamic", &[&c.scenario, &cut_model], &cut_model, &dir.join("next.msh"));
    refused("plot-model", &[&c.scenario, &cut_model, &c.blocks], &cut_model, &dir.join("model.png"));
    // A restart from a cut state file (its restart file whole beside it).
    std::fs::copy(dynamic.with_extension("restart.json"), cut_dynamic.with_extension("restart.json")).unwrap();
    let mut longer = json(&c.scenario);
    longer["dynamic"]["duration"] = (2.0 * longer["dynamic"]["duration"].as_f64().unwrap()).into();
    let longer_scene = dir.join("longer.json");
    std::fs::write(&longer_scene, longer.to_string()).unwrap();
    let restart = Path::new("--restart");
    refused("solve-dynamic", &[&longer_scene, &model_bin, restart, &cut_dynamic], &cut_dynamic, &dir.join("next.msh"));
}
