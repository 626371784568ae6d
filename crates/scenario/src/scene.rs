//! A whole scene: the document's top level.

use crate::bodies::Body;
use crate::boundary::Boundary;
use crate::materials::{InterBlockRule, Material, Plane};
use crate::stages::{Contact, Dynamic, Excavation, Static};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A DVIB scenario: one JSON document per scene, with its materials, bodies, boundary
/// conditions and the stages to run (static, excavation, dynamic).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The scene's name.
    pub name: String,
    /// Free text about the scene (default empty).
    #[serde(default)]
    pub note: String,
    /// Spatial dimension: only 2 is supported yet.
    pub dimension: u32,
    /// Plane stress or plane strain.
    pub plane: Plane,
    /// Slab thickness t (m); > 0.
    pub thickness: f64,
    /// The materials by name (at least one); bodies and zones name them, and model files store
    /// their index in sorted-name order.
    pub materials: BTreeMap<String, Material>,
    /// The bodies (at least one).
    pub bodies: Vec<Body>,
    /// Boundary conditions (default none).
    #[serde(default)]
    pub boundary: Vec<Boundary>,
    /// Which bonds get the inter-block law (default `bond`).
    #[serde(default)]
    pub inter_block_rule: InterBlockRule,
    /// Gravitational acceleration [gx, gy] (m/s^2), default none.
    #[serde(default)]
    pub gravity: [f64; 2],
    /// Contact between separate pieces (default: no friction, the default distance and
    /// stiffness).
    #[serde(default)]
    pub contact: Contact,
    /// The implicit static stage, if the scene runs one.
    #[serde(rename = "static", skip_serializing_if = "Option::is_none")]
    pub statics: Option<Static>,
    /// Cells to remove after the static stage, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub excavation: Option<Excavation>,
    /// The explicit dynamic stage, if the scene runs one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dynamic: Option<Dynamic>,
}

impl Scenario {
    /// Index of a material in the sorted material names (the index model files store).
    pub fn material_index(&self, name: &str) -> Option<usize> {
        self.materials.keys().position(|k| k == name)
    }

    /// The material of each material index.
    pub fn material_list(&self) -> Vec<(&str, &Material)> {
        self.materials.iter().map(|(k, v)| (k.as_str(), v)).collect()
    }

    /// The default contact distance before a mesh exists: half the smallest mesh size of the
    /// bodies (the median bond length is of the order of the mesh size).
    pub fn nominal_contact_distance(&self) -> f64 {
        self.contact
            .distance
            .unwrap_or_else(|| 0.5 * self.bodies.iter().map(|b| b.mesh_size.min()).fold(f64::INFINITY, f64::min))
    }
}
