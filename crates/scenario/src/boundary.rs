//! Boundary conditions: fixed displacement components or a normal pressure on one side of a
//! body's bounding box.

use crate::error::{ScenarioError, err};
use crate::scene::Scenario;
use crate::validate::finite;
use serde::{Deserialize, Serialize};

/// A side of a body's bounding box.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Xmin,
    Xmax,
    Ymin,
    Ymax,
}

/// A displacement component.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
}

/// A boundary condition on one side of a body: fixed components or a normal pressure.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Boundary {
    pub body: String,
    pub side: Side,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fix: Option<Vec<Axis>>,
    /// Compressive normal traction (Pa).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
}

/// Check the boundary conditions (`boundary[i]...`): a body that exists, and one of `fix` and
/// `pressure`.
pub(crate) fn validate_boundary(s: &Scenario) -> Result<(), ScenarioError> {
    for (i, bc) in s.boundary.iter().enumerate() {
        let k = format!("boundary[{i}]");
        if !s.bodies.iter().any(|b| b.name == bc.body) {
            return Err(err(format!("{k}.body"), format!("no body is named '{}'", bc.body)));
        }
        match (&bc.fix, bc.pressure) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(err(&k, "give exactly one of `fix` and `pressure`"));
            }
            (Some(fix), None) => {
                let mut sorted = fix.clone();
                sorted.sort();
                sorted.dedup();
                if fix.is_empty() || sorted.len() != fix.len() {
                    return Err(err(format!("{k}.fix"), "list \"x\", \"y\" or both, once each"));
                }
            }
            (None, Some(p)) => finite(&format!("{k}.pressure"), p)?,
        }
    }
    Ok(())
}
