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

/// The schema of a number-or-null field.
fn number_or_null(_: &mut SchemaGenerator) -> Schema {
    json_schema!({"type": ["number", "null"]})
}

/// `Some(value)` whenever the key is present, null included, so that an absent key and a null
/// one differ.
fn present<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Option<f64>>, D::Error> {
    Option::<f64>::deserialize(d).map(Some)
}

/// A law's strength and fracture energy (docs/physics.md, section 9), the form that gives the
/// same strength and crack energy at every mesh size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Softening {
    /// Tensile strength (Pa).
    pub tensile_strength: f64,
    /// Fracture energy G_c (J/m^2).
    pub fracture_energy: f64,
}

/// The intra-block law of a material: the bonds within a block. Either the paper's
/// elastobrittle form {`E`, `beta`} or the softening form {`E`, `tensile_strength`,
/// `fracture_energy`}.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
#[schemars(extend("oneOf" = [{"required": ["beta"]}, {"required": ["tensile_strength", "fracture_energy"]}]))]
pub struct Intra {
    /// Young's modulus (Pa); > 0.
    #[serde(rename = "E")]
    pub e: f64,
    /// The paper's form: breaking stretch ratio l/l0, >= 1; null = linear elastic, never breaks.
    /// Exclusive with `tensile_strength` and `fracture_energy`; one of the two forms is needed.
    #[serde(default, deserialize_with = "present", skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "number_or_null")]
    pub beta: Option<Option<f64>>,
    /// The softening form: tensile strength (Pa), > 0; with `fracture_energy`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensile_strength: Option<f64>,
    /// The softening form: fracture energy G_c (J/m^2), > 0; with `tensile_strength`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fracture_energy: Option<f64>,
    /// The softening form only: bond strengths spread about `tensile_strength` (docs/physics.md,
    /// section 9.5), each bond's fracture energy kept; default none (every bond as strong).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength_scatter: Option<StrengthScatter>,
}

/// A Weibull spread of the bonds' tensile strengths (docs/physics.md, section 9.5).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StrengthScatter {
    /// The Weibull modulus m, >= 1: the larger, the narrower (m = 10 spreads the strengths by
    /// about 12 %, rock is measured at 5 to 30).
    pub weibull_modulus: f64,
    /// Which bond gets which strength, >= 0 (default 0).
    #[serde(default)]
    pub seed: u64,
}

impl StrengthScatter {
    /// The strength factors of its classes (mean 1, ascending).
    pub fn factors(&self) -> [f64; dvib::scatter::STRENGTH_CLASSES] {
        dvib::scatter::weibull_factors(self.weibull_modulus)
    }
}

impl Intra {
    /// The paper's form with breaking stretch ratio `beta` (None: linear elastic).
    pub fn brittle(e: f64, beta: Option<f64>) -> Self {
        Intra { e, beta: Some(beta), tensile_strength: None, fracture_energy: None, strength_scatter: None }
    }

    /// The breaking stretch ratio of the paper's form (None: linear elastic, or the softening
    /// form).
    pub fn beta(&self) -> Option<f64> {
        self.beta.flatten()
    }

    /// The softening form's strength and energy, None for the paper's form.
    pub fn softening(&self) -> Option<Softening> {
        softening(self.tensile_strength, self.fracture_energy)
    }
}

fn softening(tensile_strength: Option<f64>, fracture_energy: Option<f64>) -> Option<Softening> {
    Some(Softening { tensile_strength: tensile_strength?, fracture_energy: fracture_energy? })
}

fn default_cap() -> Option<f64> {
    Some(1.0)
}
fn default_failure() -> f64 {
    10.0
}

/// The inter-block law of a material: the bonds between blocks. Either the paper's exponential
/// cohesion {`E`, `B`, `compression_cap`, `failure_factor`} or the softening form {`E`,
/// `tensile_strength`, `fracture_energy`}.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
#[schemars(extend("oneOf" = [{"required": ["B"]}, {"required": ["tensile_strength", "fracture_energy"]}]))]
pub struct Inter {
    /// Young's modulus used for calibration (Pa); > 0.
    #[serde(rename = "E")]
    pub e: f64,
    /// The paper's form: stretch ratio at the force peak, > 1; dc = B - 1. Exclusive with
    /// `tensile_strength` and `fracture_energy`.
    #[serde(rename = "B", default, skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    /// The paper's form: compression cap m in units of dc, in [0, 700] (default 1): the law is
    /// linear below D = -m dc; null keeps the pure exponential.
    // Written as null when None: an absent key means the default 1.
    #[serde(default = "default_cap")]
    pub compression_cap: Option<f64>,
    /// The paper's form: failure factor n: the bond fails at D = n dc; > 1, past the force peak
    /// (default 10).
    #[serde(default = "default_failure")]
    pub failure_factor: f64,
    /// The softening form: tensile strength of the joints (Pa), > 0; with `fracture_energy`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensile_strength: Option<f64>,
    /// The softening form: fracture energy of the joints G_c (J/m^2), > 0; with
    /// `tensile_strength`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fracture_energy: Option<f64>,
}

impl Inter {
    /// The paper's form with peak stretch ratio `b`, the default cap and failure factor.
    pub fn exponential(e: f64, b: f64) -> Self {
        Inter {
            e,
            b: Some(b),
            compression_cap: default_cap(),
            failure_factor: default_failure(),
            tensile_strength: None,
            fracture_energy: None,
        }
    }

    /// The softening form's strength and energy, None for the paper's form.
    pub fn softening(&self) -> Option<Softening> {
        softening(self.tensile_strength, self.fracture_energy)
    }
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

/// Which of a law's two forms a material uses: false for the paper's (`paper` key present),
/// true for the softening form (both `tensile_strength` and `fracture_energy`, each > 0);
/// anything else is an error that names the keys.
fn check_form(
    key: &str,
    paper: &str,
    has_paper: bool,
    tensile_strength: Option<f64>,
    fracture_energy: Option<f64>,
) -> Result<bool, ScenarioError> {
    match (has_paper, tensile_strength, fracture_energy) {
        (true, None, None) => Ok(false),
        (false, Some(t), Some(g)) => {
            positive(&format!("{key}.tensile_strength"), t, "Pa")?;
            positive(&format!("{key}.fracture_energy"), g, "J/m^2")?;
            Ok(true)
        }
        (true, _, _) => Err(err(
            key,
            format!("give either {paper} (the paper's form) or tensile_strength and fracture_energy, not both"),
        )),
        (false, None, None) => {
            Err(err(key, format!("needs {paper} (the paper's form) or tensile_strength and fracture_energy")))
        }
        (false, None, Some(_)) => Err(err(key, "fracture_energy needs tensile_strength beside it")),
        (false, Some(_), None) => Err(err(key, "tensile_strength needs fracture_energy beside it")),
    }
}

impl Softening {
    /// The law it gives for Young's modulus `e` (Pa) and the plane's `lambda`, ending in `end`.
    pub fn law(&self, e: f64, lambda: f64, end: dvib::BondState) -> dvib::Bilinear {
        dvib::Bilinear::from_strength(e, lambda, self.tensile_strength, self.fracture_energy, end)
    }
}

impl Material {
    /// The cohesive lengths (m) of the material's softening laws, with the law's key
    /// (`intra`, `inter`): the longest bond that can still soften (docs/physics.md, section 9).
    pub fn cohesive_lengths(&self, lambda: f64) -> Vec<(&'static str, f64)> {
        // With a strength scatter, the strongest class's law: its cohesive length is the shortest.
        let strongest = self.intra.strength_scatter.map_or(1.0, |sc| sc.factors()[dvib::scatter::STRENGTH_CLASSES - 1]);
        let intra = self.intra.softening().map(|f| {
            let f = Softening { tensile_strength: strongest * f.tensile_strength, ..f };
            ("intra", f.law(self.intra.e, lambda, dvib::BondState::Broken))
        });
        let inter =
            self.inter.as_ref().and_then(|i| Some(("inter", i.softening()?.law(i.e, lambda, dvib::BondState::Failed))));
        intra.into_iter().chain(inter).map(|(key, law)| (key, law.cohesive_length())).collect()
    }
}

/// A body meshed coarser than the cohesive length of one of its materials' softening laws is an
/// error: its bonds would be brittle at the peak and dissipate less than the fracture energy.
pub(crate) fn check_cohesive_length(
    key: &str,
    largest_size: f64,
    materials: &[(&str, &Material)],
    lambda: f64,
) -> Result<(), ScenarioError> {
    for (name, m) in materials {
        for (law, length) in m.cohesive_lengths(lambda) {
            if largest_size > length {
                return Err(err(
                    key,
                    format!(
                        "reaches {largest_size} m, coarser than the cohesive length {length:.4e} m of materials.{name}.{law} \
                         (about pi E G_c / (lambda sigma_t^2), the longest bond that can soften): use a mesh size of at most that"
                    ),
                ));
            }
        }
    }
    Ok(())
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
        let forms = check_form(
            &format!("{k}.intra"),
            "beta",
            m.intra.beta.is_some(),
            m.intra.tensile_strength,
            m.intra.fracture_energy,
        )?;
        if let Some(sc) = m.intra.strength_scatter {
            let key = format!("{k}.intra.strength_scatter");
            if !forms {
                return Err(err(key, "needs the softening form (tensile_strength and fracture_energy), not beta"));
            }
            finite(&format!("{key}.weibull_modulus"), sc.weibull_modulus)?;
            if sc.weibull_modulus < 1.0 {
                return Err(err(
                    format!("{key}.weibull_modulus"),
                    format!(
                        "must be >= 1 (below, the weakest bonds have almost no strength), found {}",
                        sc.weibull_modulus
                    ),
                ));
            }
        }
        if let (false, Some(beta)) = (forms, m.intra.beta()) {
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
            let ik = format!("{k}.inter");
            if check_form(&ik, "B", inter.b.is_some(), inter.tensile_strength, inter.fracture_energy)? {
                // The paper's form's own keys mean nothing here: refuse them unless at their defaults.
                if inter.compression_cap != default_cap() || inter.failure_factor != default_failure() {
                    return Err(err(
                        ik,
                        "compression_cap and failure_factor belong to the B form; the tensile_strength form is linear in compression and fails at its softening strain",
                    ));
                }
            } else {
                validate_exponential(&k, inter)?;
            }
        }
    }
    Ok(())
}

/// The paper's form of the inter-block law: B, the compression cap and the failure factor.
fn validate_exponential(k: &str, inter: &Inter) -> Result<(), ScenarioError> {
    let b = inter.b.unwrap_or(f64::NAN);
    finite(&format!("{k}.inter.B"), b)?;
    if b <= 1.0 {
        return Err(err(
            format!("{k}.inter.B"),
            format!("must be > 1 (the stretch ratio at the force peak), found {b}"),
        ));
    }
    if let Some(cap) = inter.compression_cap {
        let ck = format!("{k}.inter.compression_cap");
        finite(&ck, cap)?;
        // 0 is a legal cap (linear right below zero strain); e^m overflows past m ~ 709.
        if !(0.0..=MAX_CAP).contains(&cap) {
            return Err(err(ck, format!("must lie in [0, {MAX_CAP}] (units of B - 1) or be null, found {cap}")));
        }
    }
    finite(&format!("{k}.inter.failure_factor"), inter.failure_factor)?;
    if inter.failure_factor <= 1.0 {
        return Err(err(
            format!("{k}.inter.failure_factor"),
            format!("must be > 1 (failure lies past the peak), found {}", inter.failure_factor),
        ));
    }
    Ok(())
}
