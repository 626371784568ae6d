//! Boundary conditions: fixed displacement components or a normal pressure on one side of a
//! body's bounding box.

use crate::error::{ScenarioError, err};
use crate::scene::Scenario;
use crate::validate::finite;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A side of a body's bounding box: the body's nodes on it.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The side at the smallest x.
    Xmin,
    /// The side at the largest x.
    Xmax,
    /// The side at the smallest y.
    Ymin,
    /// The side at the largest y.
    Ymax,
}

/// A displacement component.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The x component.
    X,
    /// The y component.
    Y,
}

/// A boundary condition on one side of a body: fixed components or a normal pressure (give
/// exactly one of `fix` and `pressure`).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Boundary {
    /// The body's name.
    pub body: String,
    /// The side of the body's bounding box.
    pub side: Side,
    /// Components held at zero on the side ("x", "y" or both, once each): rollers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fix: Option<Vec<Axis>>,
    /// Compressive normal traction (Pa) on the side's boundary edges.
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
