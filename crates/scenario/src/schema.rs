//! The JSON Schema of the scenario file, generated from the types (schemars): for editors, which
//! then flag unknown keys and wrong types as one types. It checks the document's shape only;
//! [`crate::parse`] checks everything (ranges, names, geometry) with messages that name the key.
//! `docs/scenario.schema.json` is this schema, written by the `scenario-schema` binary.

use crate::scene::Scenario;
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use std::borrow::Cow;

/// The JSON Schema (draft 2020-12) of the scenario file.
pub fn json_schema() -> serde_json::Value {
    let mut schema = schemars::schema_for!(Scenario).to_value();
    unwrap_descriptions(&mut schema);
    schema
}

/// Descriptions come from doc comments, wrapped at the source's width: join the lines of each
/// paragraph, as rustdoc does, so that an editor shows them as text.
fn unwrap_descriptions(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            for (key, value) in map.iter_mut() {
                match value {
                    serde_json::Value::String(text) if key == "description" => {
                        *text = text.split("\n\n").map(|p| p.replace('\n', " ")).collect::<Vec<_>>().join("\n\n");
                    }
                    _ => unwrap_descriptions(value),
                }
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(unwrap_descriptions),
        _ => {}
    }
}

/// The schema of a point `[x, y]` (m), for fields of type [`crate::polygon::Point`] (an alias
/// of `[f64; 2]`, whose own schema has no name nor unit).
pub(crate) struct PointSchema;

impl JsonSchema for PointSchema {
    fn schema_name() -> Cow<'static, str> {
        "Point".into()
    }

    fn schema_id() -> Cow<'static, str> {
        concat!(module_path!(), "::Point").into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A point [x, y] (m).",
            "type": "array",
            "items": {"type": "number"},
            "minItems": 2,
            "maxItems": 2
        })
    }
}

/// The schema of a polygon: its vertices, at least 3.
pub(crate) struct PolygonSchema;

impl JsonSchema for PolygonSchema {
    fn schema_name() -> Cow<'static, str> {
        "Polygon".into()
    }

    fn schema_id() -> Cow<'static, str> {
        concat!(module_path!(), "::Polygon").into()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A simple polygon: its vertices [x, y] (m) in counter-clockwise order, at least 3, edges at least 1e-6 m long.",
            "type": "array",
            "items": generator.subschema_for::<PointSchema>(),
            "minItems": 3
        })
    }
}
