//! lab-report's measurement: the run's records read, the test's numbers and curve computed
//! (the `lab` library), lab.json and the PNG written.

use clap::ValueEnum;
use lab::{Record, Specimen};
use pictures::trade::{Axis, Series, render_curves};
use scenario::Scenario;
use serde_json::{Value, json};
use stage::StageError;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Test {
    /// Direct tension: strength and Young's modulus.
    Tension,
    /// Notched strip pulled apart: the fracture energy.
    Notch,
    /// Disc between two platens: the indirect tensile strength.
    Brazilian,
    /// Uniaxial compression: the compressive strength (UCS) and Young's modulus.
    Ucs,
}

/// What lab-report is asked (its arguments).
pub struct Request {
    pub test: Test,
    pub scenario: PathBuf,
    pub dynamic: PathBuf,
    pub output: PathBuf,
    pub load: String,
    pub support: String,
    pub ligament: Option<f64>,
    pub quiet: bool,
}

/// The unit axis of the load: the direction of its boundary entry's velocity.
fn load_axis(s: &Scenario, load: &str) -> Result<([f64; 2], String), String> {
    let b = s
        .boundary
        .iter()
        .find(|b| b.name.as_deref() == Some(load))
        .ok_or_else(|| format!("boundary: no entry is named '{load}'"))?;
    let v =
        b.velocity.ok_or_else(|| format!("boundary '{load}' has no velocity: the load must be a velocity boundary"))?;
    let v = [v[0].unwrap_or(0.0), v[1].unwrap_or(0.0)];
    let n = v[0].hypot(v[1]);
    if !(n > 0.0) {
        return Err(format!("boundary '{load}' has a zero velocity"));
    }
    Ok(([v[0] / n, v[1] / n], b.body.clone()))
}

/// Half the arc (rad) over which boundary `load` presses on a disc of `diameter`: from its
/// region's width across the axis (a chord), 0 (a point) for a side.
fn loaded_half_angle(s: &Scenario, load: &str, axis: [f64; 2], diameter: f64) -> f64 {
    let Some(region) = s.boundary.iter().find(|b| b.name.as_deref() == Some(load)).and_then(|b| b.region.as_ref())
    else {
        return 0.0;
    };
    let across = region.iter().map(|p| -p[0] * axis[1] + p[1] * axis[0]);
    let (lo, hi) = across.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
    ((hi - lo) / diameter).clamp(0.0, 1.0).asin()
}

/// The extent of `body` along `direction` (m).
fn extent(s: &Scenario, body: &str, direction: [f64; 2]) -> Result<f64, String> {
    let b = s.bodies.iter().find(|b| b.name == body).ok_or_else(|| format!("no body is named '{body}'"))?;
    let proj = b.polygon.iter().map(|p| p[0] * direction[0] + p[1] * direction[1]);
    let (lo, hi) = proj.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
    Ok(hi - lo)
}

fn number(v: &Value, key: &str) -> Result<f64, String> {
    v.get(key).and_then(Value::as_f64).ok_or_else(|| format!("a history record has no number `{key}`"))
}

/// `v` as a pair of numbers, or an error naming `what`.
fn array2(v: Option<&Value>, what: &str) -> Result<[f64; 2], String> {
    let v = v.ok_or_else(|| format!("no `{what}`: is the boundary named in the scenario?"))?;
    match v.as_array().map(Vec::as_slice) {
        Some([a, b]) => match (a.as_f64(), b.as_f64()) {
            (Some(a), Some(b)) => Ok([a, b]),
            _ => Err(format!("`{what}` is not a pair of numbers")),
        },
        _ => Err(format!("`{what}` is not a pair of numbers")),
    }
}

fn pair(v: &Value, group: &str, name: &str) -> Result<[f64; 2], String> {
    array2(v.get(group).and_then(|g| g.get(name)), &format!("history[].{group}.{name}"))
}

/// The records and the two boundaries' centroids of a dynamic.json.
fn read_run(summary: &Value, load: &str, support: &str) -> Result<(Vec<Record>, [[f64; 2]; 2]), String> {
    let history = summary.get("history").and_then(Value::as_array).ok_or("no `history` array")?;
    let records = history
        .iter()
        .map(|r| {
            Ok(Record {
                time: number(r, "time")?,
                load_force: pair(r, "reactions", load)?,
                load_displacement: pair(r, "boundary_displacement", load)?,
                support_displacement: pair(r, "boundary_displacement", support)?,
                fracture: number(r, "fracture")?,
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let centroid = |name: &str| {
        let c = summary.get("boundaries").and_then(|b| b.get(name)).and_then(|b| b.get("centroid"));
        array2(c, &format!("boundaries.{name}.centroid"))
    };
    Ok((records, [centroid(load)?, centroid(support)?]))
}

pub fn run(args: Request) -> Result<(), StageError> {
    let png_path = args.output.with_extension("png");
    let (scenario, dynamic) = (&args.scenario, &args.dynamic);
    stage::check_outputs(&[scenario, dynamic], &[args.output.clone(), png_path.clone()])?;
    let s = stage::read_scenario(scenario)?;
    let scenario_err = |m: String| StageError::input(scenario, m);
    let dyn_err = |m: String| StageError::input(dynamic, m);
    let summary: Value =
        serde_json::from_str(&stage::read_text(dynamic)?).map_err(|e| dyn_err(format!("not JSON: {e}")))?;
    let (axis, body) = load_axis(&s, &args.load).map_err(scenario_err)?;
    let width = extent(&s, &body, [-axis[1], axis[0]]).map_err(scenario_err)?;
    let (records, [c_load, c_support]) = read_run(&summary, &args.load, &args.support).map_err(dyn_err)?;
    let gauge = ((c_load[0] - c_support[0]) * axis[0] + (c_load[1] - c_support[1]) * axis[1]).abs();
    let material = s.bodies.iter().find(|b| b.name == body).and_then(|b| s.materials.get(&b.material));
    let intra = material.map(|m| &m.intra);
    let (e_in, strength_in, energy_in) =
        (intra.map(|i| i.e), intra.and_then(|i| i.tensile_strength), intra.and_then(|i| i.fracture_energy));
    let ratio = |measured: f64, input: Option<f64>| input.map(|i| measured / i);
    let png_name = png_path.file_name().map(|n| n.to_string_lossy().into_owned());
    let (report, png) = match args.test {
        Test::Tension | Test::Ucs => {
            // Along the load's own direction a compression test is a tension test of the other
            // sign: the same curve, peak and slope.
            let specimen = Specimen { axis, gauge, area: width * s.thickness };
            let curve = lab::stress_strain(&records, &specimen);
            let t = lab::tension(&curve).map_err(|e| dyn_err(e.to_string()))?;
            let compression = matches!(args.test, Test::Ucs);
            let measured: Vec<(f64, f64)> =
                curve.strain.iter().zip(&curve.stress).map(|(&e, &s)| (e, s / 1e6)).collect();
            let mut series = vec![Series { label: "measured".into(), points: measured }];
            if let (Some(e), Some(st), false) = (e_in, strength_in, compression) {
                series.push(Series {
                    label: "input E up to the input strength".into(),
                    points: vec![(0.0, 0.0), (st / e, st / 1e6)],
                });
            }
            let png = render_curves(
                &format!(
                    "{}: strength {:.3} MPa, E {:.3} GPa",
                    if compression { "uniaxial compression" } else { "direct tension" },
                    t.strength / 1e6,
                    t.youngs_modulus / 1e9
                ),
                &Axis { label: "strain".into(), log: false },
                &Axis { label: "stress (MPa)".into(), log: false },
                &series,
            );
            let mut report = json!({
                "test": if compression { "ucs" } else { "tension" },
                "scenario": scenario.display().to_string(),
                "gauge": gauge, "area": specimen.area,
                "strength": t.strength, "peak_strain": t.peak_strain, "youngs_modulus": t.youngs_modulus,
                "input": {"E": e_in, "tensile_strength": strength_in},
                "youngs_modulus_ratio": ratio(t.youngs_modulus, e_in),
                "curve": png_name,
            });
            // The compressive strength over the tensile one: about 10 to 20 for rock, which
            // bonded-particle models are known to underpredict (docs/lab.md).
            let key = if compression { "ucs_over_tensile_strength" } else { "strength_ratio" };
            report[key] = ratio(t.strength, strength_in).into();
            (report, png)
        }
        Test::Notch => {
            let ligament = args
                .ligament
                .filter(|l| l.is_finite() && *l > 0.0)
                .ok_or_else(|| StageError::input(scenario, "notch needs --ligament, the uncut width (m), > 0"))?;
            let n = lab::notch(&records, axis, ligament * s.thickness).map_err(|e| dyn_err(e.to_string()))?;
            let curve = load_curve(&records, axis);
            let png = render_curves(
                &format!("notched strip: {:.1} J/m^2 dissipated per ligament area", n.fracture_energy),
                &Axis { label: "opening of the ends (mm)".into(), log: false },
                &Axis { label: "load (kN)".into(), log: false },
                &[Series { label: "measured".into(), points: curve }],
            );
            let report = json!({
                "test": "notch",
                "scenario": scenario.display().to_string(),
                "ligament": ligament, "ligament_area": ligament * s.thickness,
                "peak_force": n.peak_force, "final_force_fraction": n.final_force_fraction,
                "separated": n.final_force_fraction < lab::SEPARATED,
                "dissipated": n.dissipated, "fracture_energy": n.fracture_energy,
                "input": {"fracture_energy": energy_in},
                "fracture_energy_ratio": ratio(n.fracture_energy, energy_in),
                "curve": png_name,
            });
            (report, png)
        }
        Test::Brazilian => {
            let diameter = extent(&s, &body, axis).map_err(scenario_err)?;
            let b = lab::brazilian(&records, axis, diameter, s.thickness).map_err(|e| dyn_err(e.to_string()))?;
            let half_angle = loaded_half_angle(&s, &args.load, axis, diameter);
            let predicted = lab::brazilian_strain_ratio(half_angle, lab::LATTICE_POISSON);
            let measured = ratio(b.tensile_strength, strength_in);
            let png = render_curves(
                &format!("Brazilian disc: sigma_t = 2 P / (pi D t) = {:.3} MPa", b.tensile_strength / 1e6),
                &Axis { label: "platen displacement (mm)".into(), log: false },
                &Axis { label: "load (kN)".into(), log: false },
                &[Series { label: "measured".into(), points: load_curve(&records, axis) }],
            );
            let report = json!({
                "test": "brazilian",
                "scenario": scenario.display().to_string(),
                "diameter": diameter, "thickness": s.thickness,
                "peak_force": b.peak_force, "tensile_strength": b.tensile_strength,
                "input": {"tensile_strength": strength_in},
                "tensile_strength_ratio": measured,
                "loaded_half_angle": half_angle,
                "strain_criterion_ratio": predicted,
                "ratio_to_strain_criterion": measured.map(|m| m / predicted),
                "curve": png_name,
            });
            (report, png)
        }
    };
    let png = png.map_err(|e| StageError::run(format!("the curve: {e}")))?;
    stage::write_bytes_atomic(&png_path, &png)?;
    stage::write_json_atomic(&args.output, &report)?;
    if !args.quiet {
        println!("lab-report: {}", summary_line(&report));
        println!("lab-report: {}", args.output.display());
    }
    Ok(())
}

/// The load (kN) against the load boundary's displacement relative to the support's (mm), along
/// the axis.
fn load_curve(records: &[Record], axis: [f64; 2]) -> Vec<(f64, f64)> {
    let along = |v: [f64; 2]| v[0] * axis[0] + v[1] * axis[1];
    records
        .iter()
        .map(|r| (1e3 * (along(r.load_displacement) - along(r.support_displacement)), along(r.load_force) / 1e3))
        .collect()
}

/// One line of the report's main numbers.
fn summary_line(r: &Value) -> String {
    let f = |k: &str| r.get(k).and_then(Value::as_f64).map_or("-".into(), |x| format!("{x:.4e}"));
    match r["test"].as_str() {
        Some("tension") => format!(
            "strength {} Pa ({} of the input), E {} Pa ({} of the input)",
            f("strength"),
            f("strength_ratio"),
            f("youngs_modulus"),
            f("youngs_modulus_ratio")
        ),
        Some("ucs") => format!(
            "UCS {} Pa ({} times the input tensile strength), E {} Pa ({} of the input)",
            f("strength"),
            f("ucs_over_tensile_strength"),
            f("youngs_modulus"),
            f("youngs_modulus_ratio")
        ),
        Some("brazilian") => format!(
            "sigma_t = 2 P / (pi D t) = {} Pa ({} of the input tensile strength; a strain criterion at the centre \
             predicts {})",
            f("tensile_strength"),
            f("tensile_strength_ratio"),
            f("strain_criterion_ratio")
        ),
        _ => format!(
            "{} J/m^2 dissipated per ligament area ({} of the input), mean load over the last quarter {} of the peak",
            f("fracture_energy"),
            f("fracture_energy_ratio"),
            f("final_force_fraction")
        ),
    }
}
