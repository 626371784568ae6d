//! Materials and their bond laws: the intra-block (elastobrittle) and inter-block (exponential
//! cohesion) laws, the plane condition that calibrates them, and which bonds get the
//! inter-block law.

use crate::error::{ScenarioError, err};
use crate::validate::{finite, positive};
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Plane stress or plane strain (2D only): sets the calibration constant lambda.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// Plane stress, a thin slab: lambda = 3, Poisson's ratio 1/3.
    Stress,
    /// Plane strain, a long body: lambda = 3.2, Poisson's ratio 1/4.
    Strain,
}

impl Plane {
    /// The DVIB calibration constant lambda of docs/physics.md, section 1: 3 (plane stress) or 3.2
    /// (plane strain). The implied Poisson's ratio is 1/3 or 1/4.
    pub fn lambda(self) -> f64 {
        match self {
            Plane::Stress => 3.0,
            Plane::Strain => 3.2,
        }
    }
}

/// Which bonds get the inter-block potential (docs/physics.md, section 2); default `bond`.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum InterBlockRule {
    /// Only bonds whose nodes lie in different blocks (default).
    #[default]
    Bond,
    /// Every bond of a cell whose nodes lie in two or more blocks.
    Cell,
}

fn required_option<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Option::<f64>::deserialize(d)
}

/// The schema of a [`required_option`] field: a number or null, and required (the schema of
/// an `Option` would leave the key optional; schemars' `required` would refuse null).
fn number_or_null(_: &mut SchemaGenerator) -> Schema {
    json_schema!({"type": ["number", "null"]})
}

/// The intra-block (elastobrittle) law of a material: the bonds within a block.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Intra {
    /// Young's modulus (Pa); > 0.
    #[serde(rename = "E")]
    pub e: f64,
    /// Breaking stretch ratio l/l0, >= 1; null = linear elastic, never breaks. Required: write
    /// null rather than leave it out.
    // Written as null when None: the key is required.
    #[serde(deserialize_with = "required_option")]
    #[schemars(schema_with = "number_or_null")]
    pub beta: Option<f64>,
}

fn default_cap() -> Option<f64> {
    Some(1.0)
}
fn default_failure() -> f64 {
    10.0
}

/// The inter-block (exponential cohesion) law of a material: the bonds between blocks.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Inter {
    /// Young's modulus used for calibration (Pa); > 0.
    #[serde(rename = "E")]
    pub e: f64,
    /// Stretch ratio at the force peak, > 1; dc = B - 1.
    #[serde(rename = "B")]
    pub b: f64,
    /// Compression cap m in units of dc, in [0, 700] (default 1): the law is linear below
    /// D = -m dc; null keeps the pure exponential.
    // Written as null when None: an absent key means the default 1.
    #[serde(default = "default_cap")]
    pub compression_cap: Option<f64>,
    /// Failure factor n: the bond fails at D = n dc; > 1, past the force peak (default 10).
    #[serde(default = "default_failure")]
    pub failure_factor: f64,
}

/// A material: density and its bond laws.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Density (kg/m^3); > 0.
    pub density: f64,
    /// The intra-block (elastobrittle) law.
    pub intra: Intra,
    /// The inter-block (exponential cohesion) law; needed where a body with blocks uses the
    /// material. Default none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inter: Option<Inter>,
}

/// The largest compression cap accepted (units of B - 1): e^m overflows past m ~ 709, and
/// anything near that is no cap. The bond law accepts the same range.
const MAX_CAP: f64 = 700.0;

/// Check every material (`materials.NAME...`): at least one, and each law's numbers.
pub(crate) fn validate_materials(materials: &BTreeMap<String, Material>) -> Result<(), ScenarioError> {
    if materials.is_empty() {
        return Err(err("materials", "at least one material is needed"));
    }
    for (name, m) in materials {
        let k = format!("materials.{name}");
        positive(&format!("{k}.density"), m.density, "kg/m^3")?;
        positive(&format!("{k}.intra.E"), m.intra.e, "Pa")?;
        if let Some(beta) = m.intra.beta {
            finite(&format!("{k}.intra.beta"), beta)?;
            if beta < 1.0 {
                return Err(err(
                    format!("{k}.intra.beta"),
                    format!("must be >= 1 (a breaking stretch ratio) or null, found {beta}"),
                ));
            }
        }
        if let Some(inter) = &m.inter {
            positive(&format!("{k}.inter.E"), inter.e, "Pa")?;
            finite(&format!("{k}.inter.B"), inter.b)?;
            if inter.b <= 1.0 {
                return Err(err(
                    format!("{k}.inter.B"),
                    format!("must be > 1 (the stretch ratio at the force peak), found {}", inter.b),
                ));
            }
            if let Some(cap) = inter.compression_cap {
                let ck = format!("{k}.inter.compression_cap");
                finite(&ck, cap)?;
                // 0 is a legal cap (linear right below zero strain); e^m overflows past m ~ 709.
                if !(0.0..=MAX_CAP).contains(&cap) {
                    return Err(err(
                        ck,
                        format!("must lie in [0, {MAX_CAP}] (units of B - 1) or be null, found {cap}"),
                    ));
                }
            }
            finite(&format!("{k}.inter.failure_factor"), inter.failure_factor)?;
            if inter.failure_factor <= 1.0 {
                return Err(err(
                    format!("{k}.inter.failure_factor"),
                    format!("must be > 1 (failure lies past the peak), found {}", inter.failure_factor),
                ));
            }
        }
    }
    Ok(())
}
