//! A whole scene: the document's top level.

use crate::bodies::Body;
use crate::boundary::Boundary;
use crate::materials::{InterBlockRule, Material, Plane};
use crate::stages::{Contact, Dynamic, Excavation, Static};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A whole scene.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub note: String,
    pub dimension: u32,
    pub plane: Plane,
    /// Slab thickness t (m).
    pub thickness: f64,
    pub materials: BTreeMap<String, Material>,
    pub bodies: Vec<Body>,
    #[serde(default)]
    pub boundary: Vec<Boundary>,
    #[serde(default)]
    pub inter_block_rule: InterBlockRule,
    /// Gravitational acceleration (m/s^2), default none.
    #[serde(default)]
    pub gravity: [f64; 2],
    #[serde(default)]
    pub contact: Contact,
    #[serde(rename = "static", skip_serializing_if = "Option::is_none")]
    pub statics: Option<Static>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub excavation: Option<Excavation>,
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
