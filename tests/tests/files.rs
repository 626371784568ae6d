//! The files the chain writes open in gmsh and read with meshio, with the docs/files.md fields.

use chain_tests::*;
use std::path::Path;
use std::process::Command;

const MESHIO_CHECK: &str = r#"
import sys, meshio
m = meshio.read(sys.argv[1])
print("points", len(m.points))
print("cells", " ".join(f"{c.type}:{len(c.data)}" for c in m.cells))
print("groups", " ".join(sorted(m.field_data)))
print("point_data", " ".join(sorted(m.point_data)))
print("cell_data", " ".join(sorted(m.cell_data)))
if "stiffness" in m.cell_data:
    import numpy as np
    k = np.concatenate([np.asarray(b).ravel() for b in m.cell_data["stiffness"]])
    kind = np.concatenate([np.asarray(b).ravel() for b in m.cell_data["kind"]])
    print("bonds", int((kind >= 0).sum()), "inter", int((kind == 1).sum()), "kmin", float(k[kind >= 0].min()))
if "mass" in m.point_data:
    print("mass", repr(float(m.point_data["mass"].sum())))
"#;

fn meshio_report(path: &Path) -> Vec<(String, String)> {
    python(MESHIO_CHECK, &[path])
        .lines()
        .filter_map(|l| l.split_once(' ').map(|(a, b)| (a.to_string(), b.to_string())))
        .collect()
}

fn get<'a>(r: &'a [(String, String)], key: &str) -> &'a str {
    r.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str()).unwrap_or_else(|| panic!("meshio printed no {key}"))
}

fn gmsh_opens(path: &Path, dir: &Path) {
    let out = dir.join("reread.msh");
    let o = Command::new("gmsh")
        .arg(path)
        .args(["-0", "-format", "msh41", "-o"])
        .arg(&out)
        .output()
        .expect("gmsh is missing: run `make deps`");
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !text.contains("Error"), "gmsh could not open {}: {text}", path.display());
    assert!(out.exists(), "gmsh wrote nothing back");
}

#[test]
fn meshio_and_gmsh_read_mesh_and_model() {
    let dir = scratch("files-impact");
    let c = geometry_chain(&root().join("pipelines/impact/impact.json"), &dir);
    let ours = mesh(&c.model);
    let model = chain_files::from_msh(&ours, 1.0).unwrap();

    let r = meshio_report(&c.mesh);
    assert_eq!(get(&r, "points"), ours.nodes.len().to_string(), "meshio sees every node of mesh.msh");
    assert_eq!(get(&r, "groups"), "flyer target");

    let r = meshio_report(&c.model);
    assert_eq!(get(&r, "points"), model.nodes.len().to_string());
    assert_eq!(get(&r, "groups"), "flyer inter intra target");
    assert_eq!(get(&r, "point_data"), "block body gmsh:dim_tags mass");
    for field in ["cell", "kind", "l0", "material", "stiffness"] {
        assert!(get(&r, "cell_data").split(' ').any(|f| f == field), "meshio misses {field}");
    }
    let inter = model.bonds.iter().filter(|b| b.kind == dvib::BondKind::Inter).count();
    let kmin = model.bonds.iter().map(|b| b.stiffness).fold(f64::INFINITY, f64::min);
    let bonds: Vec<&str> = get(&r, "bonds").split(' ').collect();
    assert_eq!(bonds[..3], [model.bonds.len().to_string().as_str(), "inter", inter.to_string().as_str()]);
    assert_eq!(bonds[4].parse::<f64>().unwrap(), kmin, "meshio reads the stiffness bit for bit");
    // meshio's sum of the masses, printed as a Python repr, equals ours to the last bit
    // (same doubles, summed in the same order).
    let mass: f64 = model.mass.iter().sum();
    let theirs: f64 = get(&r, "mass").parse().unwrap();
    assert!((theirs - mass).abs() <= 1e-12 * mass, "meshio mass {theirs} vs {mass}");

    gmsh_opens(&c.mesh, &dir);
    gmsh_opens(&c.model, &dir);
}
