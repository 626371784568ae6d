//! The study (`make study`) on its quick plan: the same sweeps on small, short runs. Every
//! section must be written with its tables and plots, every run must succeed except the
//! uncapped exponential (which has no stable step: it must stop with the watchdog's reason),
//! and the closed-form checks must already be near their targets on these coarse meshes.

use chain_tests::*;
use std::process::Command;

#[test]
fn the_quick_study_writes_every_section_with_measured_numbers() {
    let out = scratch("study-quick");
    let bins = bin("dvib-study").parent().unwrap().to_path_buf();
    let r = Command::new(bin("dvib-study"))
        .args(["--quick", "--threads", "2"])
        .arg("--out")
        .arg(&out)
        .arg("--bins")
        .arg(&bins)
        .arg("--root")
        .arg(root())
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for heading in [
        "The cheapest settings within 5 %",
        "1. Mesh size against the closed forms",
        "2. The impact scene against mesh size and Voronoi seed",
        "3. Time step",
        "4. The compression cap",
        "5. inter_block_rule",
        "6. The tunnel scene",
        "7. Size fields",
        "8. Features a scene does not use",
    ] {
        assert!(md.contains(heading), "section '{heading}' missing");
    }
    // Failed runs: only the pure exponential, stopped by the watchdog with its reason.
    for line in md.lines().filter(|l| l.contains("failed:")) {
        assert!(line.starts_with("| none |") && line.contains("unbounded"), "a run failed: {line}");
    }
    for png in [
        "closed-forms-vs-bonds.png",
        "closed-forms-vs-time.png",
        "dt-energy-vs-time.png",
        "impact-fast-fragments-vs-bonds.png",
        "tunnel-sag-vs-time.png",
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap_or_else(|_| panic!("{png} missing"));
        assert_eq!(&bytes[1..4], b"PNG", "{png}");
        assert!(md.contains(&format!("]({png})")), "{png} not linked");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    // Coarse meshes (5 to 20 cells across): the lattice is within a few percent of the
    // continuum already; the full study shows the convergence.
    for c in v["closed_forms"].as_array().unwrap() {
        match c["check"].as_str().unwrap() {
            "patch" => {
                assert!((c["E_ratio"].as_f64().unwrap() - 1.0).abs() < 0.05, "{c}");
                assert!((c["nu"].as_f64().unwrap() - 1.0 / 3.0).abs() < 0.05, "{c}");
            }
            "wave" => assert!((c["c"].as_f64().unwrap() / c["c0"].as_f64().unwrap() - 1.0).abs() < 0.03, "{c}"),
            "kirsch" => assert!(
                c["crown"].as_f64().unwrap().abs() < 0.15 && c["springline"].as_f64().unwrap().abs() < 0.15,
                "{c}"
            ),
            other => panic!("unknown check {other}"),
        }
    }
    // Section 8: one body without blocks has no inter bond and no contact search; every
    // pipeline runs solve-static exactly when its scene has initial loads.
    let unused = v["unused_features"].as_array().unwrap();
    assert_eq!(unused[0]["inter"], 0);
    assert_eq!(unused[0]["contact_active"], false);
    assert_eq!(unused[1]["contact_active"], true);
    for s in unused.iter().filter(|s| s["scene"].is_string()) {
        assert_eq!(s["initial_loads"], s["static_stage"], "{s}");
    }
    assert!(v["choices"].as_array().is_some_and(|c| !c.is_empty()));
}
