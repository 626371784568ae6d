//! Golden files of solve-static on a small scene (tests/scenes/static-small.json): 4 blocks,
//! gravity, a pressure, two load steps. The goldens are data/golden/solve-static/static.msh
//! and static.json; regenerate them with
//!
//!     UPDATE_GOLDENS=1 cargo test --release -p solve-static --test golden
//!
//! and review the change with `git diff data/golden`.
//!
//! static.json is compared without its times (keys ending in `seconds`), which differ from
//! run to run. static.msh is compared byte for byte; should the bytes differ, the test says
//! where and still passes when every number is within 1e-9 of its field's largest magnitude
//! (and the structure is identical): faer picks its SIMD kernels by CPU at run time, so the
//! last bits of a solve may differ between machines, and a tolerance of 1e-9 is far below
//! any change of the physics (the Newton tolerance of the scene is 1e-10 of the load) and
//! far above round-off.

mod common;
use common::*;

fn strip_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !k.ends_with("seconds"));
            m.values_mut().for_each(strip_times);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

fn first_difference(a: &str, b: &str) -> String {
    let line = a.lines().zip(b.lines()).position(|(x, y)| x != y).unwrap_or(a.lines().count().min(b.lines().count()));
    format!(
        "line {}:\n  got:  {}\n  want: {}",
        line + 1,
        a.lines().nth(line).unwrap_or("<end of file>"),
        b.lines().nth(line).unwrap_or("<end of file>")
    )
}

fn close_meshes(got: &msh::Mesh, want: &msh::Mesh) -> Result<(), String> {
    let shape = |m: &msh::Mesh| (m.nodes.len(), m.elements.len(), m.node_data.len(), m.element_data.len());
    if shape(got) != shape(want) || got.elements != want.elements || got.physical_names != want.physical_names {
        return Err("the mesh structure differs".into());
    }
    for (a, b) in got.nodes.iter().zip(&want.nodes) {
        if a.tag != b.tag || a.xyz != b.xyz {
            return Err(format!("node {} differs", a.tag));
        }
    }
    for (a, b) in got.node_data.iter().chain(&got.element_data).zip(want.node_data.iter().chain(&want.element_data)) {
        if a.name != b.name || a.tags != b.tags || a.components != b.components || a.values.len() != b.values.len() {
            return Err(format!("field {} differs in shape", a.name));
        }
        let scale = b.values.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
        if let Some((i, (x, y))) =
            a.values.iter().zip(&b.values).enumerate().find(|(_, (x, y))| (*x - *y).abs() > 1e-9 * scale)
        {
            return Err(format!("field {} value {i}: {x:e} against {y:e} (scale {scale:e})", a.name));
        }
    }
    Ok(())
}

#[test]
fn solve_static_matches_its_goldens() {
    let run = solve(&scene_json("static-small.json"), "golden");
    let golden = root().join("data/golden/solve-static");
    let msh_got = std::fs::read_to_string(&run.output).unwrap();
    let mut json_got = run.json();
    strip_times(&mut json_got);
    let json_got = serde_json::to_string_pretty(&json_got).unwrap() + "\n";
    if std::env::var_os("UPDATE_GOLDENS").is_some() {
        std::fs::create_dir_all(&golden).unwrap();
        std::fs::write(golden.join("static.msh"), &msh_got).unwrap();
        std::fs::write(golden.join("static.json"), &json_got).unwrap();
        return;
    }
    let read = |name: &str| {
        std::fs::read_to_string(golden.join(name)).unwrap_or_else(|_| {
            panic!(
                "{} is missing: run UPDATE_GOLDENS=1 cargo test --release -p solve-static --test golden",
                golden.join(name).display()
            )
        })
    };
    let (msh_want, json_want) = (read("static.msh"), read("static.json"));
    if msh_got != msh_want {
        let diff = first_difference(&msh_got, &msh_want);
        let got = msh::read(&msh_got).unwrap();
        let want = msh::read(&msh_want).unwrap();
        if let Err(e) = close_meshes(&got, &want) {
            panic!(
                "static.msh differs from the golden at {diff}\n{e}\n(if intended: UPDATE_GOLDENS=1, then review `git diff data/golden`)"
            );
        }
        eprintln!("static.msh differs from the golden in its last digits only (within 1e-9), at {diff}");
    }
    if json_got != json_want {
        // Residuals at round-off level may differ with the bytes of the solve: compare the
        // structure and the numbers with the same tolerance, relative to each number's size
        // where the number is not a residual.
        let (a, b): (serde_json::Value, serde_json::Value) =
            (serde_json::from_str(&json_got).unwrap(), serde_json::from_str(&json_want).unwrap());
        if let Err(e) = close_json(&a, &b, "") {
            panic!(
                "static.json differs from the golden at {}\n{e}\n(if intended: UPDATE_GOLDENS=1, then review `git diff data/golden`)",
                first_difference(&json_got, &json_want)
            );
        }
    }
}

/// Equal structure, equal strings and integers; floats within 1e-9 relative (1e-9 N
/// absolute near zero), except where round-off decides: relative residuals must agree to
/// 1e-6 above 1e-9 of the load and not at all below it (the floor the solve reaches depends on
/// its last bits); absolute residuals and the imbalance (N) follow from those and are skipped.
fn close_json(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Result<(), String> {
    use serde_json::Value::*;
    match (a, b) {
        (Object(x), Object(y)) => {
            if x.keys().ne(y.keys()) {
                return Err(format!("{path}: keys differ"));
            }
            x.iter().try_for_each(|(k, v)| close_json(v, &y[k], &format!("{path}.{k}")))
        }
        (Array(x), Array(y)) => {
            if x.len() != y.len() {
                return Err(format!("{path}: {} entries against {}", x.len(), y.len()));
            }
            x.iter().zip(y).enumerate().try_for_each(|(i, (v, w))| close_json(v, w, &format!("{path}[{i}]")))
        }
        (Number(x), Number(y)) if x.is_f64() || y.is_f64() => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let big = x.abs().max(y.abs());
            let ok = if path.contains(".relative_residuals[") || path.ends_with(".balance") {
                big < 1e-9 || (x - y).abs() <= 1e-6 * big
            } else if path.contains(".residuals[") || path.ends_with(".imbalance") {
                true
            } else {
                (x - y).abs() <= 1e-9 * big.max(1.0)
            };
            if ok { Ok(()) } else { Err(format!("{path}: {x:e} against {y:e}")) }
        }
        _ if a == b => Ok(()),
        _ => Err(format!("{path}: {a} against {b}")),
    }
}
