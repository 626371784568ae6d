//! The named boundaries' records (docs/files.md, dynamic.json): at every history record, the
//! force each named boundary entry applies to the body (N) and its nodes' mean displacement
//! (m), so that a force-displacement curve of a platen or a support can be drawn.

use explicit::ExplicitSolver;
use math::Vector;
use scenario::Scenario;
use std::collections::BTreeMap;

/// One named boundary entry: its nodes, its held or moving components, its applied forces.
pub struct Named {
    pub name: String,
    pub nodes: Vec<usize>,
    pub fixed: Vec<(usize, usize)>,
    pub applied: Vector,
    /// The mean reference position of its nodes (m), where the displacements start from.
    pub centroid: [f64; 2],
}

/// What one record holds per named boundary: (force on the body, mean displacement).
pub type Record = BTreeMap<String, ([f64; 2], [f64; 2])>;

/// The named entries of the scenario's `boundary`, on `model` (after an excavation).
pub fn named(s: &Scenario, model: &dvib::Model) -> Vec<Named> {
    if s.boundary.iter().all(|bc| bc.name.is_none()) {
        return Vec::new();
    }
    let loads = setup::loads(s, model);
    s.boundary
        .iter()
        .zip(loads.rules)
        .filter_map(|(bc, rule)| {
            let name = bc.name.clone()?;
            let applied = rule.forces.iter().fold(Vector::zeros(), |a, (_, f)| a + f);
            let fixed = rule.fixed.iter().map(|d| (d.node, d.component)).collect();
            let n = rule.nodes.len().max(1) as f64;
            let sum = rule.nodes.iter().fold(Vector::zeros(), |a, &i| a + model.nodes[i].coords);
            let centroid = math::to_array(sum / n);
            Some(Named { name, nodes: rule.nodes, fixed, applied, centroid })
        })
        .collect()
}

/// The record of every named boundary now: a held or moving component's reaction (minus the
/// total nodal force there) plus the entry's applied forces; the mean displacement of its nodes.
pub fn record(named: &[Named], solver: &ExplicitSolver) -> Record {
    if named.is_empty() {
        return Record::new();
    }
    let (f, u) = (solver.nodal_forces(), solver.displacements());
    named
        .iter()
        .map(|b| {
            let mut force = b.applied;
            for &(node, c) in &b.fixed {
                force[c] -= f[node][c];
            }
            let n = b.nodes.len().max(1) as f64;
            let mean = b.nodes.iter().fold(Vector::zeros(), |a, &i| a + u[i]) / n;
            (b.name.clone(), (math::to_array(force), math::to_array(mean)))
        })
        .collect()
}

/// dynamic.json's `boundaries`: per named boundary, its node count and the mean reference
/// position of its nodes (a gauge length between two platens is the distance of theirs).
pub fn describe(named: &[Named]) -> serde_json::Value {
    named
        .iter()
        .map(|b| (b.name.clone(), serde_json::json!({"nodes": b.nodes.len(), "centroid": b.centroid})))
        .collect::<serde_json::Map<_, _>>()
        .into()
}

/// The record times: every frame time and every `history_interval` (within half a step of a
/// frame, the frame's), sorted.
pub fn record_times(frames: &[f64], duration: f64, history_interval: Option<f64>, dt: f64) -> Vec<f64> {
    let mut times = frames.to_vec();
    if let Some(h) = history_interval {
        for t in crate::frames::frame_times(duration, h) {
            if frames.iter().all(|f| (f - t).abs() > 0.5 * dt) {
                times.push(t);
            }
        }
    }
    times.sort_by(f64::total_cmp);
    times
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_times_fill_in_between_frames_without_doubling_them() {
        let frames = crate::frames::frame_times(1.0, 0.5);
        assert_eq!(record_times(&frames, 1.0, None, 1e-3), vec![0.0, 0.5, 1.0]);
        let t = record_times(&frames, 1.0, Some(0.25), 1e-3);
        assert_eq!(t.len(), 5, "{t:?}");
        assert!((t[1] - 0.25).abs() < 1e-12 && (t[3] - 0.75).abs() < 1e-12);
    }
}
