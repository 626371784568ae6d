//! Boundary conditions: on one side of a body's bounding box, or on the nodes inside a region
//! (a platen), fixed displacement components, a normal pressure, or a prescribed velocity.

use crate::error::{ScenarioError, err};
use crate::polygon::Point;
use crate::scene::Scenario;
use crate::schema::PolygonSchema;
use crate::validate::{check_polygon, finite};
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

impl Side {
    /// The axis normal to the side (0 for x, 1 for y).
    pub fn normal_axis(self) -> usize {
        match self {
            Side::Xmin | Side::Xmax => 0,
            Side::Ymin | Side::Ymax => 1,
        }
    }

    /// The side's name as the file writes it.
    pub fn name(self) -> &'static str {
        match self {
            Side::Xmin => "xmin",
            Side::Xmax => "xmax",
            Side::Ymin => "ymin",
            Side::Ymax => "ymax",
        }
    }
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

/// A boundary condition on a set of a body's nodes: those on one `side` of its bounding box,
/// or those inside a `region` polygon. Exactly one of `fix`, `pressure` and `velocity`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Boundary {
    /// The body's name.
    pub body: String,
    /// A side of the body's bounding box (give `side` or `region`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// The body's nodes inside (or on) this polygon (give `side` or `region`), e.g. a platen.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<PolygonSchema>")]
    pub region: Option<Vec<Point>>,
    /// A name, unique among the boundary entries: the dynamic stage then records, in every
    /// history record, the force this boundary applies to the body (N) and its nodes' mean
    /// displacement (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Components held at zero ("x", "y" or both, once each): rollers, supports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fix: Option<Vec<Axis>>,
    /// Compressive normal traction (Pa) on the side's boundary edges (a `side` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
    /// A constant prescribed velocity [vx, vy] (m/s) from t = 0 in the dynamic stage; a null
    /// component is free. Held at zero displacement in the static stage.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<[Option<f64>; 2]>,
    /// For a `pressure` side in the dynamic stage: keep the traction and add normal and
    /// tangential dashpots (a quiet, Lysmer-Kuhlemeyer boundary) that absorb outgoing waves.
    /// Default: true when the dynamic stage starts from a static state (solve-dynamic
    /// --initial), false otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quiet: Option<bool>,
}

/// What a boundary entry does to its nodes.
#[derive(Clone, Debug, PartialEq)]
pub enum Condition<'a> {
    /// The listed components held at zero.
    Fix(&'a [Axis]),
    /// A normal compressive traction (Pa).
    Pressure(f64),
    /// Prescribed velocity components (m/s; `None` is free).
    Velocity([Option<f64>; 2]),
}

impl Boundary {
    /// The condition (validation makes sure there is exactly one).
    pub fn condition(&self) -> Condition<'_> {
        match (&self.fix, self.pressure, self.velocity) {
            (Some(fix), _, _) => Condition::Fix(fix),
            (None, Some(p), _) => Condition::Pressure(p),
            (None, None, Some(v)) => Condition::Velocity(v),
            (None, None, None) => Condition::Fix(&[]),
        }
    }

    /// Whether a pressure side gets dashpots in the dynamic stage; `after_static`: the
    /// dynamic stage starts from a static stage.
    pub fn is_quiet(&self, after_static: bool) -> bool {
        self.pressure.is_some() && self.quiet.unwrap_or(after_static)
    }

    /// A label for messages and records: the name, or `body/side` or `body/region`.
    pub fn label(&self) -> String {
        match (&self.name, self.side) {
            (Some(n), _) => n.clone(),
            (None, Some(side)) => format!("{}/{}", self.body, side.name()),
            (None, None) => format!("{}/region", self.body),
        }
    }
}

/// Check the boundary conditions (`boundary[i]...`): a body that exists, one of `side` and
/// `region`, one of `fix`, `pressure` and `velocity`, unique names.
pub(crate) fn validate_boundary(s: &Scenario) -> Result<(), ScenarioError> {
    for (i, bc) in s.boundary.iter().enumerate() {
        let k = format!("boundary[{i}]");
        if !s.bodies.iter().any(|b| b.name == bc.body) {
            return Err(err(format!("{k}.body"), format!("no body is named '{}'", bc.body)));
        }
        match (&bc.side, &bc.region) {
            (Some(_), Some(_)) | (None, None) => return Err(err(&k, "give exactly one of `side` and `region`")),
            (None, Some(region)) => check_polygon(&format!("{k}.region"), region)?,
            (Some(_), None) => {}
        }
        if let Some(name) = &bc.name {
            if name.is_empty() || name.contains('"') {
                return Err(err(format!("{k}.name"), "a boundary name must be non-empty, without '\"'"));
            }
            if s.boundary[..i].iter().any(|o| o.name.as_ref() == Some(name)) {
                return Err(err(format!("{k}.name"), format!("two boundary entries are named '{name}'")));
            }
        }
        let given = [bc.fix.is_some(), bc.pressure.is_some(), bc.velocity.is_some()].iter().filter(|g| **g).count();
        if given != 1 {
            return Err(err(&k, "give exactly one of `fix`, `pressure` and `velocity`"));
        }
        match bc.condition() {
            Condition::Fix(fix) => {
                let mut sorted = fix.to_vec();
                sorted.sort();
                sorted.dedup();
                if fix.is_empty() || sorted.len() != fix.len() {
                    return Err(err(format!("{k}.fix"), "list \"x\", \"y\" or both, once each"));
                }
            }
            Condition::Pressure(p) => {
                finite(&format!("{k}.pressure"), p)?;
                if bc.side.is_none() {
                    return Err(err(format!("{k}.pressure"), "a pressure acts on a `side` (its boundary edges)"));
                }
            }
            Condition::Velocity(v) => {
                for (c, x) in v.iter().enumerate() {
                    if let Some(x) = x {
                        finite(&format!("{k}.velocity[{c}]"), *x)?;
                    }
                }
                if v.iter().all(Option::is_none) {
                    return Err(err(format!("{k}.velocity"), "give at least one component (m/s); null is free"));
                }
            }
        }
        if bc.quiet.is_some() && bc.pressure.is_none() {
            return Err(err(format!("{k}.quiet"), "dashpots go on a `pressure` side only"));
        }
    }
    Ok(())
}
