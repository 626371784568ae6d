//! Equilibrium and Newton's convergence on a nonlinear scene (tests/scenes/static-nonlinear.json):
//! 12 Voronoi blocks whose inter-block bonds (pure exponential, no compression cap) are
//! compressed to about D = -0.4 dc, where their tangent is twice the initial one; gravity,
//! two pressures, rollers.

mod common;
use common::*;

fn sum_forces(step: &serde_json::Value) -> (math::Vector, f64) {
    let (mut sum, mut scale) = (math::Vector::zeros(), 0.0);
    for rule in step["boundary"].as_array().unwrap() {
        let f = math::Vector::new(rule["force"][0].as_f64().unwrap(), rule["force"][1].as_f64().unwrap());
        sum += f;
        if rule["type"] == "pressure" {
            scale += f.x.hypot(f.y);
        }
    }
    (sum, scale)
}

/// The reactions of the supports balance the applied loads (pressures and gravity) at every
/// load step, to 1e-8 of the load. With the residual converged to 1e-12 of the load norm the
/// imbalance is bounded by the residual's sum, about sqrt(free dofs) * 1e-12 = 3e-11 of the
/// load: 1e-8 is far above that and far below any lost or double-counted nodal force (one
/// boundary node's share is 1/20 of its side's load).
#[test]
fn reactions_balance_the_loads_and_newton_converges_quadratically() {
    let run = solve(&scene_json("static-nonlinear.json"), "nonlinear");
    let j = run.json();
    let gravity = [j["totals"]["gravity"][0].as_f64().unwrap(), j["totals"]["gravity"][1].as_f64().unwrap()];
    assert!(gravity[1] < 0.0, "gravity acts");
    let steps = j["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 2);
    for st in steps {
        let lf = st["load_factor"].as_f64().unwrap();
        let (sum, scale) = sum_forces(st);
        let total = [sum[0] + lf * gravity[0], sum[1] + lf * gravity[1]];
        let rel = total[0].hypot(total[1]) / scale;
        eprintln!("step {}: reactions + loads = {:?} N, {rel:.2e} of the load", st["step"], total);
        assert!(rel <= 1e-8, "step {}: imbalance {rel:e}", st["step"]);
    }
    assert!(j["totals"]["balance"].as_f64().unwrap() <= 1e-8);

    // Quadratic convergence: in the asymptotic range (relative residual below 0.3 and above
    // the round-off floor, 1e-13) the observed order log(r2/r1) / log(r1/r0) of consecutive
    // iterations is close to 2 (a modified or inconsistent tangent gives 1). Threshold 1.7:
    // exact Newton here shows 1.9-2.0.
    let mut orders = Vec::new();
    for st in steps {
        for round in st["rounds"].as_array().unwrap() {
            let r: Vec<f64> =
                round["relative_residuals"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            eprintln!(
                "step {} residuals (relative): {}",
                st["step"],
                r.iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>().join(" ")
            );
            assert!(r.last().unwrap() <= &1e-12);
            for w in r.windows(3) {
                if w.iter().all(|v| *v < 0.3 && *v > 1e-13) {
                    orders.push((w[2] / w[1]).ln() / (w[1] / w[0]).ln());
                }
            }
            assert!(
                round["solvers"].as_array().unwrap().iter().all(|s| s == "cholesky"),
                "the tangent stays positive definite in compression"
            );
        }
        // A nonlinear case needs several iterations (geometric nonlinearity alone takes 2).
        assert!(st["newton_iterations"].as_u64().unwrap() >= 4, "the inter-block law is not exercised");
    }
    eprintln!("observed orders of convergence: {orders:.3?}");
    assert!(orders.len() >= 2, "too few iterations in the asymptotic range to see the order");
    assert!(orders.iter().all(|p| *p >= 1.7), "orders {orders:?}");
    assert!(j["totals"]["broken_intra"] == 0 && j["totals"]["failed_inter"] == 0);
}
