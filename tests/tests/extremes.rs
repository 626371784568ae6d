//! The chain at the extremes of its inputs (issue 6, "What must hold"): every case builds a
//! variant of `tests/scenes/small-impact.json` (a 2 cm target of 6 blocks, a 1 x 0.4 cm
//! linear elastic flyer 2.5 mm above it at 100 m/s, 4 mm mesh) in code, runs the real stages
//! (voronoi-gen, dvib-mesh, classify-bonds, solve-dynamic, fragment-report) as subprocesses
//! under a hang guard, and asserts one of two outcomes, stated per case:
//!
//! - **runs**: every stage exits 0 and every number of every file written is finite
//!   (blocks.json, mesh.msh, model.msh, model.json, dynamic.msh, dynamic.json, report.json,
//!   fragments.csv, distribution.csv: MSH files parsed with the `msh` crate, node coordinates
//!   and all data; JSON walked, a `null` allowed only where the format documents one, since
//!   serde_json writes a non-finite number as `null`; the raw text of all of them searched for
//!   `NaN` / `inf`), plus a physical check where one exists;
//! - **stops clearly**: exit status 2 with one line on stderr naming the key (bad input), or 1
//!   for a run that went unstable (the watchdog's message naming the step and the likely
//!   cause, `dynamic.last-good.msh/json` present and finite, no `dynamic.msh`).
//!
//! Never a panic (`panicked` on stderr, exit 101, a signal) and never a hang: a stage that
//! runs for more than [`HANG`] is killed and the case fails.
//!
//! | case | expected outcome | why |
//! | --- | --- | --- |
//! | dt "auto" | runs, dt = 0.9 of `dt_stable` | the default |
//! | dt = 0.5, 0.9 x bound | runs; bonds break; energy error below 5 %, smaller at 0.5 (measured 1.9e-3 and 1.7e-2) | breakage makes the error first order in dt (docs/physics.md, section 6); a fixed 0.9 also stays above the bound that contact lowers (recorded) |
//! | dt = 1.1 x bound | refused, exit 2 naming `dynamic.dt` and the bound | a dt above the bound is bad input unless forced |
//! | dt = 1.1 x bound, `--allow-unstable` | runs, finite, energy error below 5 % (measured 9.7e-3) | the bound is a Gershgorin bound over the *largest* tangents (the inter bonds' 2e k, three a-priori contacts per surface node): 1.5 and 1.7 still finish (energy errors of 11 % and 126 %), 2 blows up |
//! | dt = 2 x bound, `--allow-unstable` | stops: exit 1, the watchdog names dt, last good state kept | beyond the true limit |
//! | inter E / intra E = 1e-3, 1, 1e3 | runs; `dt_stable` equals the bound recomputed from model.msh; at 1e3 it is smaller than at 1 by nearly sqrt(1e3) (measured 30.7) | the bound is max_i 2 (sum k_max + 3 k_p on surface nodes) / m_i, and at 1e3 the inter bonds' 2e k make all of it at the critical node |
//! | B - 1 = 1e-6, 1e-4, 1e-1 | runs; failed inter bonds fall with B - 1 (36, 36, 0 of 36) | dc = B - 1 scales the cohesion (failure at 10 dc), not the bound |
//! | beta = 1 + 1e-6, 1.002, null | runs; null breaks no intra bond, 1 + 1e-6 more than 1.002 (76, 42, 0 of 98) | beta - 1 is the breaking strain |
//! | flyer at 1 m/s | runs; nothing breaks; energy error below 2 % at the automatic step (9.5e-3) and second order in dt (3.4e-4 at a quarter of it) | sigma ~ rho c v / 2 = 6 MPa is far below the strength; what is left is Verlet's |
//! | flyer at 1000 m/s | runs; more than a tenth of the bonds break (110 of 134), finite | the compression branches and contact hold |
//! | two seeds 1e-12 m apart | runs; 4 blocks | CGAL's exact predicates split them; dvib-mesh does not see blocks |
//! | all seeds on one line | runs; 5 strips | a collinear Voronoi diagram is a set of parallel bisectors |
//! | one seed; count 1 | runs; one block, no inter bond | the whole body is one block |
//! | a 1 degree sliver triangle; a 1 degree spike | runs; the mesh has a 1 degree angle; `dt_stable` below the square's (2.8e-9 and 9.3e-9 s against 2.3e-7 s) | gmsh meshes the small angle; small cells only lower the bound |
//! | a 0.01 degree spike | runs; energy error below 1 % (1.6e-4) | a torn cell thinner than d_c leaves the piece it splits off deep inside d_c; the contact crate starts such pairs at their gap (without that, penalty energy from nothing, which the watchdog now stops naming contact) |
//! | a flyer that is a 0.01 degree sliver | runs; energy error below 1e-3 (8.5e-6) | a body thinner than d_c is not refused, and needs not be |
//! | a 1e-4 degree sliver | stops: exit 2 at the first stage naming `bodies[0].polygon` (an edge under 1e-6 m), nothing written | its 35 nm end is below OpenCASCADE's tolerance, so gmsh could not mesh it |

use chain_tests::*;
use serde_json::{Value, json};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// A stage that runs longer than this hangs (every case here takes well under a second per
/// stage).
const HANG: Duration = Duration::from_secs(60);

const BASE: &str = "tests/scenes/small-impact.json";

/// What a stage did.
#[derive(Debug)]
struct Ran {
    code: i32,
    stderr: String,
}

/// Run `stage` with `args` and `--quiet` in `dir` (stdout and stderr to files there), killing it
/// after [`HANG`]; fails the test on a hang, a panic, a signal or an exit status other than
/// 0, 1 or 2, and on a failure without a message.
fn stage(dir: &Path, name: &str, args: &[&Path]) -> Ran {
    let (out_path, err_path) = (dir.join(format!("{name}.stdout")), dir.join(format!("{name}.stderr")));
    let mut child = Command::new(bin(name))
        .args(args)
        .arg("--quiet")
        .stdin(Stdio::null())
        .stdout(File::create(&out_path).unwrap())
        .stderr(File::create(&err_path).unwrap())
        .spawn()
        .expect("start stage");
    let started = Instant::now();
    let status: ExitStatus = loop {
        if let Some(s) = child.try_wait().expect("wait for stage") {
            break s;
        }
        if started.elapsed() > HANG {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{name} hangs: killed after {} s ({})", HANG.as_secs(), dir.display());
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    assert!(!stderr.contains("panicked"), "{name} panicked ({}): {stderr}", dir.display());
    let code = status.code().unwrap_or_else(|| panic!("{name} killed by a signal ({status}): {stderr}"));
    assert_ne!(code, 101, "{name} exit 101 (a panic): {stderr}");
    assert!(matches!(code, 0..=2), "{name}: exit status {code}: {stderr}");
    if code != 0 {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{name} failed with {} lines on stderr, not one: {stderr}", lines.len());
        assert!(lines[0].starts_with(&format!("{name}: error: ")), "{name}: unclear message: {stderr}");
    }
    Ran { code, stderr }
}

// ---------------------------------------------------------------------------------------------
// Finiteness of every file written.

/// Every whitespace-separated token of `text` that parses as a number is finite, and the text
/// holds no `NaN` at all (Rust's parser takes `NaN`, `inf`, `-inf`, `infinity`).
fn tokens_finite(path: &Path, text: &str) {
    for (i, line) in text.lines().enumerate() {
        for tok in line.split(|c: char| c.is_whitespace() || c == ',') {
            if let Ok(v) = tok.parse::<f64>() {
                assert!(v.is_finite(), "{}:{}: non-finite number {tok:?}", path.display(), i + 1);
            }
        }
    }
    assert!(!text.contains("NaN"), "{}: NaN in the text", path.display());
}

/// An MSH file: parsed with the `msh` crate, every node coordinate and every data value finite;
/// and its raw text.
fn msh_finite(path: &Path) -> msh::Mesh {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    tokens_finite(path, &text);
    let m = msh::read(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    for n in &m.nodes {
        assert!(n.xyz.iter().all(|v| v.is_finite()), "{}: node {} at {:?}", path.display(), n.tag, n.xyz);
    }
    for b in m.node_data.iter().chain(&m.element_data) {
        assert!(b.time.is_finite(), "{}: data {} at time {}", path.display(), b.name, b.time);
        if let Some(i) = b.values.iter().position(|v| !v.is_finite()) {
            panic!("{}: data {} (t = {}) value {i} is {}", path.display(), b.name, b.time, b.values[i]);
        }
    }
    m
}

/// The keys where a `null` is documented (and so not a hidden non-finite number): dynamic.json's
/// `dt_stable` (no bound exists), `error` (none), `contact` (no contact) and
/// `lowest_bound_below_dt` (never below); report.json's `x50`, `xc` and `n` (no fit with one
/// fragment size).
const NULLABLE: &[&str] = &["dt_stable", "error", "contact", "lowest_bound_below_dt", "x50", "xc", "n"];

fn walk(path: &Path, key: &str, v: &Value) {
    match v {
        Value::Null => assert!(
            NULLABLE.iter().any(|k| key.ends_with(&format!(".{k}"))),
            "{}: null at {key} (serde_json writes a non-finite number as null)",
            path.display()
        ),
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{}: {key} = {n}", path.display()),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| walk(path, &format!("{key}[{i}]"), x)),
        Value::Object(o) => o.iter().for_each(|(k, x)| walk(path, &format!("{key}.{k}"), x)),
        Value::Bool(_) | Value::String(_) => {}
    }
}

/// A JSON file: parsed (serde_json refuses `NaN`), every number finite, a `null` only at a
/// [`NULLABLE`] key; the raw text outside string literals holds no `nan` / `inf`.
fn json_finite(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut bare = String::new();
    let (mut in_str, mut esc) = (false, false);
    for c in text.chars() {
        if in_str {
            match (esc, c) {
                (true, _) => esc = false,
                (false, '\\') => esc = true,
                (false, '"') => in_str = false,
                _ => {}
            }
        } else if c == '"' {
            in_str = true;
        } else {
            bare.push(c.to_ascii_lowercase());
        }
    }
    assert!(!bare.contains("nan") && !bare.contains("inf"), "{}: a bare NaN / inf", path.display());
    let v: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    walk(path, "", &v);
    v
}

/// A CSV file: every field that is a number is finite.
fn csv_finite(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    tokens_finite(path, &text);
}

// ---------------------------------------------------------------------------------------------
// Scenes and the chain.

/// The base scene with `edit` applied, written to `dir/scene.json`.
fn scene(dir: &Path, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(root().join(BASE)).unwrap()).unwrap();
    edit(&mut v);
    let path = dir.join("scene.json");
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}

/// What a chain run gave.
struct Chain {
    dir: PathBuf,
    /// The stage that stopped the chain and what it did; `None` when all five ran.
    stopped: Option<(&'static str, Ran)>,
    model: Option<Value>,
    dynamic: Option<Value>,
    report: Option<Value>,
}

impl Chain {
    /// Requires that every stage ran.
    fn ran(&self) -> &Self {
        if let Some((name, r)) = &self.stopped {
            panic!("{} expected to run, but {name} exited {}: {}", self.dir.display(), r.code, r.stderr);
        }
        self
    }
    fn dynamic(&self) -> &Value {
        self.dynamic.as_ref().expect("dynamic.json")
    }
    fn last(&self) -> &Value {
        self.dynamic()["history"].as_array().unwrap().last().unwrap()
    }
    fn broken_intra(&self) -> u64 {
        self.last()["broken_intra"].as_u64().unwrap()
    }
    fn failed_inter(&self) -> u64 {
        self.last()["failed_inter"].as_u64().unwrap()
    }
    fn num(&self, key: &str) -> f64 {
        self.dynamic()[key].as_f64().unwrap_or_else(|| panic!("dynamic.json {key}"))
    }
    fn bonds(&self, kind: &str) -> u64 {
        self.model.as_ref().expect("model.json")["bonds"][kind]
            .as_u64()
            .unwrap_or_else(|| panic!("model.json bonds.{kind}"))
    }
    /// One line of the measured numbers, shown with `--nocapture`.
    fn show(&self, case: &str) {
        match (&self.stopped, &self.dynamic) {
            (None, Some(_)) => eprintln!(
                "extremes: {case}: runs; dt {:.4e} (final {:.4e}) of bound {:.4e}, {} steps, broken intra {} / {}, failed inter {} / {}, energy error {:.3e}, fragments {}",
                self.num("dt"),
                self.num("dt_final"),
                self.num("dt_stable"),
                self.dynamic()["steps"],
                self.broken_intra(),
                self.bonds("intra"),
                self.failed_inter(),
                self.bonds("inter"),
                self.num("energy_balance_error"),
                self.report.as_ref().map_or(Value::Null, |r| r["fragments"]["count"].clone()),
            ),
            (Some((name, r)), _) => eprintln!("extremes: {case}: {name} exit {}: {}", r.code, r.stderr.trim()),
            _ => {}
        }
    }
}

/// Runs the five stages on `scenario` in `dir` (solve-dynamic with `extra` arguments), stopping
/// at the first that fails, and checks every file each stage wrote: finite numbers; for a
/// failed stage, its message and what it leaves behind.
fn chain(dir: &Path, scenario: &Path, extra: &[&str]) -> Chain {
    let o = Path::new("-o");
    let (blocks, mesh, model, dynamic, report) = (
        dir.join("blocks.json"),
        dir.join("mesh.msh"),
        dir.join("model.msh"),
        dir.join("dynamic.msh"),
        dir.join("report.json"),
    );
    let mut c = Chain { dir: dir.to_path_buf(), stopped: None, model: None, dynamic: None, report: None };
    let input_error = |name: &'static str, r: Ran, out: &Path| {
        assert!(!out.exists(), "{name} failed but wrote {}", out.display());
        Some((name, r))
    };

    let r = stage(dir, "voronoi-gen", &[scenario, o, &blocks]);
    if r.code != 0 {
        c.stopped = input_error("voronoi-gen", r, &blocks);
        return c;
    }
    json_finite(&blocks);
    let r = stage(dir, "dvib-mesh", &[scenario, o, &mesh]);
    if r.code != 0 {
        c.stopped = input_error("dvib-mesh", r, &mesh);
        return c;
    }
    msh_finite(&mesh);
    let r = stage(dir, "classify-bonds", &[scenario, &mesh, &blocks, o, &model]);
    if r.code != 0 {
        c.stopped = input_error("classify-bonds", r, &model);
        return c;
    }
    msh_finite(&model);
    c.model = Some(json_finite(&model.with_extension("json")));

    let mut args: Vec<&Path> = vec![scenario, &model, o, &dynamic, Path::new("--threads"), Path::new("1")];
    args.extend(extra.iter().map(Path::new));
    let r = stage(dir, "solve-dynamic", &args);
    let (kept_msh, kept_json) = (dir.join("dynamic.last-good.msh"), dir.join("dynamic.last-good.json"));
    match r.code {
        0 => {
            assert!(!kept_msh.exists() && !kept_json.exists(), "a run that finished left last-good files");
            msh_finite(&dynamic);
            c.dynamic = Some(json_finite(&dynamic.with_extension("json")));
        }
        1 => {
            // The watchdog: a message that says why, the last good state kept aside (finite),
            // and no dynamic.msh for make to take as done.
            assert!(
                r.stderr.contains("unstable at step")
                    && r.stderr.contains("likely cause")
                    && r.stderr.contains("last-good.msh"),
                "solve-dynamic exit 1 without the watchdog's message: {}",
                r.stderr
            );
            assert!(
                !dynamic.exists() && !dynamic.with_extension("json").exists(),
                "an unstable run wrote dynamic.msh/json"
            );
            let m = msh_finite(&kept_msh);
            assert!(m.node_data.iter().any(|b| b.name == "displacement"), "last-good.msh holds no frame");
            let j = json_finite(&kept_json);
            assert!(j["error"].as_str().is_some_and(|e| e.contains("unstable")), "last-good.json names the error");
            c.dynamic = Some(j);
            c.stopped = Some(("solve-dynamic", r));
            return c;
        }
        _ => {
            assert!(!dynamic.exists(), "solve-dynamic refused its input but wrote dynamic.msh");
            c.stopped = Some(("solve-dynamic", r));
            return c;
        }
    }

    let r = stage(dir, "fragment-report", &[scenario, &model, &dynamic, &blocks, o, &report]);
    if r.code != 0 {
        c.stopped = input_error("fragment-report", r, &report);
        return c;
    }
    c.report = Some(json_finite(&report));
    csv_finite(&dir.join("fragments.csv"));
    csv_finite(&dir.join("distribution.csv"));
    for png in ["fragments.png", "distribution.png"] {
        assert!(std::fs::metadata(dir.join(png)).is_ok_and(|m| m.len() > 0), "{png} missing");
    }
    c
}

/// A scene variant run through the chain in its own scratch directory.
fn case(name: &str, edit: impl FnOnce(&mut Value), extra: &[&str]) -> Chain {
    let dir = scratch(&format!("extremes-{name}"));
    let s = scene(&dir, edit);
    let c = chain(&dir, &s, extra);
    c.show(name);
    c
}

/// A clear input error: exit 2 from `stage`, its one line naming `key`.
fn assert_refused(c: &Chain, stage: &str, key: &str) {
    let (name, r) =
        c.stopped.as_ref().unwrap_or_else(|| panic!("{}: expected {stage} to refuse the input", c.dir.display()));
    assert_eq!((*name, r.code), (stage, 2), "{}", r.stderr);
    assert!(r.stderr.contains(key), "{stage}'s message does not name {key}: {}", r.stderr);
}

// ---------------------------------------------------------------------------------------------
// The cases.

#[test]
fn dt_at_half_nine_tenths_and_eleven_tenths_of_the_bound() {
    let auto = case("dt-auto", |_| {}, &[]);
    auto.ran();
    let bound = auto.num("dt_stable");
    assert!((auto.num("dt") / bound - 0.9).abs() < 1e-12, "auto takes 0.9 of the bound");
    let fixed = |name: &str, f: f64, extra: &[&str]| case(name, |v| v["dynamic"]["dt"] = json!(f * bound), extra);

    let half = fixed("dt-0.5", 0.5, &[]);
    half.ran();
    let nine = fixed("dt-0.9", 0.9, &[]);
    nine.ran();
    for c in [&half, &nine] {
        assert!(c.broken_intra() + c.failed_inter() > 0, "bonds break at 100 m/s");
        assert!(c.num("energy_balance_error") < 0.05, "energy error {}", c.num("energy_balance_error"));
        assert_eq!(c.num("dt_final"), c.num("dt"), "a fixed dt stays fixed");
    }
    // Breakage makes the error first order in dt. A fixed dt also keeps its value when contact
    // lowers the bound (the automatic one follows it down to 0.72 of the initial bound here):
    // 0.9 of the initial bound then runs above the contact bound, which the summary records,
    // and its error (1.7e-2) is ten times the automatic step's (1.7e-3); 0.5 stays below it.
    assert!(half.num("energy_balance_error") < nine.num("energy_balance_error"), "the error is first order in dt");
    let below = |c: &Chain| c.dynamic()["contact"]["rebuilds_with_bound_below_dt"].as_u64().unwrap();
    assert_eq!(below(&half), 0, "0.5 of the bound stays below the contact bound");
    assert!(below(&nine) > 0, "0.9 of the bound runs above the contact bound, recorded");

    // Above the bound: bad input, naming the key and the bound, and nothing written.
    let over = fixed("dt-1.1", 1.1, &[]);
    assert_refused(&over, "solve-dynamic", "dynamic.dt");
    assert!(over.stopped.as_ref().unwrap().1.stderr.contains("stable bound"));

    // Forced: runs or is stopped? It runs. The bound is a Gershgorin bound (max over nodes of
    // the row sums) over the largest tangent every bond can reach (2e k for a capped inter
    // bond, which only a bond compressed past -dc has) plus three a-priori contacts per
    // surface node, so the true omega_max of this model lies well below it: 1.1 of the bound
    // integrates stably, the watchdog does not fire, and the energy error is of the order of
    // 0.9's (9.7e-3; breakage makes it irregular in dt). Measured further: 1.5 and 1.7 still
    // finish, with energy errors of 11 % and 126 % that dynamic.json reports (below the
    // watchdog's runaway factor of 10), and 2.0 blows up within 43 steps.
    let forced = fixed("dt-1.1-forced", 1.1, &["--allow-unstable"]);
    forced.ran();
    assert!(forced.num("energy_balance_error") < 0.05, "energy error {}", forced.num("energy_balance_error"));

    // Where the watchdog does fire: twice the bound, forced. Exit 1, the message names dt,
    // the last good state kept.
    let twice = fixed("dt-2-forced", 2.0, &["--allow-unstable"]);
    let (name, r) = twice.stopped.as_ref().expect("the watchdog stops dt = 2 x the bound");
    assert_eq!((*name, r.code), ("solve-dynamic", 1), "{}", r.stderr);
    assert!(r.stderr.contains("above the stable bound"), "the cause names dt: {}", r.stderr);
}

/// The stable bound of docs/physics.md, section 4 as crates/solve computes it, recomputed from
/// model.msh: omega_max^2 <= max_i 2 (sum_b k_max_b + extra_i) / m_i with k_max = k (intra)
/// or k e^m (1 + m) (inter, cap m), extra_i = 3 k_p on the surface nodes of each piece (the
/// a-priori contacts; k_p = stiffness_factor x the median bond stiffness), dt = 2 / omega_max.
/// Returns the bound and, at the node that sets it, the share of the inter bonds in the sum.
fn bound_from_model(model: &Path, cap: f64, stiffness_factor: f64) -> (f64, f64) {
    let m = chain_files::from_msh(&mesh(model), 1.0).unwrap();
    let n = m.nodes.len();
    let (mut intra, mut inter) = (vec![0.0; n], vec![0.0; n]);
    for b in &m.bonds {
        let (sum, t) = match b.kind {
            dvib::BondKind::Intra => (&mut intra, b.stiffness),
            dvib::BondKind::Inter => (&mut inter, b.stiffness * cap.exp() * (1.0 + cap)),
        };
        sum[b.nodes[0]] += t;
        sum[b.nodes[1]] += t;
    }
    let mut ks: Vec<f64> = m.bonds.iter().map(|b| b.stiffness).collect();
    ks.sort_by(f64::total_cmp);
    let h = ks.len() / 2;
    let kp = stiffness_factor * if ks.len() % 2 == 1 { ks[h] } else { 0.5 * (ks[h - 1] + ks[h]) };
    // Surface nodes: those of the cell edges that only one cell has (the bodies are the pieces
    // at the start: blocks are joined by intact inter bonds).
    let mut edges = std::collections::HashMap::new();
    for c in &m.cells {
        for i in 0..c.nodes.len() {
            let (a, b) = (c.nodes[i], c.nodes[(i + 1) % c.nodes.len()]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut extra = vec![0.0; n];
    for ((a, b), count) in edges {
        if count == 1 {
            extra[a] = 3.0 * kp;
            extra[b] = 3.0 * kp;
        }
    }
    let (mut w2, mut share) = (0.0, 0.0);
    for i in 0..n {
        let k = intra[i] + inter[i] + extra[i];
        let w = 2.0 * k / m.mass[i];
        if w > w2 {
            (w2, share) = (w, inter[i] / k);
        }
    }
    (2.0 / f64::sqrt(w2), share)
}

#[test]
fn inter_to_intra_stiffness_ratio_from_1e_3_to_1e3() {
    let mut runs = Vec::new();
    for ratio in [1e-3, 1.0, 1e3] {
        let c =
            case(&format!("stiffness-{ratio:e}"), |v| v["materials"]["rock"]["inter"]["E"] = json!(ratio * 6e10), &[]);
        c.ran();
        // The bound solve-dynamic reports is the one recomputed here (docs/physics.md, section 4).
        let (bound, share) = bound_from_model(&c.dir.join("model.msh"), 1.0, 1.0);
        let reported = c.num("dt_stable");
        assert!((reported / bound - 1.0).abs() < 1e-9, "ratio {ratio}: dt_stable {reported} vs recomputed {bound}");
        eprintln!(
            "extremes: stiffness ratio {ratio:e}: bound {bound:.4e} s, inter bonds' share at the critical node {share:.3}"
        );
        runs.push((ratio, c, share));
    }
    let dt = |i: usize| runs[i].1.num("dt_stable");
    // 1e3: the inter bonds' 2e k dominate the critical node (share near 1), so the bound falls
    // by nearly sqrt(1e3) from ratio 1, where intra bonds and the contact term still count.
    assert!(runs[2].2 > 0.99, "inter bonds dominate at 1e3: share {}", runs[2].2);
    let fall = dt(1) / dt(2);
    assert!(
        fall > 0.5 * 1e3f64.sqrt() && fall < 1e3f64.sqrt(),
        "bound at 1 / bound at 1e3 = {fall}, sqrt(1e3) = {}",
        1e3f64.sqrt()
    );
    // 1e-3: the soft inter bonds no longer count; the bound rises (the intra bonds set it).
    assert!(dt(0) > dt(1), "softer inter bonds raise the bound: {} vs {}", dt(0), dt(1));
    assert!(runs[0].2 < 0.01, "inter share at 1e-3: {}", runs[0].2);
}

#[test]
fn b_minus_one_from_1e_6_to_1e_1() {
    let mut failed = Vec::new();
    for dc in [1e-6, 1e-4, 1e-1] {
        let c = case(&format!("B-1-{dc:e}"), |v| v["materials"]["rock"]["inter"]["B"] = json!(1.0 + dc), &[]);
        c.ran();
        failed.push((c.failed_inter(), c.bonds("inter")));
    }
    // dc scales the cohesion (the peak force k l0 dc / e, failure at 10 dc): the weaker the
    // inter bonds, the more of them fail.
    assert!(failed[0].0 >= failed[1].0 && failed[1].0 >= failed[2].0, "failed inter bonds {failed:?}");
    assert!(failed[0].0 > failed[2].0, "failed inter bonds {failed:?}");
}

#[test]
fn beta_from_1_plus_1e_6_to_null() {
    let mut broken = Vec::new();
    for (name, beta) in [("1+1e-6", json!(1.0 + 1e-6)), ("1.002", json!(1.002)), ("null", Value::Null)] {
        let c = case(&format!("beta-{name}"), |v| v["materials"]["rock"]["intra"]["beta"] = beta, &[]);
        c.ran();
        broken.push(c.broken_intra());
    }
    assert_eq!(broken[2], 0, "beta null breaks no intra bond");
    assert!(broken[0] > broken[1], "beta - 1 is the breaking strain: broken {broken:?}");
}

#[test]
fn a_flyer_at_1_m_s() {
    // 2.5 mm at 1 m/s: the flyer enters the contact distance (about 2 mm) after 0.5 ms, is
    // stopped within a micrometre of it and bounces; 2.8 ms see it and the vibration after.
    let slow = |v: &mut Value| {
        v["bodies"][1]["initial_velocity"] = json!([0.0, -1.0]);
        v["dynamic"]["duration"] = json!(2.8e-3);
        v["dynamic"]["output_interval"] = json!(4e-4);
    };
    let c = case("flyer-1", slow, &[]);
    c.ran();
    let contact = &c.dynamic()["contact"];
    assert!(contact["deepest_penetration"].as_f64().unwrap() > 0.0, "the flyer reached the target: {contact}");
    // sigma ~ rho c v / 2 ~ 6 MPa: a strain of 1e-4, far below beta - 1 = 2e-3.
    assert_eq!(c.broken_intra(), 0, "no intra bond breaks at 1 m/s");
    assert_eq!(c.failed_inter(), 0, "no inter bond fails at 1 m/s");
    // Nothing breaks, so what is left is velocity Verlet's: the energy measured at the frames
    // oscillates about the conserved one by O((omega dt)^2) of the vibration energy the bounce
    // leaves in this 56-node model (half the impact energy, in a few modes near the stable
    // limit). About 1 % at the automatic step (0.9 of the bound lowered by contact), and
    // second order in dt: a quarter of that step gives 30 times less (9.5e-3 and 3.4e-4).
    let auto = c.num("energy_balance_error");
    assert!(auto < 2e-2, "energy error {auto} at the automatic step");
    let quarter = case(
        "flyer-1-quarter-dt",
        |v| {
            slow(v);
            v["dynamic"]["dt"] = json!(0.25 * c.num("dt"));
        },
        &[],
    );
    quarter.ran();
    let q = quarter.num("energy_balance_error");
    assert!(q < auto / 4.0, "energy error {q} at a quarter of the step, {auto} at the step: not second order");
}

#[test]
fn a_flyer_at_1000_m_s() {
    // 2.5 mm at 1000 m/s: 2.5 us to the target; 12.5 us more drive it 12 mm in.
    let c = case(
        "flyer-1000",
        |v| {
            v["bodies"][1]["initial_velocity"] = json!([0.0, -1000.0]);
            v["dynamic"]["duration"] = json!(1.5e-5);
            v["dynamic"]["output_interval"] = json!(5e-6);
        },
        &[],
    );
    c.ran();
    let (bi, fi) = (c.broken_intra(), c.failed_inter());
    assert!(
        bi + fi > (c.bonds("intra") + c.bonds("inter")) / 10,
        "many bonds break at 1000 m/s: {bi} intra, {fi} inter"
    );
}

/// Explicit seeds for the target.
fn seeds(v: &mut Value, seeds: Value) {
    v["bodies"][0]["blocks"] = json!({ "seeds": seeds });
}

#[test]
fn nearly_coincident_seeds() {
    let c = case(
        "seeds-coincident",
        |v| seeds(v, json!([[0.01, 0.01], [0.01 + 1e-12, 0.01], [0.005, 0.015], [0.015, 0.005]])),
        &[],
    );
    c.ran();
    assert_eq!(c.model.as_ref().unwrap()["blocks"], 4);
}

#[test]
fn collinear_seeds() {
    let c = case(
        "seeds-collinear",
        |v| seeds(v, json!([[0.002, 0.01], [0.006, 0.01], [0.01, 0.01], [0.014, 0.01], [0.018, 0.01]])),
        &[],
    );
    c.ran();
    assert_eq!(c.model.as_ref().unwrap()["blocks"], 5);
}

#[test]
fn one_block() {
    for (name, blocks) in
        [("seeds-one", json!({ "seeds": [[0.01, 0.01]] })), ("count-one", json!({ "count": 1, "seed": 7 }))]
    {
        let c = case(name, |v| v["bodies"][0]["blocks"] = blocks, &[]);
        c.ran();
        assert_eq!(c.model.as_ref().unwrap()["blocks"], 1, "{name}");
        assert_eq!(c.bonds("inter"), 0, "{name}: one block has no inter bond");
        assert_eq!(c.failed_inter(), 0, "{name}");
    }
}

/// The smallest angle (degrees) of the triangles of a mesh.
fn smallest_angle(path: &Path) -> f64 {
    let m = mesh(path);
    let index = m.node_index();
    let mut smallest = 180.0f64;
    for e in m.elements.iter().filter(|e| e.element_type == msh::TRI3) {
        let p: Vec<[f64; 3]> = e.nodes.iter().map(|&t| m.nodes[index.get(t).unwrap()].xyz).collect();
        for i in 0..3 {
            let (a, b, c) = (p[i], p[(i + 1) % 3], p[(i + 2) % 3]);
            let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
            let cos = (u[0] * w[0] + u[1] * w[1]) / (u[0].hypot(u[1]) * w[0].hypot(w[1]));
            smallest = smallest.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    smallest
}

#[test]
fn a_mesh_with_very_small_angles() {
    let square = case("angles-square", |_| {}, &[]);
    square.ran();
    // A 1 degree sliver triangle as the target (1 mm mesh so that it can hold 3 blocks), the
    // flyer lowered to 1.2 mm above its thick end.
    let tan1 = 1f64.to_radians().tan();
    let sliver = case(
        "angles-sliver",
        |v| {
            v["bodies"][0]["polygon"] = json!([[0.0, 0.0], [0.02, 0.0], [0.02, 0.02 * tan1]]);
            v["bodies"][0]["mesh_size"] = json!(0.001);
            v["bodies"][0]["blocks"] = json!({ "count": 3, "seed": 7 });
            v["bodies"][1]["polygon"] = json!([[0.012, 0.0015], [0.018, 0.0015], [0.018, 0.0055], [0.012, 0.0055]]);
            v["dynamic"]["duration"] = json!(3e-5);
        },
        &[],
    );
    // A 1 degree spike on the square's right side.
    let w = 0.01 * 2.0 * 0.5f64.to_radians().tan();
    let spike = case(
        "angles-spike",
        |v| {
            v["bodies"][0]["polygon"] = json!([
                [0.0, 0.0],
                [0.02, 0.0],
                [0.02, 0.01 - w / 2.0],
                [0.03, 0.01],
                [0.02, 0.01 + w / 2.0],
                [0.02, 0.02],
                [0.0, 0.02]
            ]);
        },
        &[],
    );
    for (name, c) in [("sliver", &sliver), ("spike", &spike)] {
        c.ran();
        let a = smallest_angle(&c.dir.join("mesh.msh"));
        eprintln!("extremes: {name}: smallest mesh angle {a:.3} degrees");
        assert!(a < 1.5, "{name}: the mesh has a very small angle: {a} degrees");
        assert!(c.num("dt_stable") < square.num("dt_stable"), "{name}: small cells lower the bound");
    }

    // A 0.01 degree spike (1.7 um wide at its root, 1 cm long): its cells are far thinner than
    // the contact distance (1.4 mm), so when the impact tears one, the piece that splits off
    // starts deep inside d_c of the other. The contact crate starts such pairs at their gap
    // (the split clamp, crates/contact/tests/split.rs), so the run goes on, finite, with a
    // small energy error (1.6e-4). Before that clamp, 9e4 J of penalty energy (200 times the
    // impact's) appeared from nothing at the tear; the watchdog now counts contact energy and
    // names it as the cause (crates/solve/tests/watchdog.rs pins that message).
    let w = 0.01 * 2.0 * 0.005f64.to_radians().tan();
    let hair = case(
        "angles-spike-0.01",
        |v| {
            v["bodies"][0]["polygon"] = json!([
                [0.0, 0.0],
                [0.02, 0.0],
                [0.02, 0.01 - w / 2.0],
                [0.03, 0.01],
                [0.02, 0.01 + w / 2.0],
                [0.02, 0.02],
                [0.0, 0.02]
            ]);
        },
        &[],
    );
    hair.ran();
    assert!(hair.broken_intra() > 0, "the impact tears cells");
    assert!(
        hair.num("energy_balance_error") < 1e-2,
        "no penalty energy from nothing: error {}",
        hair.num("energy_balance_error")
    );

    // A flyer that is a 0.01 degree sliver (1 cm long, 1.7 um at its thick end), far thinner
    // than the contact distance, lying flat over the target at 100 m/s: it runs, and keeps
    // its energy (measured 8.5e-6).
    let t = 0.01f64.to_radians().tan();
    let flat = case(
        "angles-sliver-0.01-flyer",
        |v| {
            v["bodies"][1]["polygon"] = json!([[0.005, 0.0225], [0.015, 0.0225], [0.005, 0.0225 + 0.01 * t]]);
            v["dynamic"]["duration"] = json!(1e-4);
        },
        &[],
    );
    flat.ran();
    assert!(flat.num("energy_balance_error") < 1e-3, "energy error {}", flat.num("energy_balance_error"));

    // A 1e-4 degree sliver: its thick end (35 nm) is shorter than OpenCASCADE's tolerance
    // (1e-7 m), so gmsh could not make the outline ("Could not create line"). The scenario
    // refuses edges shorter than 1e-6 m: the first stage stops, exit 2, naming the polygon.
    let t = 1e-4f64.to_radians().tan();
    let needle = case(
        "angles-sliver-1e-4",
        |v| {
            v["bodies"][0]["polygon"] = json!([[0.0, 0.0], [0.02, 0.0], [0.02, 0.02 * t]]);
            v["bodies"][0]["mesh_size"] = json!(0.001);
            v["bodies"][0]["blocks"] = json!({ "count": 1, "seed": 7 });
            v["bodies"][1]["polygon"] = json!([[0.012, 0.0015], [0.018, 0.0015], [0.018, 0.0055], [0.012, 0.0055]]);
        },
        &[],
    );
    let (name, r) = needle.stopped.as_ref().expect("the 1e-4 degree sliver is refused");
    assert_eq!((*name, r.code), ("voronoi-gen", 2), "{}", r.stderr);
    assert!(r.stderr.contains("bodies[0].polygon") && r.stderr.contains("edge 1"), "{}", r.stderr);
}
