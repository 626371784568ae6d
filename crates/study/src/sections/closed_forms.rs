//! Section 1: mesh size against the closed forms (patch test, bar wave speed, Kirsch hoop
//! stress), with the error against model size and wall time.

use super::common::{failed_row, tag};
use super::plan::Plan;
use crate::measure;
use crate::report::{Report, pct, sig};
use crate::runner::{Runner, Stages};
use crate::scenes;
use anyhow::Result;
use pictures::trade::Series;
use serde_json::{Value, json};

pub fn closed_forms(r: &Runner, plan: &Plan, rep: &mut Report) -> Result<()> {
    rep.heading("1. Mesh size against the closed forms");
    rep.para(
        "Each size is about 1/sqrt(2) of the last. Patch test: a 0.1 m plate, plane stress, rollers on two sides, 10 MPa on the \
         third; E_eff and nu_eff from the mean displacements of the loaded side and the top (target E and 1/3). Wave speed: a \
         0.2 m x 0.02 m strip, rollers at one end, a 1 MPa step on the other; c = 4 L / period of the free end (target \
         sqrt(E / rho) = 5000 m/s). Kirsch: a quarter plate 1 m with a 0.1 m hole, far field -10 / -7.5 MPa; hoop stress \
         averaged over the wall cells within 15 degrees of each axis (target -22.5 MPa at the crown, -12.5 MPa at the \
         springline). Cost: wall time of all stages (geometry, classify, solve) and the solve alone; bonds from model.json.",
    );
    let mut rows = Vec::new();
    let (mut s_e, mut s_nu, mut s_c, mut s_kc, mut s_ks) = (vec![], vec![], vec![], vec![], vec![]);
    let (mut t_e, mut t_c, mut t_k) = (vec![], vec![], vec![]);
    let mut data = Vec::new();
    let header = ["check", "h (mm)", "bonds", "error", "second error", "solve (s)", "all stages (s)", "peak (MB)"];
    for &h in &plan.patch_sizes {
        let run = r.run(&format!("patch-{}", tag(h)), &scenes::patch(h), Stages::STATIC)?;
        let lead = vec!["patch E, nu".into(), sig(Some(h * 1e3), 3)];
        if !run.ok() {
            rows.push(failed_row(&run, lead, header.len()));
            continue;
        }
        let (e, nu) = measure::patch(
            &run.msh("static.msh")?,
            (scenes::PATCH_SIZE, scenes::PATCH_SIZE),
            scenes::PATCH_PRESSURE,
            scenes::E,
        )?;
        let b = run.bonds().unwrap_or(f64::NAN);
        let (ee, en) = (e - 1.0, nu - 1.0 / 3.0);
        s_e.push((b, ee.abs()));
        s_nu.push((b, en.abs() * 3.0));
        t_e.push((run.total_seconds(), ee.abs()));
        rows.push(vec![
            "patch E, nu".into(),
            sig(Some(h * 1e3), 3),
            sig(Some(b), 6),
            format!("E {}", pct(Some(ee))),
            format!("nu {:+.4}", en),
            sig(run.seconds.get("solve-static").copied(), 3),
            sig(Some(run.total_seconds()), 3),
            sig(run.peak(), 3),
        ]);
        data.push(json!({"check": "patch", "h": h, "bonds": b, "E_ratio": e, "nu": nu, "seconds": run.seconds, "peak_mb": run.peak_mb}));
    }
    let c0 = (scenes::E / scenes::RHO).sqrt();
    for &h in &plan.bar_sizes {
        let run = r.run(&format!("bar-{}", tag(h)), &scenes::bar(h), Stages::DYNAMIC)?;
        let lead = vec!["wave speed".into(), sig(Some(h * 1e3), 3)];
        if !run.ok() {
            rows.push(failed_row(&run, lead, header.len()));
            continue;
        }
        let (c, periods) =
            measure::wave_speed(&run.msh("dynamic.msh")?, scenes::BAR_LENGTH, scenes::BAR_PRESSURE, scenes::E)?;
        let b = run.bonds().unwrap_or(f64::NAN);
        let err = c / c0 - 1.0;
        s_c.push((b, err.abs()));
        t_c.push((run.total_seconds(), err.abs()));
        rows.push(vec![
            "wave speed".into(),
            sig(Some(h * 1e3), 3),
            sig(Some(b), 6),
            format!("c {}", pct(Some(err))),
            format!("{periods} periods"),
            sig(run.seconds.get("solve-dynamic").copied(), 3),
            sig(Some(run.total_seconds()), 3),
            sig(run.peak(), 3),
        ]);
        data.push(json!({"check": "wave", "h": h, "bonds": b, "c": c, "c0": c0, "seconds": run.seconds, "peak_mb": run.peak_mb}));
    }
    for &n in &plan.kirsch_arcs {
        let h = scenes::kirsch_h(n);
        let run = r.run(&format!("kirsch-{n}"), &scenes::kirsch(n), Stages::STATIC)?;
        let lead = vec!["Kirsch crown, springline".into(), sig(Some(h * 1e3), 3)];
        if !run.ok() {
            rows.push(failed_row(&run, lead, header.len()));
            continue;
        }
        let (crown, spring) = measure::kirsch(&run.msh("static.msh")?, scenes::KIRSCH_A, h, scenes::KIRSCH_FAR)?;
        let b = run.bonds().unwrap_or(f64::NAN);
        s_kc.push((b, crown.abs()));
        s_ks.push((b, spring.abs()));
        t_k.push((run.total_seconds(), crown.abs().max(spring.abs())));
        rows.push(vec![
            format!("Kirsch ({n} segments)"),
            sig(Some(h * 1e3), 3),
            sig(Some(b), 6),
            format!("crown {}", pct(Some(crown))),
            format!("springline {}", pct(Some(spring))),
            sig(run.seconds.get("solve-static").copied(), 3),
            sig(Some(run.total_seconds()), 3),
            sig(run.peak(), 3),
        ]);
        data.push(json!({"check": "kirsch", "segments": n, "h": h, "bonds": b, "crown": crown, "springline": spring, "seconds": run.seconds, "peak_mb": run.peak_mb}));
    }
    rep.table(&header, &rows);
    let s = |label: &str, points: Vec<(f64, f64)>| Series { label: label.into(), points };
    rep.plot(
        "closed-forms-vs-bonds.png",
        "Error against the closed forms vs model size",
        ("bonds", true),
        ("|relative error|", true),
        vec![
            s("patch E", s_e),
            s("patch nu", s_nu),
            s("wave speed", s_c),
            s("Kirsch crown", s_kc),
            s("Kirsch springline", s_ks),
        ],
    );
    rep.plot(
        "closed-forms-vs-time.png",
        "Error against the closed forms vs wall time (all stages)",
        ("wall time (s)", true),
        ("|relative error|", true),
        vec![s("patch E", t_e), s("wave speed", t_c), s("Kirsch (larger of crown, springline)", t_k)],
    );
    rep.data.insert("closed_forms".into(), Value::Array(data));
    Ok(())
}
