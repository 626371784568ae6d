//! Contact parameters and the defaults of docs/physics.md, section 5.

use serde::{Deserialize, Serialize};

use crate::ContactError;

/// Default penalty stiffness factor: k_p = 1 x the median bond stiffness (the scenario's
/// `contact.stiffness_factor` default).
pub const DEFAULT_STIFFNESS_FACTOR: f64 = 1.0;

/// Default Verlet skin, in units of the contact distance: s = 0.5 d_c.
pub const DEFAULT_SKIN_FACTOR: f64 = 0.5;

/// Default friction regularisation eta (see [`ContactParams::friction_regularisation`]).
pub const DEFAULT_FRICTION_REGULARISATION: f64 = 0.5;

/// The parameters of the contact law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParams {
    /// Contact distance d_c (m): a node and an edge of different pieces repel while their gap
    /// is below it. Default: half the median initial bond length ([`default_distance`]).
    pub distance: f64,
    /// Penalty stiffness k_p (N/m): normal force k_p (d_c - g). Default: the median bond
    /// stiffness times [`DEFAULT_STIFFNESS_FACTOR`] ([`default_stiffness`]).
    pub stiffness: f64,
    /// Coulomb friction coefficient mu (-), >= 0; default 0 (frictionless).
    pub friction: f64,
    /// Verlet skin s (m): candidates are the pairs within d_c + s, and the list is rebuilt when
    /// a surface node has moved more than s / 2 since the last build. Default 0.5 d_c. A
    /// smaller skin gives fewer candidates (a tighter [`crate::Contact::node_stiffness`]) but
    /// more rebuilds.
    pub skin: f64,
    /// Friction regularisation eta (-), in (0, 1]; default 0.5. In the stick range the
    /// tangential force is viscous, c |v_t| with c = eta m_eff / (n dt), capped at mu f_n
    /// (m_eff: the effective mass of the contact, n: the largest number of active contacts
    /// at one of its nodes). eta <= 1 keeps the explicit step stable (friction never raises
    /// the kinetic energy); eta <= 1/sqrt(3) also keeps it from overshooting (no mode of the
    /// relative tangential velocities is reversed in one step). See the crate documentation.
    pub friction_regularisation: f64,
}

impl ContactParams {
    /// Parameters with the given d_c (m), k_p (N/m) and mu, and the default skin
    /// (0.5 d_c) and friction regularisation (0.5).
    pub fn new(distance: f64, stiffness: f64, friction: f64) -> Self {
        ContactParams {
            distance,
            stiffness,
            friction,
            skin: DEFAULT_SKIN_FACTOR * distance,
            friction_regularisation: DEFAULT_FRICTION_REGULARISATION,
        }
    }

    /// The defaults of docs/physics.md, section 5 from the initial bond lengths l0 (m) and bond
    /// stiffnesses (N/m) of the model: d_c = median(l0) / 2, k_p = factor x median(k), with
    /// friction mu.
    pub fn from_bonds(
        bond_lengths: &[f64],
        bond_stiffness: &[f64],
        stiffness_factor: f64,
        friction: f64,
    ) -> Result<Self, ContactError> {
        let p = ContactParams::new(
            default_distance(bond_lengths)?,
            default_stiffness(bond_stiffness, stiffness_factor)?,
            friction,
        );
        p.validate()?;
        Ok(p)
    }

    /// Checks every parameter: d_c, k_p, s finite and > 0, mu finite and >= 0, eta in (0, 1].
    pub fn validate(&self) -> Result<(), ContactError> {
        let bad = |name, value, expected| Err(ContactError::Parameter { name, value, expected });
        if !(self.distance.is_finite() && self.distance > 0.0) {
            return bad("distance", self.distance, "must be finite and > 0 (m)");
        }
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return bad("stiffness", self.stiffness, "must be finite and > 0 (N/m)");
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return bad("friction", self.friction, "must be finite and >= 0");
        }
        if !(self.skin.is_finite() && self.skin > 0.0) {
            return bad("skin", self.skin, "must be finite and > 0 (m)");
        }
        let eta = self.friction_regularisation;
        if !(eta.is_finite() && eta > 0.0 && eta <= 1.0) {
            return bad("friction_regularisation", eta, "must be in (0, 1]");
        }
        Ok(())
    }
}

/// The median of a list of finite, positive values (mean of the two middle ones for an even
/// count). `what` names the list in errors.
fn median(values: &[f64], what: &'static str) -> Result<f64, ContactError> {
    if values.is_empty() {
        return Err(ContactError::Empty { what });
    }
    if let Some(i) = values.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(ContactError::Value { what, index: i, value: values[i], expected: "must be finite and > 0" });
    }
    // The middle one or two of the sorted values, found without sorting them all (a
    // million bonds' sort was a tenth of a second of the dynamic stage's setup).
    let mut v = values.to_vec();
    let n = v.len();
    let (below, &mut middle, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    Ok(match below.iter().copied().max_by(f64::total_cmp) {
        Some(before) if n.is_multiple_of(2) => 0.5 * (before + middle),
        _ => middle,
    })
}

/// Default contact distance d_c (m): half the median initial bond length `l0` (m) of the
/// model (docs/physics.md, section 5). Errors on an empty list or a non-finite or non-positive
/// length.
pub fn default_distance(bond_lengths: &[f64]) -> Result<f64, ContactError> {
    Ok(0.5 * median(bond_lengths, "bond length")?)
}

/// Default penalty stiffness k_p (N/m): `factor` (-, default [`DEFAULT_STIFFNESS_FACTOR`])
/// times the median bond stiffness (N/m) (docs/physics.md, section 5). Errors on an empty list, a
/// non-finite or non-positive stiffness, or a factor that is not finite and > 0.
pub fn default_stiffness(bond_stiffness: &[f64], factor: f64) -> Result<f64, ContactError> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(ContactError::Parameter {
            name: "stiffness_factor",
            value: factor,
            expected: "must be finite and > 0",
        });
    }
    Ok(factor * median(bond_stiffness, "bond stiffness")?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians() {
        assert_eq!(default_distance(&[3.0, 1.0, 2.0]).unwrap(), 1.0);
        assert_eq!(default_distance(&[4.0, 1.0, 2.0, 3.0]).unwrap(), 1.25);
        assert_eq!(default_stiffness(&[5.0], 2.0).unwrap(), 10.0);
        assert!(matches!(default_distance(&[]), Err(ContactError::Empty { .. })));
        assert!(matches!(default_distance(&[1.0, f64::NAN]), Err(ContactError::Value { index: 1, .. })));
        assert!(matches!(default_stiffness(&[1.0], 0.0), Err(ContactError::Parameter { .. })));
    }

    #[test]
    fn parameters_are_validated() {
        assert!(ContactParams::new(1.0, 1.0, 0.3).validate().is_ok());
        assert!(ContactParams::new(0.0, 1.0, 0.3).validate().is_err());
        assert!(ContactParams::new(1.0, f64::INFINITY, 0.3).validate().is_err());
        assert!(ContactParams::new(1.0, 1.0, -0.1).validate().is_err());
        let mut p = ContactParams::new(1.0, 1.0, 0.0);
        p.friction_regularisation = 1.5;
        assert!(p.validate().is_err());
        p.friction_regularisation = 0.5;
        p.skin = f64::NAN;
        assert!(p.validate().is_err());
        let p = ContactParams::from_bonds(&[1.0, 2.0, 3.0], &[10.0, 20.0], 1.0, 0.2).unwrap();
        assert_eq!((p.distance, p.stiffness, p.skin), (1.0, 15.0, 0.5));
    }
}
