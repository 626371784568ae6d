//! A body's initial velocity: uniform, or an affine field (a translation plus a velocity
//! gradient about a centre), e.g. a bar stretched at a constant strain rate.

use crate::error::{ScenarioError, err};
use crate::validate::finite;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `v(x) = translation + gradient (x - centre)`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VelocityField {
    /// Velocity at the centre [vx, vy] (m/s), default 0.
    #[serde(default)]
    pub translation: [f64; 2],
    /// Velocity gradient [[dvx/dx, dvx/dy], [dvy/dx, dvy/dy]] (1/s), default 0.
    #[serde(default)]
    pub gradient: [[f64; 2]; 2],
    /// The point (m) that moves at `translation`, default the origin.
    #[serde(default)]
    pub centre: [f64; 2],
}

/// A body's initial velocity: `[vx, vy]` (m/s), or a [`VelocityField`].
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(untagged)]
pub enum InitialVelocity {
    /// The same velocity at every node (m/s).
    Uniform([f64; 2]),
    /// An affine field.
    Field(VelocityField),
}

impl InitialVelocity {
    /// The velocity (m/s) at the point `x` (m).
    pub fn at(&self, x: [f64; 2]) -> [f64; 2] {
        match self {
            InitialVelocity::Uniform(v) => *v,
            InitialVelocity::Field(f) => {
                let r = [x[0] - f.centre[0], x[1] - f.centre[1]];
                let l = f.gradient;
                [f.translation[0] + l[0][0] * r[0] + l[0][1] * r[1], f.translation[1] + l[1][0] * r[0] + l[1][1] * r[1]]
            }
        }
    }

    /// Check every number under `key`.
    pub(crate) fn validate(&self, key: &str) -> Result<(), ScenarioError> {
        let numbers: Vec<(String, f64)> = match self {
            InitialVelocity::Uniform(v) => (0..2).map(|c| (format!("{key}[{c}]"), v[c])).collect(),
            InitialVelocity::Field(f) => {
                let mut n: Vec<(String, f64)> = Vec::new();
                for c in 0..2 {
                    n.push((format!("{key}.translation[{c}]"), f.translation[c]));
                    n.push((format!("{key}.centre[{c}]"), f.centre[c]));
                    for r in 0..2 {
                        n.push((format!("{key}.gradient[{r}][{c}]"), f.gradient[r][c]));
                    }
                }
                n
            }
        };
        for (k, x) in numbers {
            finite(&k, x)?;
        }
        if let InitialVelocity::Field(f) = self
            && f.translation == [0.0; 2]
            && f.gradient == [[0.0; 2]; 2]
        {
            return Err(err(key, "a velocity field with neither a translation nor a gradient: leave it out for rest"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_parse_and_the_field_is_affine() {
        let u: InitialVelocity = serde_json::from_str("[1.0, -2.0]").unwrap();
        assert_eq!(u.at([5.0, 7.0]), [1.0, -2.0]);
        let f: InitialVelocity =
            serde_json::from_str(r#"{"translation": [1, 0], "gradient": [[2, 0], [0, -1]], "centre": [1, 1]}"#)
                .unwrap();
        // v = (1 + 2 (x - 1), -(y - 1)).
        assert_eq!(f.at([3.0, 4.0]), [5.0, -3.0]);
        assert!(serde_json::from_str::<InitialVelocity>(r#"{"gradient": [[1, 0], [0, 1]], "spin": 1}"#).is_err());
        assert!(f.validate("v").is_ok());
        let empty =
            InitialVelocity::Field(VelocityField { translation: [0.0; 2], gradient: [[0.0; 2]; 2], centre: [0.0; 2] });
        assert!(empty.validate("v").is_err());
    }
}
