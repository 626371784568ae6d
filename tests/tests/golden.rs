//! Golden files per stage on a small scene (tests/scenes/small.json). Regenerate them with
//! `make goldens` (UPDATE_GOLDENS=1) and review the change with `git diff data/golden`.

use chain_tests::*;
use std::path::Path;

fn compare(produced: &Path, golden: &Path) {
    let got = std::fs::read_to_string(produced).expect("stage output");
    if std::env::var_os("UPDATE_GOLDENS").is_some() {
        std::fs::create_dir_all(golden.parent().unwrap()).unwrap();
        std::fs::write(golden, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(golden)
        .unwrap_or_else(|_| panic!("{} is missing: run `make goldens`", golden.display()));
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(got.lines().count().min(want.lines().count()));
        panic!(
            "{} differs from {} at line {}:\n  got:  {}\n  want: {}\n(if the change is intended: `make goldens`, then review `git diff data/golden`)",
            produced.display(),
            golden.display(),
            line + 1,
            got.lines().nth(line).unwrap_or("<end of file>"),
            want.lines().nth(line).unwrap_or("<end of file>"),
        );
    }
}

#[test]
fn geometry_stages_match_their_goldens() {
    let dir = scratch("golden-small");
    let c = geometry_chain(&root().join("tests/scenes/small.json"), &dir);
    let golden = root().join("data/golden/small");
    compare(&c.blocks, &golden.join("blocks.json"));
    compare(&c.mesh.with_extension("geo"), &golden.join("mesh.geo"));
    compare(&c.mesh, &golden.join("mesh.msh"));
    compare(&c.model, &golden.join("model.msh"));
    compare(&c.model.with_extension("json"), &golden.join("model.json"));
}

#[test]
fn solve_dynamic_matches_its_golden() {
    // The small impact at 100 m/s: contact, failed inter-block and broken intra-block bonds
    // within a few hundred steps.
    let dir = scratch("golden-small-impact");
    let c = geometry_chain(&root().join("tests/scenes/small-impact.json"), &dir);
    let out = dir.join("dynamic.msh");
    run_ok("solve-dynamic", &[&c.scenario, &c.model, Path::new("-o"), &out, Path::new("--threads"), Path::new("1")]);
    let golden = root().join("data/golden/small-impact");
    compare(&out, &golden.join("dynamic.msh"));
    // dynamic.json holds wall time and speed: compare everything else.
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap()).unwrap();
    for k in chain_tests::DYNAMIC_TIMINGS {
        summary.as_object_mut().unwrap().remove(*k);
    }
    let stable = dir.join("dynamic-stable.json");
    std::fs::write(&stable, serde_json::to_string_pretty(&summary).unwrap() + "\n").unwrap();
    compare(&stable, &golden.join("dynamic.json"));
}

#[test]
fn stages_are_deterministic() {
    let a = geometry_chain(&root().join("tests/scenes/layers.json"), &scratch("determinism-a"));
    let b = geometry_chain(&root().join("tests/scenes/layers.json"), &scratch("determinism-b"));
    for (x, y) in [(&a.blocks, &b.blocks), (&a.mesh, &b.mesh), (&a.model, &b.model)] {
        assert_eq!(std::fs::read(x).unwrap(), std::fs::read(y).unwrap(), "{} differs between runs", x.display());
    }
}
