//! Property-based fuzzing (proptest) of the two readers every stage trusts with user files
//! (issue 6): the scenario reader, `scenario::parse` (deserialize and validate, as
//! `stage::read_scenario` calls it), and the MSH reader, `msh::read`, followed by
//! `Mesh::validate` and `chain_files::from_msh` (as `plot-model` and `solve-dynamic` read a
//! model.msh). Every input must give `Ok` or `Err`; a panic fails the test. Two more checks ride
//! along: `parse` agrees with `validate`, and whatever `msh::read` accepts, `msh::write` writes
//! (or refuses) without a panic and canonically: write, read, write gives the same bytes.
//!
//! Cases per run, from fixed RNG seeds so that a run is reproducible (`PROPTEST_RNG_SEED` and
//! `PROPTEST_CASES` override the seed and the count of every test here):
//!
//! | reader   | structured | mutated seed files | total   |
//! |----------|-----------:|-------------------:|--------:|
//! | scenario |     50 000 |            100 000 | 150 000 |
//! | MSH      |     50 000 |            100 000 | 150 000 |
//!
//! A structured case costs about 10 times a mutated one (proptest builds a value tree for
//! every key), so the split keeps the file at about 20 s of CPU in release (one core). What
//! the strategies cover:
//!
//! - **Structured scenarios** ([`scenario_doc`]): documents built from the schema of
//!   `crates/scenario`: materials with and without `inter`, 1 to 3 bodies (squares, jittered
//!   star shapes, clockwise, bow-tie, repeated-vertex and random outlines, at sizes from 5e-324
//!   to 1e300 and origins up to 1e308), blocks by `count`/`seed` or `seeds` (or both, or
//!   neither), zones, initial velocities, boundaries, contact, static, excavation, dynamic
//!   (`"auto"` or a number), gravity. Numbers are mostly plausible and sometimes extreme (0, -0,
//!   negatives, 1e308, 1e309, subnormals, 2^64, non-JSON `NaN` and `.5`); at a per-document
//!   fault rate of 0, 1, 5 or 30 % keys are missing, repeated, unknown or of the wrong type
//!   (including 200-deep nesting).
//! - **Structured MSH 4.1 texts** ([`msh_doc`]): small meshes with `$MeshFormat`,
//!   `$PhysicalNames`, `$Entities`, `$Nodes` (one or two blocks), `$Elements` (triangles,
//!   quadrangles, bonds as lines, unknown types), the eight model fields `from_msh` reads as
//!   `$NodeData`/`$ElementData`, random data blocks and unknown sections. At a per-document
//!   fault rate of 0, 1, 5 or 25 % counts disagree with the data (off by up to 2, or 0, -1,
//!   2^64 - 1, 2^64, ...), tags are 0, repeated or huge, values are NaN, inf, 1e15 or not
//!   numbers, elements have the wrong node count or name missing nodes, fields miss or repeat
//!   entries, sections are dropped, repeated or shuffled, lines end in CRLF.
//! - **Mutations** ([`mutation`]): 1 to 5 byte- and line-level edits (bit flips, deletions,
//!   insertions of format tokens and extreme numbers, truncation, duplicated slices, digit and
//!   number replacement, deleted, repeated and swapped lines) of the seed files: every
//!   `pipelines/impact/*.json` and `pipelines/tunnel/*.json` for the scenario reader,
//!   `data/golden/small/mesh.msh` and `model.msh` for the MSH reader. They are a superset of
//!   what the earlier hand-written `fuzz.rs` did on the same files, which is therefore gone.
//!
//! When a case panics, proptest shrinks it, stores its seed in
//! `tests/fuzz-corpus/proptest-regressions/<test>.txt` (replayed first on every later run) and
//! the test saves the smallest panicking input to `$CARGO_TARGET_TMPDIR/fuzz-failures/<test>.txt`
//! (`target/tmp/` by default). Once the cause is fixed, that input goes to
//! `tests/fuzz-corpus/<reader>/`, which [`the_corpus_gives_clean_errors`] reads.

use chain_tests::root;
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::{Index, select};
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestCaseError, TestRunner};
use std::fmt::Debug;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

const SCENARIO_STRUCTURED: u32 = 50_000;
const SCENARIO_MUTATED: u32 = 100_000;
const MSH_STRUCTURED: u32 = 50_000;
const MSH_MUTATED: u32 = 100_000;

macro_rules! regressions {
    ($name:literal) => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz-corpus/proptest-regressions/", $name, ".txt")
    };
}

fn config(cases: u32, seed: u64, persistence: &'static str) -> Config {
    // `Config::default()` reads the PROPTEST_* environment variables.
    let mut c = Config::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = RngSeed::Fixed(seed);
    }
    c.failure_persistence = Some(Box::new(FileFailurePersistence::Direct(persistence)));
    c.max_shrink_iters = 4096;
    c.max_shrink_time = 60_000;
    c
}

/// `Some` with probability `p` (which may be 0 or 1, unlike `prop::option::weighted`).
fn maybe<S>(p: f64, s: S) -> BoxedStrategy<Option<S::Value>>
where
    S: Strategy + 'static,
    S::Value: Clone + Debug,
{
    if p <= 0.0 {
        Just(None).boxed()
    } else if p >= 1.0 {
        s.prop_map(Some).boxed()
    } else {
        prop::option::weighted(p, s).boxed()
    }
}

/// Runs `check` on every generated input; a proptest failure (a panic) fails the test.
fn fuzz<S: Strategy>(name: &str, config: Config, strategy: S, check: impl Fn(S::Value) -> Result<(), TestCaseError>)
where
    S::Value: Debug,
{
    let mut runner = TestRunner::new(config);
    if let Err(e) = runner.run(&strategy, check) {
        panic!("{name}: {e}");
    }
}

/// Runs `f`; a panic becomes a test-case failure, after saving `input` for the corpus.
fn no_panic<T>(test: &str, input: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    match panic::catch_unwind(AssertUnwindSafe(f)) {
        Ok(v) => Ok(v),
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".into());
            let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
            let path = dir.join(format!("{test}.txt"));
            let saved = std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(&path, input));
            Err(TestCaseError::fail(format!("panicked: {message}; input saved to {} ({saved:?})", path.display())))
        }
    }
}

/// How far inputs got, printed at the end (with `--nocapture`) to show the strategies reach
/// past the first checks.
struct Stats {
    name: &'static str,
    labels: &'static [&'static str],
    counts: [AtomicUsize; 4],
}

impl Stats {
    const fn new(name: &'static str, labels: &'static [&'static str]) -> Self {
        Stats { name, labels, counts: [const { AtomicUsize::new(0) }; 4] }
    }
    fn add(&self, outcome: usize) {
        self.counts[outcome].fetch_add(1, Ordering::Relaxed);
    }
    fn print(&self) {
        let counts: Vec<usize> = self.counts.iter().map(|c| c.load(Ordering::Relaxed)).collect();
        let total: usize = counts.iter().sum();
        let parts: Vec<String> = self
            .labels
            .iter()
            .zip(&counts)
            .map(|(l, c)| format!("{l} {c} ({:.1} %)", 100.0 * *c as f64 / total.max(1) as f64))
            .collect();
        eprintln!("{}: {total} inputs: {}", self.name, parts.join(", "));
    }
}

const SCENARIO_LABELS: &[&str] = &["refused by the JSON/schema", "refused by validation", "accepted"];
const MSH_LABELS: &[&str] = &["refused by msh::read", "read, refused by from_msh", "read, from_msh accepted"];

/// The scenario reader as a stage calls it. Returns 0 (refused when deserializing), 1
/// (refused by validation) or 2 (accepted).
fn check_scenario(test: &str, text: &str) -> Result<usize, TestCaseError> {
    no_panic(test, text, || match scenario::parse(text) {
        Ok(s) => {
            assert_eq!(scenario::validate(&s), Ok(()), "parse accepted what validate refuses");
            2
        }
        Err(e) => {
            assert!(!e.to_string().is_empty(), "an empty error message");
            // For the statistics only: did the document deserialize?
            match serde_json::from_str::<scenario::Scenario>(text) {
                Ok(s) => {
                    assert!(scenario::validate(&s).is_err(), "parse refused what validate accepts: {e}");
                    1
                }
                Err(_) => 0,
            }
        }
    })
}

/// The MSH reader as the stages call it (model-io on top, with and without `validate`).
/// Returns 0 (refused by `msh::read`), 1 (refused by `from_msh`) or 2 (accepted).
fn check_msh(test: &str, text: &str) -> Result<usize, TestCaseError> {
    no_panic(test, text, || match msh::read(text) {
        Err(e) => {
            assert!(!e.to_string().is_empty());
            0
        }
        Ok(mesh) => {
            let _ = mesh.validate();
            // What the reader accepts, the writer writes (or refuses) without a panic, and
            // writing is canonical: write, read, write gives the same bytes.
            let mut bytes = Vec::new();
            if msh::write(&mesh, &mut bytes).is_ok() {
                let text = String::from_utf8(bytes).expect("msh::write writes UTF-8");
                let back = msh::read(&text).unwrap_or_else(|e| panic!("what msh::write wrote does not read back: {e}"));
                let mut again = Vec::new();
                msh::write(&back, &mut again).expect("what was written once writes again");
                assert!(again == text.as_bytes(), "write, read, write differs from write");
            }
            match chain_files::from_msh(&mesh, 1.0) {
                Ok(model) => {
                    assert!(!model.cells.is_empty());
                    2
                }
                Err(e) => {
                    assert!(!e.to_string().is_empty());
                    1
                }
            }
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Structured scenario documents.

/// A JSON value with raw number tokens (so that 1e309, 2^64 and NaN can be written) and
/// objects as lists (so that keys can repeat).
#[derive(Clone, Debug)]
enum J {
    Raw(String),
    Str(String),
    Arr(Vec<J>),
    Obj(Vec<(String, J)>),
}

impl J {
    fn render(&self, out: &mut String) {
        match self {
            J::Raw(s) => out.push_str(s),
            J::Str(s) => out.push_str(&serde_json::to_string(s).expect("a string serializes")),
            J::Arr(v) => {
                out.push('[');
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    x.render(out);
                }
                out.push(']');
            }
            J::Obj(v) => {
                out.push('{');
                for (i, (k, x)) in v.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push_str(&serde_json::to_string(k).expect("a key serializes"));
                    out.push(':');
                    x.render(out);
                }
                out.push('}');
            }
        }
    }
}

fn raw(s: &str) -> J {
    J::Raw(s.to_owned())
}

fn fnum(v: f64) -> J {
    J::Raw(if v.is_finite() {
        format!("{v:?}")
    } else if v.is_nan() {
        "NaN".into()
    } else if v > 0.0 {
        "1e999".into()
    } else {
        "-1e999".into()
    })
}

fn poly(points: impl IntoIterator<Item = [f64; 2]>) -> J {
    J::Arr(points.into_iter().map(|p| J::Arr(vec![fnum(p[0]), fnum(p[1])])).collect())
}

/// Extreme and malformed JSON numbers.
const JSON_X: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1",
    "-1",
    "2",
    "0.5",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "5e-324",
    "-5e-324",
    "1e-310",
    "2.2250738585072014e-308",
    "1e309",
    "-1e309",
    "1e-400",
    "18446744073709551615",
    "18446744073709551616",
    "-9223372036854775809",
    "4294967295",
    "4294967296",
    "1.0000000000000002",
    "0.9999999999999999",
    "1e15",
    "1e-15",
    "123456789012345678901234567890",
    "1E2",
    "1e+2",
    "NaN",
    "Infinity",
    "-",
    "01",
    ".5",
    "1.",
    "+1",
    "0x10",
];

/// Values of the wrong type.
fn junk() -> BoxedStrategy<J> {
    prop_oneof![
        Just(raw("null")),
        Just(raw("true")),
        Just(J::Str(String::new())),
        Just(J::Str("auto".into())),
        "[a-z]{1,6}".prop_map(J::Str),
        select(JSON_X).prop_map(raw),
        Just(J::Arr(vec![])),
        Just(J::Obj(vec![])),
        Just(J::Arr(vec![raw("1"), raw("2"), raw("3")])),
        Just(J::Raw(format!("{}{}", "[".repeat(200), "]".repeat(200)))),
        Just(J::Raw(format!("{}1{}", "{\"a\":".repeat(150), "}".repeat(150)))),
    ]
    .boxed()
}

/// What happens to one key of an object.
#[derive(Clone, Debug)]
enum Fault {
    No,
    Missing,
    Twice,
    Junk(J),
}

fn faults(rate: u32, n: usize) -> BoxedStrategy<Vec<Fault>> {
    if rate == 0 {
        return Just(vec![Fault::No; n + 1]).boxed();
    }
    vec(
        prop_oneof![
            100 => Just(Fault::No),
            rate => Just(Fault::Missing),
            rate.div_ceil(2) => Just(Fault::Twice),
            rate => junk().prop_map(Fault::Junk),
        ],
        n + 1,
    )
    .boxed()
}

/// Builds an object, applying one fault per key, and the last fault as an unknown key.
struct Obj<'a> {
    fields: Vec<(String, J)>,
    faults: std::slice::Iter<'a, Fault>,
}

impl<'a> Obj<'a> {
    fn new(faults: &'a [Fault]) -> Self {
        Obj { fields: Vec::new(), faults: faults.iter() }
    }
    fn put(&mut self, key: &str, v: J) {
        match self.faults.next() {
            Some(Fault::Missing) => {}
            Some(Fault::Junk(j)) => self.fields.push((key.into(), j.clone())),
            Some(Fault::Twice) => {
                self.fields.push((key.into(), v.clone()));
                self.fields.push((key.into(), v));
            }
            _ => self.fields.push((key.into(), v)),
        }
    }
    /// An optional key: left out when `v` is None, unless its fault puts junk there.
    fn opt(&mut self, key: &str, v: Option<J>) {
        match v {
            Some(v) => self.put(key, v),
            None => {
                if let Some(Fault::Junk(j)) = self.faults.next() {
                    self.fields.push((key.into(), j.clone()));
                }
            }
        }
    }
    fn done(mut self) -> J {
        match self.faults.next() {
            Some(Fault::Junk(j)) => self.fields.push(("unknown_key".into(), j.clone())),
            Some(Fault::Twice) => self.fields.push(("unknown_key".into(), raw("0"))),
            _ => {}
        }
        J::Obj(self.fields)
    }
}

/// A number, mostly in `lo..hi`, sometimes extreme or any f64.
fn num(lo: f64, hi: f64) -> BoxedStrategy<J> {
    prop_oneof![
        80 => (lo..hi).prop_map(fnum),
        1 => select(JSON_X).prop_map(raw),
        1 => any::<f64>().prop_map(fnum),
    ]
    .boxed()
}

/// An integer, mostly in `lo..hi`, sometimes extreme.
fn int(lo: u64, hi: u64) -> BoxedStrategy<J> {
    prop_oneof![80 => (lo..hi).prop_map(|v| J::Raw(v.to_string())), 1 => select(JSON_X).prop_map(raw)].boxed()
}

fn string(usual: &'static [&'static str], odd: &'static [&'static str]) -> BoxedStrategy<J> {
    prop_oneof![60 => select(usual), 1 => select(odd)].prop_map(|s| J::Str(s.into())).boxed()
}

/// An outline in the unit square: usually counter-clockwise and simple.
fn unit_shape() -> BoxedStrategy<Vec<[f64; 2]>> {
    let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mut clockwise = square.clone();
    clockwise.reverse();
    prop_oneof![
        30 => Just(square),
        20 => vec((0.0..0.8f64, 0.2f64..0.5), 3..9).prop_map(|v| {
            // Star-shaped about the centre, so simple: jittered, increasing angles.
            let step = std::f64::consts::TAU / v.len() as f64;
            let at = |k: usize, j: f64| (k as f64 + j) * step;
            v.iter().enumerate().map(|(k, &(j, r))| [0.5 + r * at(k, j).cos(), 0.5 + r * at(k, j).sin()]).collect()
        }),
        1 => vec((0.0..std::f64::consts::TAU, 0.2f64..0.5), 3..9).prop_map(|mut v| {
            // Sorted random angles: not simple when a gap exceeds pi.
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v.iter().map(|&(a, r)| [0.5 + r * a.cos(), 0.5 + r * a.sin()]).collect()
        }),
        1 => Just(clockwise),
        1 => vec((0.0..1.0f64, 0.0..1.0f64).prop_map(|(x, y)| [x, y]), 0..7),
        1 => Just(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]),
        1 => Just(vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]),
    ]
    .boxed()
}

#[derive(Clone, Debug)]
struct BlocksSpec {
    mode: u8,
    count: J,
    seed: J,
    seeds: Vec<[f64; 2]>,
    relax: Option<J>,
    faults: Vec<Fault>,
}

fn blocks_spec(rate: u32) -> BoxedStrategy<BlocksSpec> {
    (
        prop_oneof![30 => Just(0u8), 30 => Just(1u8), 1 => Just(2u8), 1 => Just(3u8), 1 => Just(4u8)],
        prop_oneof![30 => int(1, 30), 1 => Just(raw("100000")), 1 => Just(raw("0"))],
        int(0, u64::MAX),
        vec((0.05..0.95f64, 0.05..0.95f64).prop_map(|(x, y)| [x, y]), 0..6),
        prop::option::of(prop_oneof![30 => int(0, 5), 1 => Just(raw("2000"))]),
        faults(rate, 4),
    )
        .prop_map(|(mode, count, seed, seeds, relax, faults)| BlocksSpec { mode, count, seed, seeds, relax, faults })
        .boxed()
}

impl BlocksSpec {
    /// Modes: 0 count and seed, 1 seeds, 2 both, 3 neither, 4 count without seed.
    fn build(&self, map: impl Fn([f64; 2]) -> [f64; 2]) -> J {
        let mut o = Obj::new(&self.faults);
        let seeds = || poly(self.seeds.iter().map(|&p| map(p)));
        match self.mode {
            0 => {
                o.put("count", self.count.clone());
                o.put("seed", self.seed.clone());
            }
            1 => o.put("seeds", seeds()),
            2 => {
                o.put("count", self.count.clone());
                o.put("seeds", seeds());
            }
            3 => {}
            _ => o.put("count", self.count.clone()),
        }
        o.opt("relax", self.relax.clone());
        o.done()
    }
}

#[derive(Clone, Debug)]
struct ZoneSpec {
    name: J,
    rect: [f64; 4],
    material: J,
    faults: Vec<Fault>,
}

fn zone_spec(rate: u32) -> BoxedStrategy<ZoneSpec> {
    (
        string(&["coal", "weak", "zone"], &["", "a/b", "x\"y"]),
        (0.05..0.5f64, 0.05..0.4f64, 0.05..0.5f64, 0.05..0.4f64),
        string(&["rock", "coal", "flyer"], &["nope"]),
        faults(rate, 3),
    )
        .prop_map(|(name, (x, w, y, h), material, faults)| ZoneSpec { name, rect: [x, w, y, h], material, faults })
        .boxed()
}

fn body(rate: u32, i: usize) -> BoxedStrategy<J> {
    let names = ["target", "flyer", "third"];
    let name = prop_oneof![60 => Just(names[i]), 1 => select(&["", "a/b", "q\"uote", "target", "é"][..])];
    let material = prop_oneof![60 => select(&["rock", "flyer", "coal"][..]), 1 => Just("nope")];
    let size = prop_oneof![60 => 0.01f64..10.0, 1 => select(&[1e-300, 1e-160, 1e154, 1e300, 5e-324][..])];
    let origin = prop_oneof![
        60 => Just([i as f64 * 30.0, 0.0]),
        3 => (-5.0f64..5.0, -5.0f64..5.0).prop_map(|(x, y)| [x, y]),
        1 => Just([1e308, -1e308]),
    ];
    let factor = prop_oneof![60 => 0.02f64..0.5, 1 => select(&[1e-5, 1e-9, 2.0, 0.0, -0.1, 1.0][..])];
    let velocity = prop::option::of(prop_oneof![
        30 => (num(-50.0, 50.0), num(-50.0, 50.0)).prop_map(|(a, b)| J::Arr(vec![a, b])),
        1 => vec(num(-1.0, 1.0), 0..4).prop_map(J::Arr),
    ]);
    (
        (name, material, unit_shape(), size, origin, factor),
        (prop::option::of(blocks_spec(rate)), vec(zone_spec(rate), 0..3), velocity, faults(rate, 7)),
    )
        .prop_map(move |((name, material, shape, s, o, f), (blocks, zones, velocity, faults))| {
            let map = |u: [f64; 2]| [o[0] + s * u[0], o[1] + s * u[1]];
            let mut b = Obj::new(&faults);
            b.put("name", J::Str(name.into()));
            b.put("polygon", poly(shape.iter().map(|&u| map(u))));
            b.put("material", J::Str(material.into()));
            b.put("mesh_size", fnum(s * f));
            b.opt("blocks", blocks.map(|bs| bs.build(map)));
            let zones = zones.iter().map(|z| {
                let [x, w, y, h] = z.rect;
                let mut o = Obj::new(&z.faults);
                o.put("name", z.name.clone());
                o.put("polygon", poly([[x, y], [x + w, y], [x + w, y + h], [x, y + h]].map(map)));
                o.put("material", z.material.clone());
                o.done()
            });
            b.opt("zones", Some(J::Arr(zones.collect())).filter(|z| matches!(z, J::Arr(v) if !v.is_empty())));
            b.opt("initial_velocity", velocity);
            b.done()
        })
        .boxed()
}

fn material(rate: u32) -> BoxedStrategy<J> {
    let intra = (num(1e6, 1e12), prop_oneof![1 => Just(raw("null")), 3 => num(1.0, 1.1)], faults(rate, 2)).prop_map(
        |(e, beta, f)| {
            let mut o = Obj::new(&f);
            o.put("E", e);
            o.put("beta", beta);
            o.done()
        },
    );
    let inter = (
        num(1e6, 1e12),
        num(1.00001, 1.01),
        prop::option::of(prop_oneof![1 => Just(raw("null")), 3 => num(0.1, 5.0)]),
        prop::option::of(num(1.5, 20.0)),
        faults(rate, 4),
    )
        .prop_map(|(e, b, cap, failure, f)| {
            let mut o = Obj::new(&f);
            o.put("E", e);
            o.put("B", b);
            o.opt("compression_cap", cap);
            o.opt("failure_factor", failure);
            o.done()
        });
    (num(100.0, 1e4), intra, prop::option::weighted(0.8, inter), faults(rate, 3))
        .prop_map(|(density, intra, inter, f)| {
            let mut o = Obj::new(&f);
            o.put("density", density);
            o.put("intra", intra);
            o.opt("inter", inter);
            o.done()
        })
        .boxed()
}

fn boundary(rate: u32) -> BoxedStrategy<J> {
    (
        string(&["target", "flyer", "third"], &["nobody", ""]),
        string(&["xmin", "xmax", "ymin", "ymax"], &["left", "XMIN"]),
        prop_oneof![30 => Just(0u8), 30 => Just(1u8), 1 => Just(2u8), 1 => Just(3u8)],
        vec(string(&["x", "y"], &["z"]), 0..3),
        num(-1e7, 1e7),
        faults(rate, 4),
    )
        .prop_map(|(body, side, mode, fix, pressure, f)| {
            let mut o = Obj::new(&f);
            o.put("body", body);
            o.put("side", side);
            if mode != 1 && mode != 3 {
                o.put("fix", J::Arr(fix));
            }
            if mode >= 1 && mode != 3 {
                o.put("pressure", pressure);
            }
            o.done()
        })
        .boxed()
}

fn scenario_with(rate: u32) -> BoxedStrategy<String> {
    let materials = (material(rate), material(rate), material(rate), [prop::bool::weighted(0.85); 3]).prop_map(
        |(a, b, c, keep)| {
            let names = ["rock", "flyer", "coal"];
            J::Obj(
                names.iter().zip([a, b, c]).zip(keep).filter(|x| x.1).map(|((n, m), _)| (n.to_string(), m)).collect(),
            )
        },
    );
    let bodies = (1..=3usize).prop_flat_map(move |n| (0..n).map(|i| body(rate, i)).collect::<Vec<_>>());
    let contact = (
        prop::option::of(num(0.0, 1.0)),
        prop::option::of(num(1e-5, 1e-3)),
        prop::option::of(num(0.1, 10.0)),
        faults(rate, 3),
    )
        .prop_map(|(friction, distance, stiffness, f)| {
            let mut o = Obj::new(&f);
            o.opt("friction", friction);
            o.opt("distance", distance);
            o.opt("stiffness_factor", stiffness);
            o.done()
        });
    let statics = (int(1, 20), num(1e-9, 0.5), int(1, 100), faults(rate, 3)).prop_map(|(steps, tol, iters, f)| {
        let mut o = Obj::new(&f);
        o.put("load_steps", steps);
        o.put("tolerance", tol);
        o.put("max_iterations", iters);
        o.done()
    });
    let excavation = (unit_shape(), 0.01f64..2.0, faults(rate, 1)).prop_map(|(shape, s, f)| {
        let mut o = Obj::new(&f);
        o.put("polygon", poly(shape.iter().map(|u| [1.0 + s * u[0], 1.0 + s * u[1]])));
        o.done()
    });
    let damping = (prop::option::of(num(0.0, 10.0)), prop::option::of(num(0.0, 1.0)), faults(rate, 2)).prop_map(
        |(mass, local, f)| {
            let mut o = Obj::new(&f);
            o.opt("mass", mass);
            o.opt("local", local);
            o.done()
        },
    );
    let dynamic = (
        prop_oneof![15 => Just(J::Str("auto".into())), 15 => num(1e-8, 1e-5), 1 => string(&["fast"], &["Auto", ""])],
        num(1e-4, 1e-2),
        num(1e-6, 1e-3),
        prop::option::of(damping),
        faults(rate, 4),
    )
        .prop_map(|(dt, duration, interval, damping, f)| {
            let mut o = Obj::new(&f);
            o.put("dt", dt);
            o.put("duration", duration);
            o.put("output_interval", interval);
            o.opt("damping", damping);
            o.done()
        });
    let gravity = prop_oneof![
        30 => (num(-10.0, 10.0), num(-10.0, 10.0)).prop_map(|(a, b)| J::Arr(vec![a, b])),
        1 => vec(num(-10.0, 10.0), 0..4).prop_map(J::Arr),
    ];
    (
        (
            string(&["impact", "tunnel", "scene"], &["", "é\u{0}\u{7f}"]),
            prop::option::of(string(&["a note"], &["\\u0000"])),
            prop_oneof![60 => Just(raw("2")), 1 => select(&["3", "0", "2.0", "-2", "4294967298"][..]).prop_map(raw)],
            string(&["stress", "strain"], &["Stress", "plane", ""]),
            num(0.01, 2.0),
            materials,
            bodies,
        ),
        (
            prop::option::of(vec(boundary(rate), 0..4)),
            prop::option::of(string(&["bond", "cell"], &["vertex"])),
            prop::option::of(gravity),
            prop::option::of(contact),
            prop::option::of(statics),
            prop::option::of(excavation),
            prop::option::of(dynamic),
            faults(rate, 14),
        ),
    )
        .prop_map(
            |(
                (name, note, dimension, plane, thickness, materials, bodies),
                (boundary, rule, gravity, contact, statics, excavation, dynamic, f),
            )| {
                let mut o = Obj::new(&f);
                o.put("name", name);
                o.opt("note", note);
                o.put("dimension", dimension);
                o.put("plane", plane);
                o.put("thickness", thickness);
                o.put("materials", materials);
                o.put("bodies", J::Arr(bodies));
                o.opt("boundary", boundary.map(J::Arr));
                o.opt("inter_block_rule", rule);
                o.opt("gravity", gravity);
                o.opt("contact", contact);
                o.opt("static", statics);
                o.opt("excavation", excavation);
                o.opt("dynamic", dynamic);
                let mut text = String::new();
                o.done().render(&mut text);
                text
            },
        )
        .boxed()
}

/// A scenario document: the fault rate (per cent of keys) is drawn per document.
fn scenario_doc() -> impl Strategy<Value = String> {
    select(&[0u32, 0, 1, 5, 30][..]).prop_flat_map(scenario_with)
}

// ---------------------------------------------------------------------------------------------
// Structured MSH texts.

/// Extreme and malformed integers and numbers of the MSH format.
const INT_X: &[&str] = &[
    "0",
    "-1",
    "18446744073709551615",
    "18446744073709551616",
    "4294967296",
    "2147483648",
    "-2147483649",
    "9223372036854775807",
    "1.5",
    "1e3",
    "x",
    "007",
    "+1",
    "99999999",
];
const FLOAT_X: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e309",
    "inf",
    "-inf",
    "NaN",
    "nan",
    "5e-324",
    "1e-310",
    "2.2250738585072014e-308",
    "1e15",
    "1e16",
    "-1",
    "0.5",
    "2",
    "x",
    "1,5",
    "1e",
    "1e-400",
];

fn tok_x(rate: u32, plausible: BoxedStrategy<String>, extremes: &'static [&'static str]) -> BoxedStrategy<String> {
    if rate == 0 {
        return plausible;
    }
    prop_oneof![100 => plausible, rate => select(extremes).prop_map(String::from)].boxed()
}

fn tok_int(rate: u32, lo: i64, hi: i64) -> BoxedStrategy<String> {
    tok_x(rate, (lo..hi).prop_map(|v| v.to_string()).boxed(), INT_X)
}

fn tok_float(rate: u32, lo: f64, hi: f64) -> BoxedStrategy<String> {
    tok_x(rate, (lo..hi).prop_map(|v| format!("{v:?}")).boxed(), FLOAT_X)
}

/// A count written in a header: the true one, or one that disagrees.
#[derive(Clone, Debug)]
enum Count {
    Exact,
    Off(i8),
    Tok(&'static str),
}

impl Count {
    fn show(&self, n: impl std::fmt::Display) -> String {
        match self {
            Count::Exact => n.to_string(),
            Count::Off(d) => (n.to_string().parse::<i128>().unwrap_or(0) + *d as i128).to_string(),
            Count::Tok(t) => t.to_string(),
        }
    }
}

fn count(rate: u32) -> BoxedStrategy<Count> {
    if rate == 0 {
        return Just(Count::Exact).boxed();
    }
    prop_oneof![
        100 => Just(Count::Exact),
        rate => (-2i8..=2).prop_map(Count::Off),
        rate => select(INT_X).prop_map(Count::Tok),
    ]
    .boxed()
}

/// A value of a model field: plausible (scaled per field and role), or an extreme token.
#[derive(Clone, Debug)]
enum Val {
    P(f64),
    X(&'static str),
}

fn vals(rate: u32) -> BoxedStrategy<Vec<Val>> {
    let v = if rate == 0 {
        (0.0..1.0f64).prop_map(Val::P).boxed()
    } else {
        prop_oneof![300 => (0.0..1.0f64).prop_map(Val::P), rate => select(FLOAT_X).prop_map(Val::X)].boxed()
    };
    vec(v, 32).boxed()
}

#[derive(Clone, Debug)]
struct Elem {
    /// 0 triangle, 1 quadrangle, 2 bond (intra), 3 bond (inter), 4 another type.
    kind: u8,
    other_type: &'static str,
    nodes: Vec<Index>,
    /// Node count relative to the type's.
    extra_nodes: i8,
    raw_tag: Option<String>,
}

fn elem(rate: u32, kind: BoxedStrategy<u8>) -> BoxedStrategy<Elem> {
    let fault = if rate == 0 { Just(0i8).boxed() } else { prop_oneof![100 => Just(0i8), rate => -1i8..=1].boxed() };
    let tag = if rate == 0 {
        Just(None).boxed()
    } else {
        prop_oneof![100 => Just(None), rate => select(INT_X).prop_map(|t| Some(t.to_string()))].boxed()
    };
    (kind, select(&["1", "15", "4", "5", "99", "-1", "0", "2147483648", "x"][..]), vec(any::<Index>(), 5), fault, tag)
        .prop_map(|(kind, other_type, nodes, extra_nodes, raw_tag)| Elem {
            kind,
            other_type,
            nodes,
            extra_nodes,
            raw_tag,
        })
        .boxed()
}

#[derive(Clone, Debug)]
struct Field {
    keep: bool,
    /// Write it in the other section ($NodeData for an element field).
    swap: bool,
    header: [Count; 4],
    components: &'static str,
    unquoted: bool,
    vals: Vec<Val>,
    drop: Option<Index>,
    extra: Option<(Index, usize)>,
}

fn field(rate: u32) -> BoxedStrategy<Field> {
    let r = |w: u32| prop::bool::weighted(f64::from(rate * w) / 300.0);
    let components = if rate == 0 {
        Just("1").boxed()
    } else {
        prop_oneof![100 => Just("1"), rate => select(&["0", "2", "3", "18446744073709551615", "-1"][..])].boxed()
    };
    (
        (
            prop::bool::weighted(1.0 - f64::from(rate) / 200.0),
            r(1),
            [count(rate), count(rate), count(rate), count(rate)],
        ),
        (components, r(1), vals(rate)),
        (maybe(f64::from(rate) / 100.0, any::<Index>()), maybe(f64::from(rate) / 100.0, (any::<Index>(), 0..3usize))),
    )
        .prop_map(|((keep, swap, header), (components, unquoted, vals), (drop, extra))| Field {
            keep,
            swap,
            header,
            components,
            unquoted,
            vals,
            drop,
            extra,
        })
        .boxed()
}

/// An `$Entities` line: dimension, tag, coordinates, physical tags (and their count), bounding
/// entities (and their count).
type EntityLine = (usize, String, Vec<String>, Vec<String>, Count, Vec<String>, Count);
/// A random data block: on nodes?, name, components, entries (tag, values).
type RandomBlock = (bool, &'static str, &'static str, Vec<(Index, Vec<String>)>);

#[derive(Clone, Debug)]
struct MshSpec {
    format: &'static str,
    names: Vec<(String, String, &'static str)>,
    names_count: Count,
    entities: Vec<EntityLine>,
    entities_header: [Count; 4],
    node_base: u128,
    nodes: Vec<(Option<String>, Vec<String>)>,
    split: Option<Index>,
    node_blocks: [(String, String, &'static str, Count); 2],
    node_header: [Count; 4],
    elem_base: u128,
    elems: Vec<Elem>,
    cell_block: (String, String),
    bond_block: (String, String),
    elem_block_counts: Count,
    elem_header: [Count; 4],
    fields: Vec<Field>,
    random_data: Vec<RandomBlock>,
    unknown: Option<&'static str>,
    order: Option<Vec<Index>>,
    drop: Vec<bool>,
    repeat: Option<Index>,
    crlf: bool,
    blank_lines: bool,
}

const MODEL_FIELDS: [(&str, bool); 8] = [
    ("mass", true),
    ("body", true),
    ("block", true),
    ("kind", false),
    ("l0", false),
    ("stiffness", false),
    ("cell", false),
    ("material", false),
];

fn msh_with(rate: u32) -> BoxedStrategy<String> {
    let p = move |w: u32| prop::bool::weighted((f64::from(rate * w) / 100.0).min(1.0));
    let format = if rate == 0 {
        Just("4.1 0 8").boxed()
    } else {
        prop_oneof![
            100 => Just("4.1 0 8"),
            rate => select(&["4.1 1 8", "2.2 0 8", "4 0 8", "4.1 0", "4.1 0 8 9", "4.1 2 8", "4.1 0 x", "4.10 0 8", "4.1 0 -1", "41 0 8", "4.1e0 0 8"][..]),
        ]
        .boxed()
    };
    let name = (
        tok_x(rate, select(&["1", "2"][..]).prop_map(String::from).boxed(), &["0", "4", "-1", "x"]),
        tok_int(rate, 1, 4),
        prop_oneof![20 => select(&["\"target\"", "\"flyer\"", "\"intra\"", "\"inter\"", "\"a b/c\""][..]), rate.max(1) => select(&["target", "\"", "\"unterminated", "", "\"\""][..])],
    );
    let entity = (
        0..4usize,
        tok_int(rate, 1, 4),
        vec(tok_float(rate, -1.0, 1.0), 6),
        vec(tok_int(rate, 1, 3), 0..3),
        count(rate),
        vec(tok_int(rate, -3, 4), 0..3),
        count(rate),
    );
    let node = (
        if rate == 0 {
            Just(None).boxed()
        } else {
            prop_oneof![100 => Just(None), rate => select(INT_X).prop_map(|t| Some(t.to_string()))].boxed()
        },
        if rate == 0 {
            vec(tok_float(0, 0.0, 0.02), 3).boxed()
        } else {
            prop_oneof![100 => vec(tok_float(rate, 0.0, 0.02), 3), rate => vec(tok_float(rate, 0.0, 0.02), 0..6)]
                .boxed()
        },
    );
    let base = |rate: u32| {
        if rate == 0 {
            Just(1u128).boxed()
        } else {
            prop_oneof![100 => Just(1u128), rate => select(&[0u128, 2, 1000, 1 << 40, u64::MAX as u128 - 3][..])]
                .boxed()
        }
    };
    let node_block = || {
        (
            tok_x(rate, Just("2".to_string()).boxed(), &["0", "1", "3", "4", "-1"]),
            tok_int(rate, 1, 3),
            if rate == 0 {
                Just("0").boxed()
            } else {
                prop_oneof![100 => Just("0"), rate => select(&["1", "2", "x"][..])].boxed()
            },
            count(rate),
        )
    };
    let cell_kind = prop_oneof![10 => Just(0u8), 5 => Just(1u8)].boxed();
    let bond_kind = prop_oneof![1 => Just(2u8), 1 => Just(3u8)].boxed();
    let elems = (
        vec(elem(rate, cell_kind), 0..7),
        vec(elem(rate, bond_kind), 0..10),
        vec(elem(rate, Just(4u8).boxed()), 0..=(rate.min(1) as usize)),
    )
        .prop_map(|(mut a, b, c)| {
            a.extend(b);
            a.extend(c);
            a
        });
    let random_block = (
        any::<bool>(),
        select(&["mass", "kind", "x", "displacement"][..]),
        select(&["1", "2", "3"][..]),
        vec((any::<Index>(), vec(tok_float(rate, -1.0, 1.0), 1..4)), 0..5),
    );
    (
        (
            format,
            vec(name, 0..5),
            count(rate),
            vec(entity, 0..6),
            [count(rate), count(rate), count(rate), count(rate)],
            base(rate),
            vec(node, 0..16),
            prop::option::of(any::<Index>()),
            [node_block(), node_block()],
            [count(rate), count(rate), count(rate), count(rate)],
        ),
        (
            base(rate),
            elems,
            (
                tok_x(rate, Just("2".to_string()).boxed(), &["1", "3", "0"]),
                tok_x(rate, Just("1".to_string()).boxed(), &["7", "-1"]),
            ),
            (
                tok_x(rate, Just("1".to_string()).boxed(), &["2", "0"]),
                tok_x(rate, Just("1".to_string()).boxed(), &["9", "x"]),
            ),
            count(rate),
            [count(rate), count(rate), count(rate), count(rate)],
            vec(field(rate), 8),
            vec(random_block, 0..=(rate.min(2) as usize)),
        ),
        (
            maybe(
                (f64::from(rate) / 20.0).min(1.0),
                select(
                    &[
                        "$Comments\nhello $Nodes\n$EndComments",
                        "$Periodic\n0\n$EndPeriodic",
                        "$Foo",
                        "$EndNodes",
                        "garbage",
                        "$Parametrizations\n$EndParametrizations",
                    ][..],
                ),
            ),
            maybe((f64::from(rate) / 20.0).min(1.0), vec(any::<Index>(), 16)),
            vec(p(1), 16),
            maybe((f64::from(rate) / 20.0).min(1.0), any::<Index>()),
            p(1),
            p(2),
        ),
    )
        .prop_map(
            |(
                (
                    format,
                    names,
                    names_count,
                    entities,
                    entities_header,
                    node_base,
                    nodes,
                    split,
                    node_blocks,
                    node_header,
                ),
                (elem_base, elems, cell_block, bond_block, elem_block_counts, elem_header, fields, random_data),
                (unknown, order, drop, repeat, crlf, blank_lines),
            )| {
                MshSpec {
                    format,
                    names,
                    names_count,
                    entities,
                    entities_header,
                    node_base,
                    nodes,
                    split,
                    node_blocks,
                    node_header,
                    elem_base,
                    elems,
                    cell_block,
                    bond_block,
                    elem_block_counts,
                    elem_header,
                    fields,
                    random_data,
                    unknown,
                    order,
                    drop,
                    repeat,
                    crlf,
                    blank_lines,
                }
                .render()
            },
        )
        .boxed()
}

/// An MSH document: the fault rate (per cent) is drawn per document.
fn msh_doc() -> impl Strategy<Value = String> {
    select(&[0u32, 0, 1, 5, 25][..]).prop_flat_map(msh_with)
}

impl MshSpec {
    fn render(&self) -> String {
        use std::fmt::Write;
        let mut sections: Vec<String> = Vec::new();
        sections.push(format!("$MeshFormat\n{}\n$EndMeshFormat\n", self.format));

        let mut s = format!("$PhysicalNames\n{}\n", self.names_count.show(self.names.len()));
        for (d, t, n) in &self.names {
            let _ = writeln!(s, "{d} {t} {n}");
        }
        s.push_str("$EndPhysicalNames\n");
        sections.push(s);

        let mut by_dim: [Vec<String>; 4] = Default::default();
        for (d, tag, coords, phys, phys_count, bound, bound_count) in &self.entities {
            let n = if *d == 0 { 3 } else { 6 };
            let mut line = format!("{tag} {}", coords[..n].join(" "));
            let _ = write!(line, " {}", phys_count.show(phys.len()));
            for t in phys {
                let _ = write!(line, " {t}");
            }
            if *d > 0 {
                let _ = write!(line, " {}", bound_count.show(bound.len()));
                for t in bound {
                    let _ = write!(line, " {t}");
                }
            }
            by_dim[*d].push(line);
        }
        let h = &self.entities_header;
        let mut s = format!(
            "$Entities\n{} {} {} {}\n",
            h[0].show(by_dim[0].len()),
            h[1].show(by_dim[1].len()),
            h[2].show(by_dim[2].len()),
            h[3].show(by_dim[3].len())
        );
        for line in by_dim.iter().flatten() {
            let _ = writeln!(s, "{line}");
        }
        s.push_str("$EndEntities\n");
        sections.push(s);

        // Nodes, in one or two blocks.
        let node_tags: Vec<String> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, (raw, _))| raw.clone().unwrap_or_else(|| (self.node_base + i as u128).to_string()))
            .collect();
        let n = self.nodes.len();
        let cut = self.split.map_or(n, |i| i.index(n + 1));
        let blocks: Vec<(usize, std::ops::Range<usize>)> =
            if self.split.is_some() { vec![(0, 0..cut), (1, cut..n)] } else { vec![(0, 0..n)] };
        let (min, max) = (self.node_base, self.node_base + n.max(1) as u128 - 1);
        let h = &self.node_header;
        let mut s =
            format!("$Nodes\n{} {} {} {}\n", h[0].show(blocks.len()), h[1].show(n), h[2].show(min), h[3].show(max));
        for (b, range) in &blocks {
            let (d, t, p, c) = &self.node_blocks[*b];
            let _ = writeln!(s, "{d} {t} {p} {}", c.show(range.len()));
            for i in range.clone() {
                let _ = writeln!(s, "{}", node_tags[i]);
            }
            for i in range.clone() {
                let _ = writeln!(s, "{}", self.nodes[i].1.join(" "));
            }
        }
        s.push_str("$EndNodes\n");
        sections.push(s);

        // Elements: runs of the same type form blocks; tags are sequential unless raw.
        let elem_tags: Vec<String> = self
            .elems
            .iter()
            .enumerate()
            .map(|(i, e)| e.raw_tag.clone().unwrap_or_else(|| (self.elem_base + i as u128).to_string()))
            .collect();
        let mut runs: Vec<(u8, Vec<usize>)> = Vec::new();
        for (i, e) in self.elems.iter().enumerate() {
            match runs.last_mut() {
                Some((k, v)) if *k == e.kind => v.push(i),
                _ => runs.push((e.kind, vec![i])),
            }
        }
        let pick = |ix: &Index| if n == 0 { "1".to_string() } else { node_tags[ix.index(n)].clone() };
        let h = &self.elem_header;
        let ne = self.elems.len();
        let mut s = format!(
            "$Elements\n{} {} {} {}\n",
            h[0].show(runs.len()),
            h[1].show(ne),
            h[2].show(1),
            h[3].show(ne.max(1))
        );
        for (kind, members) in &runs {
            let first = &self.elems[members[0]];
            let (dim, entity, ty, per) = match kind {
                0 => (&self.cell_block.0, self.cell_block.1.clone(), "2", 3),
                1 => (&self.cell_block.0, self.cell_block.1.clone(), "3", 4),
                2 => (&self.bond_block.0, self.bond_block.1.clone(), "1", 2),
                3 => (&self.bond_block.0, "2".to_string(), "1", 2),
                _ => (&self.bond_block.0, "3".to_string(), first.other_type, 2),
            };
            let _ = writeln!(s, "{dim} {entity} {ty} {}", self.elem_block_counts.show(members.len()));
            for &i in members {
                let e = &self.elems[i];
                let k = (per as i64 + e.extra_nodes as i64).clamp(0, 5) as usize;
                let refs: Vec<String> = e.nodes[..k].iter().map(pick).collect();
                let _ = writeln!(s, "{} {}", elem_tags[i], refs.join(" "));
            }
        }
        s.push_str("$EndElements\n");
        sections.push(s);

        // The model fields, one entry per node or element.
        let cells: Vec<&String> =
            self.elems.iter().zip(&elem_tags).filter(|(e, _)| e.kind <= 1).map(|(_, t)| t).collect();
        for ((name, on_nodes), f) in MODEL_FIELDS.iter().zip(&self.fields) {
            if !f.keep {
                continue;
            }
            let tags = if *on_nodes { &node_tags } else { &elem_tags };
            let mut entries: Vec<String> = Vec::new();
            for (i, tag) in tags.iter().enumerate() {
                let cell = !*on_nodes && self.elems[i].kind <= 1;
                let value = match f.vals[i % f.vals.len()] {
                    Val::X(t) => t.to_string(),
                    Val::P(u) => match *name {
                        "mass" => format!("{:?}", 1e-6 + u * 1e-3),
                        "body" => ((u * 2.0) as i64).to_string(),
                        "block" => ((u * 6.0) as i64 - 1).to_string(),
                        "kind" if cell => "-1".into(),
                        "kind" => (self.elems[i].kind - 2).to_string(),
                        "l0" | "stiffness" if cell => "0".into(),
                        "l0" => format!("{:?}", 1e-4 + u * 1e-2),
                        "stiffness" => format!("{:?}", 1.0 + u * 1e10),
                        "cell" if cells.is_empty() => "1".into(),
                        "cell" => cells[(u * cells.len() as f64) as usize % cells.len()].clone(),
                        _ => ((u * 2.0) as i64).to_string(),
                    },
                };
                entries.push(format!("{tag} {value}"));
            }
            if let Some(ix) = &f.drop
                && !entries.is_empty()
            {
                entries.remove(ix.index(entries.len()));
            }
            if let Some((ix, k)) = &f.extra {
                let tag = if tags.is_empty() { "1".to_string() } else { tags[ix.index(tags.len())].clone() };
                entries.push(format!("{tag}{}", " 0.5".repeat(*k)));
            }
            let section = if *on_nodes != f.swap { "NodeData" } else { "ElementData" };
            let name = if f.unquoted { name.to_string() } else { format!("\"{name}\"") };
            let h = &f.header;
            let mut s = format!(
                "${section}\n{}\n{name}\n{}\n0.0\n{}\n0\n{}\n{}\n",
                h[0].show(1),
                h[1].show(1),
                h[2].show(3),
                f.components,
                h[3].show(entries.len())
            );
            for e in &entries {
                let _ = writeln!(s, "{e}");
            }
            let _ = writeln!(s, "$End{section}");
            sections.push(s);
        }
        for (on_nodes, name, components, entries) in &self.random_data {
            let section = if *on_nodes { "NodeData" } else { "ElementData" };
            let tags = if *on_nodes { &node_tags } else { &elem_tags };
            let mut s = format!("${section}\n1\n\"{name}\"\n1\n0.0\n3\n0\n{components}\n{}\n", entries.len());
            for (ix, values) in entries {
                let tag = if tags.is_empty() { "1".to_string() } else { tags[ix.index(tags.len())].clone() };
                let _ = writeln!(s, "{tag} {}", values.join(" "));
            }
            let _ = writeln!(s, "$End{section}");
            sections.push(s);
        }
        if let Some(u) = self.unknown {
            sections.push(format!("{u}\n"));
        }

        // Section-level faults: dropped, repeated, shuffled.
        let mut sections: Vec<String> =
            sections.into_iter().enumerate().filter(|(i, _)| !self.drop[i % self.drop.len()]).map(|(_, s)| s).collect();
        if let Some(ix) = &self.repeat
            && !sections.is_empty()
        {
            let i = ix.index(sections.len());
            let copy = sections[i].clone();
            sections.insert(i, copy);
        }
        if let Some(order) = &self.order {
            let len = sections.len();
            for (i, ix) in order.iter().enumerate().take(len) {
                sections.swap(i, ix.index(len));
            }
        }
        let mut text = sections.concat();
        if self.blank_lines {
            text = text.replace("\n$", "\n\n  \n$");
        }
        if self.crlf {
            text = text.replace('\n', "\r\n");
        }
        text
    }
}

// ---------------------------------------------------------------------------------------------
// Mutations of the seed files.

/// Tokens that a mutation splices in: the interesting values of both formats.
const TOKENS: &[&str] = &[
    "-1",
    "0",
    "1e309",
    "-0.0",
    "NaN",
    "null",
    "true",
    "\"\"",
    "[]",
    "{}",
    "1e-320",
    "18446744073709551616",
    "18446744073709551615",
    "\n",
    " ",
    "\r\n",
    "$EndNodes",
    "$Nodes",
    "$Elements",
    "$EndElements",
    "$NodeData",
    "$EndNodeData",
    "$ElementData",
    "$EndElementData",
    "$MeshFormat",
    "$EndMeshFormat",
    "$Entities",
    "$PhysicalNames",
    "$Comments",
    "\"",
    ",",
    ":",
    "99999999",
    "4.1 0 8",
    "\"auto\"",
    "\"x\"",
    "1e308",
    "5e-324",
    "inf",
    "-inf",
    "[[[[[[[[",
    "]",
    "}",
    "{",
    "\"E\"",
    "\"beta\"",
    "\"count\"",
    "\"seeds\"",
    "\"polygon\"",
    "\u{feff}",
    "\u{0}",
    "é",
    "\\u0000",
    "\\ud800",
];

/// One edit; positions are fractions of the current length.
#[derive(Clone, Debug)]
enum Op {
    FlipBit(Index, u8),
    Delete(Index, u8),
    Insert(Index, Index),
    Truncate(Index),
    Duplicate(Index, u8),
    Digit(Index, u8),
    Byte(Index, u8),
    Number(Index, Index),
    DeleteLine(Index),
    RepeatLine(Index, u8),
    SwapLines(Index, Index),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => (any::<Index>(), 0..8u8).prop_map(|(i, b)| Op::FlipBit(i, b)),
        1 => (any::<Index>(), 0..64u8).prop_map(|(i, n)| Op::Delete(i, n)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(i, t)| Op::Insert(i, t)),
        1 => any::<Index>().prop_map(Op::Truncate),
        1 => (any::<Index>(), any::<u8>()).prop_map(|(i, n)| Op::Duplicate(i, n)),
        1 => (any::<Index>(), 0..10u8).prop_map(|(i, d)| Op::Digit(i, d)),
        1 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Op::Byte(i, b)),
        3 => (any::<Index>(), any::<Index>()).prop_map(|(i, t)| Op::Number(i, t)),
        2 => any::<Index>().prop_map(Op::DeleteLine),
        2 => (any::<Index>(), 1..4u8).prop_map(|(i, n)| Op::RepeatLine(i, n)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(i, j)| Op::SwapLines(i, j)),
    ]
}

/// 1 to 5 edits of one of the seed files.
fn mutation() -> impl Strategy<Value = (Index, Vec<Op>)> {
    (any::<Index>(), vec(op(), 1..=5))
}

fn pos(ix: &Index, len: usize) -> usize {
    ix.index(len + 1)
}

/// Byte ranges of the lines (with their '\n').
fn lines(v: &[u8]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in v.iter().enumerate() {
        if b == b'\n' {
            out.push(start..i + 1);
            start = i + 1;
        }
    }
    if start < v.len() {
        out.push(start..v.len());
    }
    out
}

fn is_number_byte(b: u8) -> bool {
    b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E')
}

fn mutate(src: &[u8], ops: &[Op]) -> Vec<u8> {
    let numbers: Vec<&str> = JSON_X.iter().chain(INT_X).chain(FLOAT_X).copied().collect();
    let mut v = src.to_vec();
    for op in ops {
        let len = v.len();
        match op {
            Op::FlipBit(i, b) if len > 0 => {
                let i = i.index(len);
                v[i] ^= 1u8 << *b;
            }
            Op::Delete(i, n) => {
                let at = pos(i, len);
                v.drain(at..(at + *n as usize).min(len));
            }
            Op::Insert(i, t) => {
                let at = pos(i, len);
                v.splice(at..at, t.get(TOKENS).bytes());
            }
            Op::Truncate(i) => v.truncate(pos(i, len)),
            Op::Duplicate(i, n) => {
                let at = pos(i, len);
                let piece = v[at..(at + *n as usize).min(len)].to_vec();
                v.splice(at..at, piece);
            }
            Op::Digit(i, d) => {
                if let Some(k) = (pos(i, len)..len).find(|&k| v[k].is_ascii_digit()) {
                    v[k] = b'0' + *d;
                }
            }
            Op::Byte(i, b) if len > 0 => {
                let i = i.index(len);
                v[i] = *b;
            }
            Op::Number(i, t) => {
                // Replace the number at or after the position with an extreme one.
                if let Some(start) = (pos(i, len)..len).find(|&k| v[k].is_ascii_digit()) {
                    let mut a = start;
                    while a > 0 && is_number_byte(v[a - 1]) {
                        a -= 1;
                    }
                    let mut b = start;
                    while b < len && is_number_byte(v[b]) {
                        b += 1;
                    }
                    v.splice(a..b, t.get(&numbers).bytes());
                }
            }
            Op::DeleteLine(i) => {
                let l = lines(&v);
                if !l.is_empty() {
                    v.drain(l[i.index(l.len())].clone());
                }
            }
            Op::RepeatLine(i, n) => {
                let l = lines(&v);
                if !l.is_empty() {
                    let r = l[i.index(l.len())].clone();
                    let piece = v[r.clone()].repeat(*n as usize);
                    v.splice(r.start..r.start, piece);
                }
            }
            Op::SwapLines(i, j) => {
                let l = lines(&v);
                if l.len() >= 2 {
                    let (a, b) = (i.index(l.len()), j.index(l.len()));
                    let (a, b) = (a.min(b), a.max(b));
                    if a != b {
                        let (ra, rb) = (l[a].clone(), l[b].clone());
                        let mut out = v[..ra.start].to_vec();
                        out.extend_from_slice(&v[rb.clone()]);
                        out.extend_from_slice(&v[ra.end..rb.start]);
                        out.extend_from_slice(&v[ra]);
                        out.extend_from_slice(&v[rb.end..]);
                        v = out;
                    }
                }
            }
            _ => {}
        }
    }
    v
}

/// The paper's scenario files.
fn scenario_seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut paths: Vec<PathBuf> = ["pipelines/impact", "pipelines/tunnel"]
            .iter()
            .flat_map(|d| std::fs::read_dir(root().join(d)).expect("pipelines/ is readable"))
            .map(|e| e.expect("a directory entry").path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        assert!(paths.len() >= 2, "the paper's scenario files are missing: {paths:?}");
        paths.iter().map(|p| std::fs::read(p).expect("read a scenario")).collect()
    })
}

/// The golden MSH files: a mesh (gmsh's output, read by dvib-mesh) and a model.
fn msh_seeds() -> &'static [Vec<u8>] {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        ["data/golden/small/mesh.msh", "data/golden/small/model.msh"]
            .iter()
            .map(|p| std::fs::read(root().join(p)).expect("read a golden MSH file"))
            .collect()
    })
}

// ---------------------------------------------------------------------------------------------
// The tests.

#[test]
fn the_seed_files_are_accepted() {
    // The mutations start from valid files: otherwise they would not reach deep.
    for s in scenario_seeds() {
        assert_eq!(check_scenario("seeds", std::str::from_utf8(s).unwrap()).unwrap(), 2);
    }
    let msh: Vec<usize> =
        msh_seeds().iter().map(|s| check_msh("seeds", std::str::from_utf8(s).unwrap()).unwrap()).collect();
    assert_eq!(msh, [1, 2], "mesh.msh reads (it is no model), model.msh is a model");
}

#[test]
fn scenario_structured() {
    static STATS: Stats = Stats::new("scenario, structured", SCENARIO_LABELS);
    let config = config(SCENARIO_STRUCTURED, 0x5eed_0101, regressions!("scenario_structured"));
    fuzz("scenario_structured", config, scenario_doc(), |text| {
        STATS.add(check_scenario("scenario_structured", &text)?);
        Ok(())
    });
    STATS.print();
}

#[test]
fn scenario_mutated() {
    static STATS: Stats = Stats::new("scenario, mutated", SCENARIO_LABELS);
    let config = config(SCENARIO_MUTATED, 0x5eed_0102, regressions!("scenario_mutated"));
    fuzz("scenario_mutated", config, mutation(), |(seed, ops)| {
        let seeds = scenario_seeds();
        let bytes = mutate(seed.get::<Vec<u8>>(seeds), &ops);
        STATS.add(check_scenario("scenario_mutated", &String::from_utf8_lossy(&bytes))?);
        Ok(())
    });
    STATS.print();
}

#[test]
fn msh_structured() {
    static STATS: Stats = Stats::new("MSH, structured", MSH_LABELS);
    let config = config(MSH_STRUCTURED, 0x5eed_0103, regressions!("msh_structured"));
    fuzz("msh_structured", config, msh_doc(), |text| {
        STATS.add(check_msh("msh_structured", &text)?);
        Ok(())
    });
    STATS.print();
}

#[test]
fn msh_mutated() {
    static STATS: Stats = Stats::new("MSH, mutated", MSH_LABELS);
    let config = config(MSH_MUTATED, 0x5eed_0104, regressions!("msh_mutated"));
    fuzz("msh_mutated", config, mutation(), |(seed, ops)| {
        let seeds = msh_seeds();
        let bytes = mutate(seed.get::<Vec<u8>>(seeds), &ops);
        STATS.add(check_msh("msh_mutated", &String::from_utf8_lossy(&bytes))?);
        Ok(())
    });
    STATS.print();
}

/// Every file of tests/fuzz-corpus/<reader>/: the inputs that found bugs (`found-*`) and
/// hand-made nasty ones. Each must be refused cleanly (an `Err` with a message, no panic) at
/// the step its folder names: `scenario/` by `scenario::parse`; `msh/` by `msh::read`;
/// `model-io/` by `chain_files::from_msh`, after `msh::read` accepted it and `msh::write` wrote it
/// back canonically.
#[test]
fn the_corpus_gives_clean_errors() {
    let corpus = root().join("tests/fuzz-corpus");
    for (reader, want) in [("scenario", 0..=1), ("msh", 0..=0), ("model-io", 1..=1)] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(corpus.join(reader))
            .unwrap_or_else(|e| panic!("tests/fuzz-corpus/{reader}: {e}"))
            .map(|e| e.expect("a directory entry").path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        assert!(files.len() >= 3, "tests/fuzz-corpus/{reader} holds only {} files", files.len());
        for path in files {
            let text = String::from_utf8_lossy(&std::fs::read(&path).expect("read a corpus file")).into_owned();
            let name = format!("corpus-{reader}");
            let outcome = if reader == "scenario" { check_scenario(&name, &text) } else { check_msh(&name, &text) };
            match outcome {
                Ok(o) => assert!(
                    want.contains(&o),
                    "{}: outcome {o} ({}), expected {want:?}",
                    path.display(),
                    if reader == "scenario" { SCENARIO_LABELS[o] } else { MSH_LABELS[o] }
                ),
                Err(e) => panic!("{}: {e}", path.display()),
            }
        }
    }
}
