//! The scenario file: one JSON document per scene (docs/scenario.md), its types,
//! defaults and validation. Every stage parses its scenario through [`parse`], so a broken scene
//! fails at its first stage with a message that names the key.
//!
//! The modules follow the document: [`Scenario`] is the top level; materials and their bond
//! laws, bodies (with blocks, zones and mesh sizes), boundary conditions and the stages
//! (contact, static, excavation, dynamic) each have their types and checks together, and
//! [`validate`] runs the checks in document order.
//!
//! Every type is also `Serialize` (writing what the file format reads) and `JsonSchema`:
//! [`json_schema`] is the file's JSON Schema, from the types and their doc comments, for
//! editors; `docs/scenario.schema.json` is its output through the `scenario-schema` binary.

mod bodies;
mod boundary;
mod error;
mod materials;
mod mesh_size;
pub mod polygon;
mod scene;
mod schema;
mod stages;
mod validate;
mod velocity;

pub use bodies::{Blocks, Body, Zone};
pub use boundary::{Axis, Boundary, Condition, Side};
pub use error::ScenarioError;
pub use materials::{Inter, InterBlockRule, Intra, Material, Plane, Softening, StrengthScatter};
pub use mesh_size::{Feature, MeshSize, SizeField};
pub use scene::Scenario;
pub use schema::json_schema;
pub use stages::{Contact, Damping, Dynamic, Excavation, Static, TimeStep, Watchdog};
pub use validate::{MIN_EDGE, validate};
pub use velocity::{InitialVelocity, VelocityField};

/// Parse and validate a scenario document.
pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." { String::new() } else { key };
        error::err(key, e.into_inner().to_string())
    })?;
    validate(&scenario)?;
    Ok(scenario)
}
