//! fragment-report as a user runs it, on constructed dynamic.msh files of the real small model
//! (crates/fragments/tests/common: the chain's model of tests/scenes/small.json with bonds
//! broken by hand): golden files, pictures, frame selection, bad inputs.
//!
//! Regenerate the goldens with `UPDATE_GOLDENS=1 cargo test -p fragment-report --test cli`
//! and review them with `git diff data/golden/fragment-report`.

#[path = "../../fragments/tests/common/mod.rs"]
mod common;

use common::*;
use math::{Point, Vector};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const OUTPUTS: [&str; 5] = ["report.json", "fragments.csv", "distribution.csv", "fragments.png", "distribution.png"];

/// An empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fragment-report").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The inputs of a run: the scenario, the model, the blocks (the small scene's) and a
/// dynamic.msh written into `dir`.
struct Inputs {
    scenario: PathBuf,
    model: PathBuf,
    blocks: PathBuf,
    dynamic: PathBuf,
}

fn inputs(dir: &Path, dynamic: &[u8]) -> Inputs {
    let s = small();
    let i = Inputs {
        scenario: root().join("tests/scenes/small.json"),
        model: s.dir.join("model.msh"),
        blocks: s.dir.join("blocks.json"),
        dynamic: dir.join("dynamic.msh"),
    };
    std::fs::write(&i.dynamic, dynamic).unwrap();
    i
}

fn run(i: &Inputs, out: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fragment-report"))
        .arg(&i.scenario)
        .arg(&i.model)
        .arg(&i.dynamic)
        .arg(&i.blocks)
        .arg("-o")
        .arg(out.join("report.json"))
        .arg("--quiet")
        .args(extra)
        .output()
        .expect("run fragment-report")
}

/// The masses of report.json add up: the counted and the excluded to all fragments, the
/// listed fragments to all (1e-12 relative), per role too; the counts as well. Returns the
/// total mass.
fn assert_reconciles(r: &serde_json::Value) -> f64 {
    let mass = |v: &serde_json::Value| v["mass"].as_f64().unwrap();
    let count = |v: &serde_json::Value| v["count"].as_u64().unwrap();
    let x = &r["excluded"];
    let total = mass(&r["fragments"]);
    let sum = mass(&r["distribution"]) + mass(&x["host"]) + mass(&x["unblocked"]) + mass(&x["loose"]);
    assert!((sum - total).abs() <= 1e-12 * total, "{sum} kg counted and excluded, {total} kg in all");
    let list = r["fragments"]["list"].as_array().unwrap();
    let listed: f64 = list.iter().map(mass).sum();
    assert!((listed - total).abs() <= 1e-12 * total, "{listed} kg listed, {total} kg in all");
    let n = count(&r["distribution"]) + count(&x["host"]) + count(&x["unblocked"]) + count(&x["loose"]);
    assert_eq!(n, count(&r["fragments"]));
    let roles =
        [("counted", &r["distribution"]), ("host", &x["host"]), ("unblocked", &x["unblocked"]), ("loose", &x["loose"])];
    for (role, t) in roles {
        let of: Vec<&serde_json::Value> = list.iter().filter(|f| f["role"] == role).collect();
        assert_eq!(of.len() as u64, count(t), "{role}");
        let m: f64 = of.iter().map(|f| mass(f)).sum();
        assert!((m - mass(t)).abs() <= 1e-12 * total, "{role}: {m} kg listed, {} kg in the tally", mass(t));
    }
    total
}

fn run_ok(i: &Inputs, out: &Path, extra: &[&str]) -> serde_json::Value {
    std::fs::create_dir_all(out).unwrap();
    let o = run(i, out, extra);
    assert!(o.status.success(), "fragment-report failed: {}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.is_empty(), "--quiet prints nothing");
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

/// The constructed run of the goldens: four frames 1e-4 s apart. The flyer rebounds upwards
/// at 10 m/s throughout; at frame 2 the second-biggest block is freed and flies off; at
/// frame 3 the biggest block is also freed and cut in two. Freed pieces fly away from the
/// target's centre at a speed proportional to their distance from it (the halves of the cut
/// block also apart from each other), so that nothing overlaps in the pictures.
fn golden_state() -> (Vec<u8>, i64, i64) {
    let s = small();
    let m = &s.model;
    let (b, c) = biggest_two(&s);
    let flyer: Vec<usize> = (0..m.nodes.len()).filter(|&i| m.body[i] == 1).collect();
    let centre = |nodes: &[usize]| {
        let n = nodes.len() as f64;
        Point::new(
            nodes.iter().map(|&i| m.nodes[i].x).sum::<f64>() / n,
            nodes.iter().map(|&i| m.nodes[i].y).sum::<f64>() / n,
        )
    };
    // Away from `from` at 2500 1/s times the distance (m/s).
    let away = |nodes: &[usize], from: Point| 2500.0 * (centre(nodes) - from);
    let target = Point::new(0.01, 0.01);
    let mut frames = Vec::new();
    for k in 0..4 {
        let mut f = FrameSpec::rest(m, k as f64 * 1e-4);
        f.drift(&flyer, Vector::new(0.0, 10.0));
        if k >= 2 {
            free_block(m, c, &mut f.state);
            let nodes = block_nodes(m, c);
            f.drift(&nodes, away(&nodes, target));
        }
        if k >= 3 {
            let (left, right) = cut_block(m, b, &mut f.state);
            let mid = centre(&block_nodes(m, b));
            for half in [&left, &right] {
                f.drift(half, away(half, target) + away(half, mid));
            }
        }
        frames.push(f);
    }
    (dynamic_msh(&s.mesh, m, &frames), b, c)
}

/// The biggest block by node count and the next one (ties: the lower id).
fn biggest_two(s: &Small) -> (i64, i64) {
    let key = |x: &i64| (block_nodes(&s.model, *x).len(), -*x);
    let b = (0..s.blocks as i64).max_by_key(key).unwrap();
    let c = (0..s.blocks as i64).filter(|&x| x != b).max_by_key(key).unwrap();
    (b, c)
}

fn compare(produced: &Path, golden: &Path) {
    let got = std::fs::read_to_string(produced).expect("stage output");
    if std::env::var_os("UPDATE_GOLDENS").is_some() {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::write(golden, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(golden)
        .unwrap_or_else(|_| panic!("{} is missing: run with UPDATE_GOLDENS=1", golden.display()));
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(got.lines().count().min(want.lines().count()));
        panic!(
            "{} differs from {} at line {}:\n  got:  {}\n  want: {}\n(if the change is intended: UPDATE_GOLDENS=1, then review `git diff data/golden`)",
            produced.display(),
            golden.display(),
            line + 1,
            got.lines().nth(line).unwrap_or("<end of file>"),
            want.lines().nth(line).unwrap_or("<end of file>"),
        );
    }
}

#[test]
fn the_constructed_run_matches_its_goldens() {
    let dir = scratch("golden");
    let (dynamic, b, c) = golden_state();
    let i = inputs(&dir, &dynamic);
    let r = run_ok(&i, &dir.join("out"), &[]);
    let golden = root().join("data/golden/fragment-report");
    assert!(!dir.join("out/opening.png").exists(), "no excavation, no opening picture");
    for name in ["report.json", "fragments.csv", "distribution.csv"] {
        compare(&dir.join("out").join(name), &golden.join(name));
    }
    // What the construction says, independently of the goldens.
    assert_eq!(r["frame"], 3);
    assert_eq!(r["time"].as_f64(), Some(3.0 * 1e-4));
    assert_eq!(r["fragments"]["count"], 5, "the rest of the target, block {c}, two halves of block {b}, the flyer");
    assert_eq!(r["blocks"]["count"], 6);
    assert_eq!(r["blocks"]["smashed"], 1);
    assert_eq!(r["blocks"]["smashed_ids"], serde_json::json!([b]));
    let list = r["fragments"]["list"].as_array().unwrap();
    assert!((assert_reconciles(&r) - 1.056).abs() <= 1e-12 * 1.056);
    let flyer = list.iter().find(|f| f["blocks"].as_array().unwrap().is_empty()).unwrap();
    assert!((flyer["velocity"][1].as_f64().unwrap() - 10.0).abs() < 1e-12);
    assert!((flyer["mass"].as_f64().unwrap() - 0.096).abs() < 1e-15);
    // The flyer has no blocks: left out. The small scene has no supports, and the rest of the
    // target (0.43 of 0.96 kg) is no host: the four pieces of the target are counted.
    assert_eq!(flyer["role"], "unblocked");
    assert_eq!(r["excluded"]["unblocked"]["count"], 1);
    assert_eq!((r["excluded"]["host"]["count"].as_u64(), r["excluded"]["loose"]["count"].as_u64()), (Some(0), Some(0)));
    assert_eq!(r["distribution"]["count"], 4);
    assert!((r["distribution"]["mass"].as_f64().unwrap() - 0.96).abs() <= 1e-12);
    let freed = list.iter().find(|f| {
        f["blocks"] == serde_json::json!([c])
            && f["velocity"][0].as_f64().unwrap().hypot(f["velocity"][1].as_f64().unwrap()) > 1.0
    });
    assert!(freed.is_some(), "block {c} flies off whole");
    assert!(r["distribution"]["x50"].as_f64().unwrap() > 0.0);
    assert!(r["distribution"]["rosin_rammler"]["n"].as_f64().unwrap() > 0.0);
    // The report has exactly the docs/files.md keys (and the documented extras).
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        keys(&r),
        [
            "blocks",
            "broken_bonds",
            "distribution",
            "excluded",
            "fragments",
            "frame",
            "include_unblocked",
            "scenario",
            "smash_fraction",
            "time"
        ]
    );
    assert_eq!(keys(&r["fragments"]), ["count", "list", "mass"]);
    assert_eq!(keys(&list[0]), ["area", "blocks", "centroid", "id", "mass", "nodes", "role", "size", "velocity"]);
    assert_eq!(keys(&r["blocks"]), ["count", "smashed", "smashed_ids", "split_by_mesh", "split_by_mesh_ids"]);
    assert_eq!(keys(&r["broken_bonds"]), ["inter", "intra"]);
    assert_eq!(keys(&r["excluded"]), ["host", "loose", "unblocked"]);
    for role in ["host", "loose", "unblocked"] {
        assert_eq!(keys(&r["excluded"][role]), ["count", "mass"]);
    }
    assert_eq!(keys(&r["distribution"]), ["count", "mass", "rosin_rammler", "x50"]);
    assert_eq!(keys(&r["distribution"]["rosin_rammler"]), ["n", "xc"]);
    // The CSV tables: a row per fragment with its role last, a row per distinct counted size
    // ending at 1.
    let csv = std::fs::read_to_string(dir.join("out/fragments.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 5);
    assert!(csv.lines().next().unwrap().ends_with(",blocks,role"));
    assert_eq!(csv.lines().filter(|l| l.ends_with(",counted")).count(), 4);
    let dist = std::fs::read_to_string(dir.join("out/distribution.csv")).unwrap();
    assert!(dist.lines().last().unwrap().split(',').nth(1) == Some("1"));
    assert_eq!(dist.lines().count(), 1 + 4, "four distinct counted sizes");
}

#[test]
fn outputs_are_deterministic() {
    let dir = scratch("determinism");
    let (dynamic, _, _) = golden_state();
    let i = inputs(&dir, &dynamic);
    run_ok(&i, &dir.join("a"), &[]);
    run_ok(&i, &dir.join("b"), &[]);
    for name in OUTPUTS {
        assert_eq!(
            std::fs::read(dir.join("a").join(name)).unwrap(),
            std::fs::read(dir.join("b").join(name)).unwrap(),
            "{name}"
        );
    }
}

/// Decode a PNG: (width, height, RGB bytes).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Distinct colours and the fraction of non-white pixels.
fn colours(rgb: &[u8]) -> (usize, f64) {
    let px: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let mut set: Vec<[u8; 3]> = px.clone();
    set.sort();
    set.dedup();
    let ink = px.iter().filter(|p| **p != [255, 255, 255]).count();
    (set.len(), ink as f64 / px.len() as f64)
}

#[test]
fn the_pictures_have_their_size_and_show_the_fragments() {
    let dir = scratch("pictures");
    let (dynamic, _, _) = golden_state();
    let i = inputs(&dir, &dynamic);
    let out = dir.join("out");
    run_ok(&i, &out, &[]);
    let (w, h, rgb) = decode(&out.join("fragments.png"));
    assert_eq!((w, h), pictures::figures::strip_size(4), "four panels by default");
    assert_eq!((w, h), (1920, 534));
    let (n, ink) = colours(&rgb);
    assert!(n >= 6, "5 fragment colours and the boundary lines at least, got {n}");
    assert!(ink > 0.05, "the strip is not blank: {ink}");
    // Every fragment's colour is in the last panel.
    let last_panel: Vec<u8> = rgb.chunks(3 * w as usize).flat_map(|row| row[3 * 1440..].to_vec()).collect();
    for id in 0..5 {
        let c = pictures::picture::palette(id);
        assert!(last_panel.chunks(3).any(|p| p == c), "fragment {id} is drawn in its colour");
    }
    let (w, h, rgb) = decode(&out.join("distribution.png"));
    assert_eq!((w, h), pictures::figures::DISTRIBUTION_PX);
    let (n, ink) = colours(&rgb);
    assert!(n > 10 && ink > 0.02, "{n} colours, {ink} ink");
    assert!(rgb.chunks(3).any(|p| p == [210, 30, 30]), "the fit is drawn in red");
    assert!(rgb.chunks(3).any(|p| p == [20, 70, 200]), "the curve is drawn in blue");
    // --frames picks the panels.
    let out2 = dir.join("two");
    run_ok(&i, &out2, &["--frames", "0,3"]);
    assert_eq!(decode(&out2.join("fragments.png")).0, 960);
}

#[test]
fn frame_and_smash_fraction_options() {
    let dir = scratch("options");
    let (dynamic, b, c) = golden_state();
    let i = inputs(&dir, &dynamic);
    // Frame 1, nothing broken: the target is its own host, the flyer is left out, and the
    // distribution is empty.
    let r = run_ok(&i, &dir.join("f1"), &["--frame", "1"]);
    assert_eq!((r["frame"].as_i64(), r["fragments"]["count"].as_u64()), (Some(1), Some(2)));
    assert_reconciles(&r);
    assert_eq!(r["distribution"]["count"], 0);
    assert_eq!(r["distribution"]["mass"].as_f64(), Some(0.0));
    assert!(r["distribution"]["x50"].is_null() && r["distribution"]["rosin_rammler"]["xc"].is_null());
    assert!((r["excluded"]["host"]["mass"].as_f64().unwrap() - 0.96).abs() <= 1e-12);
    let dist = std::fs::read_to_string(dir.join("f1/distribution.csv")).unwrap();
    assert_eq!(dist, "size,passing,position,rosin_rammler\n");
    // Frame 2, block c freed: it alone is counted (one size: x50 is its size, no fit).
    let r = run_ok(&i, &dir.join("f2"), &["--frame", "2"]);
    assert_eq!((r["fragments"]["count"].as_u64(), r["blocks"]["smashed"].as_u64()), (Some(3), Some(0)));
    assert_reconciles(&r);
    let list = r["fragments"]["list"].as_array().unwrap();
    let counted: Vec<&serde_json::Value> = list.iter().filter(|f| f["role"] == "counted").collect();
    assert_eq!(counted.len(), 1);
    assert_eq!(counted[0]["blocks"], serde_json::json!([c]));
    assert_eq!(r["distribution"]["x50"], counted[0]["size"]);
    assert!(r["distribution"]["rosin_rammler"]["n"].is_null());
    assert_eq!(r["excluded"]["host"]["count"], 1);
    // The cut halves of block b: smashed at 5 %, not at 50 % (unless exactly even).
    let r = run_ok(&i, &dir.join("half"), &["--smash-fraction", "0.5"]);
    let smashed = r["blocks"]["smashed_ids"].as_array().unwrap().clone();
    assert!(smashed.is_empty() || smashed == [serde_json::json!(b)]);
    let o = run(&i, &dir.join("half"), &["--smash-fraction", "0.7"]);
    assert_eq!(o.status.code(), Some(2), "a fraction above 0.5 is refused");
}

/// The small scene with the target held at its left side (x) and its bottom (y), in `dir`.
fn supported_scene(dir: &Path) -> PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("tests/scenes/small.json")).unwrap()).unwrap();
    v["boundary"] = serde_json::json!([
        {"body": "target", "side": "xmin", "fix": ["x"]},
        {"body": "target", "side": "ymin", "fix": ["y"]},
    ]);
    let path = dir.join("supported.json");
    std::fs::write(&path, v.to_string()).unwrap();
    path
}

#[test]
fn the_held_piece_is_the_host_and_unblocked_bodies_are_counted_on_request() {
    let dir = scratch("host");
    let (dynamic, b, c) = golden_state();
    let s = small();
    let m = &s.model;
    let i = Inputs { scenario: supported_scene(&dir), ..inputs(&dir, &dynamic) };
    let r = run_ok(&i, &dir.join("held"), &[]);
    let total = assert_reconciles(&r);
    // The rest of the target holds nodes on both supported sides (checked on the model): it is
    // the host; the freed block and the halves of the cut one are counted.
    let freed = |k: usize| m.block[k] == b || m.block[k] == c;
    let rest: Vec<usize> = (0..m.nodes.len()).filter(|&k| m.body[k] == 0 && !freed(k)).collect();
    assert!(rest.iter().any(|&k| m.nodes[k].x == 0.0) && rest.iter().any(|&k| m.nodes[k].y == 0.0));
    let list = r["fragments"]["list"].as_array().unwrap();
    let host: Vec<&serde_json::Value> = list.iter().filter(|f| f["role"] == "host").collect();
    assert_eq!(host.len(), 1);
    assert!((host[0]["mass"].as_f64().unwrap() - mass_of(m, &rest)).abs() <= 1e-12 * total);
    assert_eq!(r["distribution"]["count"], 3, "block {c} and the two halves of block {b}");
    // Without the supports the same frame counts the rest of the target too (the golden run),
    // the largest piece: x50 is finer with it left out.
    let free = run_ok(&inputs(&dir, &dynamic), &dir.join("free"), &[]);
    assert_eq!(free["distribution"]["count"], 4);
    assert!(r["distribution"]["x50"].as_f64().unwrap() < free["distribution"]["x50"].as_f64().unwrap());
    // --include-unblocked: the flyer, whole, is its own body's host (all of its mass).
    let r = run_ok(&i, &dir.join("with-flyer"), &["--include-unblocked"]);
    assert_reconciles(&r);
    assert_eq!(r["include_unblocked"], true);
    let list = r["fragments"]["list"].as_array().unwrap();
    let flyer = list.iter().find(|f| f["blocks"] == serde_json::json!([])).unwrap();
    assert_eq!(flyer["role"], "host");
    assert_eq!(r["excluded"]["unblocked"]["count"], 0);
    assert_eq!(r["excluded"]["host"]["count"], 2);
    assert_eq!(r["distribution"]["count"], 3);
}

#[test]
fn an_empty_distribution_still_gives_its_picture() {
    let dir = scratch("empty");
    let (dynamic, _, _) = golden_state();
    let i = inputs(&dir, &dynamic);
    let out = dir.join("out");
    run_ok(&i, &out, &["--frame", "0"]);
    let (w, h, rgb) = decode(&out.join("distribution.png"));
    assert_eq!((w, h), pictures::figures::DISTRIBUTION_PX, "with the caption font installed (make deps)");
    let (n, ink) = colours(&rgb);
    assert!(n > 1 && ink > 0.0 && ink < 0.05, "a caption on white: {n} colours, {ink} ink");
}

/// A run that must fail on bad input: exit status 2, one line naming `file`, no output.
fn refused(i: &Inputs, dir: &Path, extra: &[&str], file: &Path, says: &str) {
    let out = dir.join("out");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let o = run(i, &out, extra);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains(&file.display().to_string()), "names {}: {err}", file.display());
    assert!(err.contains(says), "says {says:?}: {err}");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "no output, no temporary file: {err}");
}

#[test]
fn bad_inputs_exit_2_with_no_output() {
    let s = small();
    let m = &s.model;
    let dir = scratch("bad");
    let frames = vec![FrameSpec::rest(m, 0.0), FrameSpec::rest(m, 1e-5)];
    let good = dynamic_msh(&s.mesh, m, &frames);
    let text = String::from_utf8(good.clone()).unwrap();
    let i = inputs(&dir, &good);

    // A frame that is not in the file.
    refused(&i, &dir, &["--frame", "2"], &i.dynamic, "frame 2 is out of range");
    refused(&i, &dir, &["--frames", "0,5"], &i.dynamic, "frame 5 is out of range");

    // A missing field: drop every velocity block.
    let mut mesh = msh::read(&text).unwrap();
    mesh.node_data.retain(|b| b.name != "velocity");
    let mut bytes = Vec::new();
    msh::write(&mesh, &mut bytes).unwrap();
    std::fs::write(&i.dynamic, &bytes).unwrap();
    refused(&i, &dir, &[], &i.dynamic, "no $NodeData \"velocity\"");

    // No state at all.
    let mut mesh = msh::read(&text).unwrap();
    mesh.element_data.retain(|b| b.name != "state");
    let mut bytes = Vec::new();
    msh::write(&mesh, &mut bytes).unwrap();
    std::fs::write(&i.dynamic, &bytes).unwrap();
    refused(&i, &dir, &[], &i.dynamic, "no $ElementData \"state\"");

    // A state with one bond fewer than the model.
    let mut mesh = msh::read(&text).unwrap();
    let last = mesh.elements.last().unwrap().tag;
    for b in &mut mesh.element_data {
        let keep: Vec<bool> = b.tags.iter().map(|t| t != last).collect();
        let comps = b.components;
        b.values = b.values.chunks(comps).zip(&keep).filter(|(_, k)| **k).flat_map(|(v, _)| v.to_vec()).collect();
        b.tags = b.tags.iter().filter(|&t| t != last).collect();
    }
    let mut bytes = Vec::new();
    msh::write(&mesh, &mut bytes).unwrap();
    std::fs::write(&i.dynamic, &bytes).unwrap();
    refused(&i, &dir, &[], &i.dynamic, &format!("no value for bond {last}"));

    // The state of another model: its mesh lacks a bond of this one.
    let mut mesh = msh::read(&text).unwrap();
    mesh.elements.pop();
    for b in &mut mesh.element_data {
        b.values.truncate(b.values.len() - b.components);
        b.tags.truncate(b.tags.len() - 1);
    }
    let mut bytes = Vec::new();
    msh::write(&mesh, &mut bytes).unwrap();
    std::fs::write(&i.dynamic, &bytes).unwrap();
    refused(&i, &dir, &[], &i.dynamic, "not a state of this model");

    // A state code that is not 0, 1 or 2.
    let mut frames3 = frames.clone();
    frames3[1].state[3] = 7;
    std::fs::write(&i.dynamic, dynamic_msh(&s.mesh, m, &frames3)).unwrap();
    refused(&i, &dir, &[], &i.dynamic, "expected 0, 1 or 2");

    // A truncated file.
    std::fs::write(&i.dynamic, &good[..good.len() / 2]).unwrap();
    refused(&i, &dir, &[], &i.dynamic, "line");

    // A missing file.
    std::fs::remove_file(&i.dynamic).unwrap();
    refused(&i, &dir, &[], &i.dynamic, "cannot read");

    // A model that is not a model, and blocks that do not fit the scene.
    std::fs::write(&i.dynamic, &good).unwrap();
    let bad_model = dir.join("model.msh");
    std::fs::write(&bad_model, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n").unwrap();
    let j = Inputs { model: bad_model.clone(), ..inputs(&dir, &good) };
    refused(&j, &dir, &[], &bad_model, "mass");
    let blocks: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&i.blocks).unwrap()).unwrap();
    let mut fewer = blocks.clone();
    fewer["bodies"][0]["blocks"].as_array_mut().unwrap().pop();
    let bad_blocks = dir.join("blocks.json");
    std::fs::write(&bad_blocks, serde_json::to_string(&fewer).unwrap()).unwrap();
    let j = Inputs { blocks: bad_blocks.clone(), ..inputs(&dir, &good) };
    refused(&j, &dir, &[], &bad_blocks, "bodies[0]");
}

/// The small scene with an excavation in the middle of the target, in `dir`; and the polygon.
fn excavated_scene(dir: &Path) -> (PathBuf, [[f64; 2]; 4]) {
    let polygon = [[0.006, 0.006], [0.014, 0.006], [0.014, 0.014], [0.006, 0.014]];
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("tests/scenes/small.json")).unwrap()).unwrap();
    v["excavation"] = serde_json::json!({ "polygon": polygon });
    let path = dir.join("excavated.json");
    std::fs::write(&path, v.to_string()).unwrap();
    (path, polygon)
}

/// Area of a cell of `model` (m^2), by the shoelace formula.
fn cell_area(model: &dvib::Model, c: &dvib::Cell) -> f64 {
    let p: Vec<Point> = c.nodes.iter().map(|&i| model.nodes[i]).collect();
    let k = p.len();
    (0..k).map(|j| p[j].x * p[(j + 1) % k].y - p[(j + 1) % k].x * p[j].y).sum::<f64>().abs() / 2.0
}

#[test]
fn an_excavated_run_reports_what_moved_into_the_opening() {
    let dir = scratch("opening");
    let s = small();
    let (scene, polygon) = excavated_scene(&dir);
    let sc = scenario::parse(&std::fs::read_to_string(&scene).unwrap()).unwrap();
    let removal = setup::excavate(&sc, &s.model).unwrap();
    let m = &removal.model;
    // By hand: the cells whose centroid is inside the square go; the rim is the remaining nodes
    // they held; the hole's area is theirs.
    let inside =
        |p: Point| (polygon[0][0]..polygon[2][0]).contains(&p.x) && (polygon[0][1]..polygon[2][1]).contains(&p.y);
    let removed: Vec<&dvib::Cell> = s
        .model
        .cells
        .iter()
        .filter(|c| {
            let n = c.nodes.len() as f64;
            inside(Point::from(c.nodes.iter().map(|&i| s.model.nodes[i].coords).sum::<Vector>() / n))
        })
        .collect();
    assert!(removed.len() >= 4, "the excavation removes a few cells: {}", removed.len());
    let hole_area: f64 = removed.iter().map(|c| cell_area(&s.model, c)).sum();
    let new_index = |old: usize| removal.node_of.iter().position(|&k| k == old);
    let rim: Vec<usize> = {
        let mut r: Vec<usize> = removed.iter().flat_map(|c| c.nodes.iter().filter_map(|&i| new_index(i))).collect();
        r.sort();
        r.dedup();
        r
    };
    assert!(rim.len() >= 4);
    // The state file: the remaining model, every node shifted alike before the excavation
    // (the static stage's displacement). Frame 1: the target's corner node, freed, lands in the
    // middle of a removed cell (its mass: a third of each of its triangles); another node lands
    // exactly on a rim node's place; one rim node moves 10 um towards the hole's centre.
    let layout = chain_files::StateLayout::of_model_file(&s.mesh).after(&removal);
    let shift = Vector::new(2e-6, -3e-6);
    let mut rest = FrameSpec::rest(m, 0.0);
    rest.displacement.iter_mut().for_each(|u| *u = shift);
    let mut moved = FrameSpec { time: 1e-5, ..rest.clone() };
    let corner = (0..m.nodes.len()).find(|&i| m.nodes[i] == Point::origin()).unwrap();
    let middle = Point::from(removed[0].nodes.iter().map(|&i| s.model.nodes[i].coords).sum::<Vector>() / 3.0);
    moved.displacement[corner] = shift + (middle - m.nodes[corner]);
    for (k, b) in m.bonds.iter().enumerate() {
        if b.nodes.contains(&corner) {
            moved.state[k] = broken(b.kind);
        }
    }
    let (wall, onto) = (rim[0], rim[1]);
    let other = (0..m.nodes.len()).find(|&i| i != corner && !rim.contains(&i) && m.body[i] == 0).unwrap();
    moved.displacement[other] = shift + (m.nodes[onto] - m.nodes[other]);
    let centre = Point::new(0.01, 0.01);
    let towards = (centre - m.nodes[wall]).normalize() * 1e-5;
    moved.displacement[wall] = shift + towards;
    let dynamic = dynamic_msh(&layout.mesh(&s.mesh), m, &[rest, moved]);
    let i = Inputs { scenario: scene, ..inputs(&dir, &dynamic) };

    // At the excavation: nothing inside, nothing moved.
    let r = run_ok(&i, &dir.join("f0"), &["--frame", "0"]);
    let o = &r["opening"];
    assert_eq!((o["nodes"].as_u64(), o["mass"].as_f64()), (Some(0), Some(0.0)));
    assert_eq!(o["convergence"]["value"].as_f64(), Some(0.0));
    assert_eq!(o["wall_convergence"]["value"].as_f64(), Some(0.0));
    assert!(dir.join("f0/opening.png").exists());

    let r = run_ok(&i, &dir.join("f1"), &[]);
    let o = &r["opening"];
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        keys(o),
        [
            "area",
            "convergence",
            "detached",
            "edges",
            "fill_fraction",
            "from_frame",
            "from_time",
            "mass",
            "mass_by_material",
            "nodes",
            "polygon_area",
            "wall_convergence"
        ]
    );
    assert_eq!((o["from_frame"].as_i64(), o["from_time"].as_f64()), (Some(0), Some(0.0)));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(o["area"].as_f64().unwrap(), hole_area), "{} m^2, by hand {hole_area}", o["area"]);
    assert!(close(o["polygon_area"].as_f64().unwrap(), 0.008 * 0.008));
    // Inside: the corner node, and the rim node moved 10 um in (more than the tolerance, 1e-9
    // of the hole's size); not the node on the rim's place. Their masses and areas by hand: a
    // share of each remaining cell around them.
    let kept: Vec<&dvib::Cell> = s.model.cells.iter().filter(|c| !removed.iter().any(|r| r.tag == c.tag)).collect();
    let share = |node: usize| -> f64 {
        let old = removal.node_of[node];
        kept.iter().filter(|c| c.nodes.contains(&old)).map(|c| cell_area(&s.model, c) / c.nodes.len() as f64).sum()
    };
    let (corner_area, wall_area) = (share(corner), share(wall));
    let (corner_mass, want) = (2400.0 * corner_area, 2400.0 * (corner_area + wall_area));
    assert_eq!(o["nodes"], 2);
    assert!(close(o["mass"].as_f64().unwrap(), want), "{} kg, by hand {want}", o["mass"]);
    assert!(close(o["mass_by_material"]["rock"].as_f64().unwrap(), want));
    assert_eq!(o["mass_by_material"]["flyer"].as_f64(), Some(0.0));
    assert!(close(o["fill_fraction"].as_f64().unwrap(), (corner_area + wall_area) / hole_area));
    // The freed corner node is loose: detached; the rim node is still in the host.
    assert_eq!(o["detached"]["nodes"], 1);
    assert!(close(o["detached"]["mass"].as_f64().unwrap(), corner_mass));
    // The rim node moved in is the furthest, by at most its displacement.
    for key in ["convergence", "wall_convergence"] {
        let c = &o[key];
        assert_eq!(c["node"].as_u64(), Some(m.node_tags[wall] as u64), "{key}");
        let v = c["value"].as_f64().unwrap();
        assert!(v > 0.0 && v <= 1e-5 * (1.0 + 1e-9), "{key}: {v}");
        assert_eq!(c["role"], "host");
    }
    assert_eq!(o["edges"].as_array().unwrap().len(), 4);

    // opening.png: before and after side by side, the outline on both, dots in the second.
    let (w, h, rgb) = decode(&dir.join("f1/opening.png"));
    let caption = 22 * 3 + 10;
    let (pw, ph) = (w / 2, h - caption);
    assert_eq!(pw.max(ph), fragment_report::OPENING_PANEL_PX, "{w} x {h}");
    let panel = |k: u32| -> Vec<u8> {
        rgb.chunks(3 * w as usize)
            .skip(caption as usize)
            .flat_map(|row| row[(3 * k * pw) as usize..(3 * (k + 1) * pw) as usize].to_vec())
            .collect()
    };
    let blue = [20, 60, 220];
    for k in 0..2 {
        assert!(panel(k).chunks(3).any(|p| p == blue), "the outline in panel {k}");
    }
    assert!(!panel(0).chunks(3).any(|p| p == [0, 0, 0]), "no dot before");
    assert!(panel(1).chunks(3).any(|p| p == [0, 0, 0]), "a dot on the node inside");

    // The summary line gives the mass inside.
    let o2 = dir.join("loud");
    std::fs::create_dir_all(&o2).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_fragment-report"))
        .args([&i.scenario, &i.model, &i.dynamic, &i.blocks])
        .arg("-o")
        .arg(o2.join("report.json"))
        .output()
        .unwrap();
    let first = String::from_utf8_lossy(&out.stdout).lines().next().unwrap_or_default().to_string();
    assert!(first.contains(&format!("opening: {:.4e} kg inside", want)), "{first}");
}
