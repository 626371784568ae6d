//! The excavation of a scenario (docs/physics.md, section 4): the cells whose centroid lies
//! inside `excavation.polygon` are removed after the static stage, with their share of every
//! bond and of the lumped mass ([`dvib::remove`], the inverse of calibration).

use dvib::Model;
use dvib::remove::{Removal, RemovalError, remove_cells};
use math::Point;
use scenario::Scenario;
use scenario::polygon::{self, Location};

use crate::laws::{material_constants, rule};

/// Which cells remain: those whose centroid is not strictly inside `region` (a polygon of the
/// scenario file).
pub fn cells_kept(model: &Model, region: &[polygon::Point]) -> Vec<bool> {
    model
        .cells
        .iter()
        .map(|c| {
            let n = c.nodes.len() as f64;
            let g = c.nodes.iter().fold(Point::origin(), |a, &i| a + model.nodes[i].coords / n);
            polygon::locate(g.into(), region, 0.0) != Location::Inside
        })
        .collect()
}

/// The model after the scenario's excavation (nothing removed without one).
pub fn excavate(s: &Scenario, model: &Model) -> Result<Removal, RemovalError> {
    let keep = match &s.excavation {
        Some(ex) => cells_kept(model, &ex.polygon),
        None => vec![true; model.cells.len()],
    };
    remove_cells(model, &keep, &material_constants(s), s.plane.lambda(), rule(s))
}
