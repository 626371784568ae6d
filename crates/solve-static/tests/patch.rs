//! Patch test (docs/physics.md, section 7): an unstructured plate (gmsh triangles) under uniaxial
//! pressure on xmax, rollers on xmin (x) and ymin (y), linear elastic bonds. The measured
//! modulus and Poisson's ratio must be the calibrated ones: E within 3 % and nu within 0.03
//! of 1/3 (plane stress) and 1/4 (plane strain).
//!
//! Strains are the mean displacements of the loaded sides over the plate's size (the plate's
//! global response, as a testing machine measures it). In plane strain the in-plane response
//! is that of a 2D solid with E' = E / (1 - nu^2) and nu' = nu / (1 - nu): the test inverts
//! these. Tolerances: an unstructured pair lattice is not exactly affine under uniform stress
//! (the nodes relax non-affinely, the boundary rows have fewer bonds), which moves E by about
//! 1 % on this 21 x 21-node plate; 3 % and 0.03 leave room for a different mesh of the same
//! density, while a wrong lambda (3 vs 3.2: 6.7 %), a missing geometric term or a wrong
//! pressure lumping fails.

mod common;
use common::*;

/// (E_eff / E, nu_eff) of a patch scene, in the 3D sense (plane strain converted back).
fn measure(name: &str) -> (f64, f64) {
    let s = scene_json(name);
    let run = solve(&s, name);
    let m = run.state();
    let x = positions(&m);
    let u = displacements(&m);
    let (lx, ly) = (0.1, 0.1);
    let mean = |pick: &dyn Fn(&math::Point) -> bool, c: usize| {
        let v: Vec<f64> = x.iter().zip(&u).filter(|(p, _)| pick(p)).map(|(_, d)| d[c]).collect();
        assert!(v.len() > 5, "too few nodes on the side");
        v.iter().sum::<f64>() / v.len() as f64
    };
    let exx = mean(&|p| (p[0] - lx).abs() < 1e-9, 0) / lx;
    let eyy = mean(&|p| (p[1] - ly).abs() < 1e-9, 1) / ly;
    let sigma = -s["boundary"][2]["pressure"].as_f64().unwrap();
    let e = s["materials"]["rock"]["intra"]["E"].as_f64().unwrap();
    let (e2d, nu2d) = (sigma / exx, -eyy / exx);
    let (e_eff, nu_eff) = if s["plane"] == "strain" {
        let nu = nu2d / (1.0 + nu2d);
        (e2d * (1.0 - nu * nu), nu)
    } else {
        (e2d, nu2d)
    };
    eprintln!(
        "{name}: exx {exx:.4e}, eyy {eyy:.4e}; E_eff / E = {:.4}, nu_eff = {nu_eff:.4} (2D: E' / E = {:.4}, nu' = {nu2d:.4})",
        e_eff / e,
        e2d / e
    );
    (e_eff / e, nu_eff)
}

#[test]
fn plane_stress_gives_e_and_one_third() {
    let (e, nu) = measure("static-patch-stress.json");
    assert!((e - 1.0).abs() <= 0.03, "E_eff / E = {e}");
    assert!((nu - 1.0 / 3.0).abs() <= 0.03, "nu_eff = {nu}");
}

#[test]
fn plane_strain_gives_e_and_one_quarter() {
    let (e, nu) = measure("static-patch-strain.json");
    assert!((e - 1.0).abs() <= 0.03, "E_eff / E = {e}");
    assert!((nu - 0.25).abs() <= 0.03, "nu_eff = {nu}");
}
