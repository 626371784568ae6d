//! Serialising a parsed scenario writes what the file format accepts: parsing it again gives the
//! same scenario, for every shipped scene.

mod common;

use scenario::{Scenario, parse};
use serde_json::{Value, json};

fn round_trip(name: &str, text: &str) -> (Scenario, Value) {
    let s = parse(text).unwrap_or_else(|e| panic!("{name}: {e}"));
    let v = serde_json::to_value(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
    let back =
        parse(&v.to_string()).unwrap_or_else(|e| panic!("{name}: the written scenario does not parse: {e}\n{v}"));
    assert_eq!(back, s, "{name}: the written scenario parses to another one");
    assert_eq!(serde_json::to_value(&back).unwrap(), v, "{name}: writing is not stable");
    (s, v)
}

#[test]
fn every_shipped_scenario_round_trips() {
    for (name, text) in common::shipped() {
        round_trip(&name, &text);
    }
}

#[test]
fn the_written_form_is_the_file_format() {
    let read = |p: &str| std::fs::read_to_string(common::root().join(p)).unwrap();
    let (_, v) = round_trip("impact", &read("pipelines/impact/impact.json"));
    assert_eq!(v["dynamic"]["dt"], json!("auto"));
    assert!(v["bodies"][0]["mesh_size"].is_f64(), "a uniform size is a number");
    assert_eq!(v["materials"]["rock"]["intra"], json!({"E": 6e10, "beta": 1.002}), "`E` under its file name");
    assert_eq!(v["materials"]["flyer"]["intra"], json!({"E": 6e10, "beta": null}), "a null beta is kept");
    assert_eq!(
        v["materials"]["rock"]["inter"],
        json!({"E": 4e10, "B": 1.0001, "compression_cap": 1.0, "failure_factor": 10.0}),
        "the defaults are written out"
    );
    assert!(v["materials"]["flyer"].get("inter").is_none(), "no inter law, no key");
    let (_, v) = round_trip("static-nonlinear", &read("tests/scenes/static-nonlinear.json"));
    let rock = &v["materials"]["rock"];
    assert_eq!(rock["intra"].get("beta"), Some(&Value::Null), "a null beta is written: the key is required");
    assert_eq!(rock["inter"].get("compression_cap"), Some(&Value::Null), "no cap is written as null, not left out");
    assert!(v.get("static").is_some() && v.get("statics").is_none(), "the static stage under `static`");
    assert!(v.get("dynamic").is_none() && v.get("excavation").is_none(), "absent stages stay absent");
    assert_eq!(v["boundary"][0], json!({"body": "plate", "side": "xmin", "fix": ["x"]}));
    assert_eq!(v["bodies"][0]["blocks"], json!({"count": 12, "seed": 5, "relax": 0}));
    // A fixed step is a number, and a size field an object.
    let (_, v) = round_trip("layers", &read("tests/scenes/layers.json"));
    assert_eq!(v["dynamic"]["dt"], json!(1e-6));
    let (_, v) = round_trip("field-excavation", &read("tests/scenes/field-excavation.json"));
    assert_eq!(
        v["bodies"][0]["mesh_size"],
        json!({"near": 0.001, "far": 0.004, "from": 0.005, "to": 0.04, "around": ["excavation"]})
    );
}
