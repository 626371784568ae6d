//! A scenario's materials as bond laws and calibration constants (docs/physics.md, sections 1
//! to 3): the one place that turns material keys into physics.
//!
//! Law slots follow [`dvib::law_slot`]: `2 * material + kind`, materials in sorted-name
//! order. A material without an inter-block law gets its intra law in the inter slot (no bond
//! uses it). Two bonds of one node pair merge only when their laws are equal: the law key of
//! a slot is the index of its law among the distinct laws of its kind.

use dvib::calibrate::{MaterialConstants, Rule};
use dvib::{BondKind, BondLaw, BondState, Elastobrittle, Exponential, Model, law_slot};
use scenario::{InterBlockRule, Material, Scenario};

/// The intra-block law of a material: the paper's elastobrittle, or the softening law of its
/// strength and fracture energy (`lambda` of the plane).
fn intra_law(m: &Material, lambda: f64) -> BondLaw {
    match m.intra.softening() {
        Some(f) => f.law(m.intra.e, lambda, BondState::Broken).into(),
        None => Elastobrittle { beta: m.intra.beta() }.into(),
    }
}

/// The inter-block law of a material, if it has one: the paper's exponential cohesion, or the
/// softening law of its strength and fracture energy.
fn inter_law(m: &Material, lambda: f64) -> Option<BondLaw> {
    let i = m.inter.as_ref()?;
    Some(match (i.softening(), i.b) {
        (Some(f), _) => f.law(i.e, lambda, BondState::Failed).into(),
        // Validation requires one form; NaN fails the law's own validation if it is skipped.
        (None, b) => {
            Exponential { dc: b.unwrap_or(f64::NAN) - 1.0, cap: i.compression_cap, failure: i.failure_factor }.into()
        }
    })
}

/// Whether any material uses the paper's fixed-strain forms (beta, B), whose fracture energy
/// depends on the mesh (docs/physics.md, section 9).
pub fn uses_fixed_strain(s: &Scenario) -> bool {
    s.materials.values().any(|m| {
        (m.intra.softening().is_none() && m.intra.beta().is_some())
            || m.inter.as_ref().is_some_and(|i| i.softening().is_none())
    })
}

/// The law of every slot `law_slot(material, kind)`.
pub fn laws(s: &Scenario) -> Vec<BondLaw> {
    let mut laws = Vec::with_capacity(2 * s.materials.len());
    let lambda = s.plane.lambda();
    for m in s.materials.values() {
        let intra = intra_law(m, lambda);
        laws.push(intra);
        laws.push(inter_law(m, lambda).unwrap_or(intra));
    }
    debug_assert_eq!(laws.len(), law_slot(s.materials.len(), BondKind::Intra));
    laws
}

/// The laws of the scenario's materials as the solvers take them, with the bond strengths of
/// each material that has a `strength_scatter` spread over its classes (docs/physics.md,
/// section 9.5): each class's law is one more slot, after the materials' own, and the
/// material's intra-block bonds of `model` are pointed at their classes' slots (their
/// `material` index becomes the class's, `law_slot` its law). Without scatter, [`laws`].
/// Called on the model a stage runs (after any excavation, which reads the materials'
/// own indices).
pub fn bond_laws(s: &Scenario, model: &mut Model) -> Vec<BondLaw> {
    let mut laws = laws(s);
    let lambda = s.plane.lambda();
    for (mi, m) in s.materials.values().enumerate() {
        let (Some(sc), Some(f)) = (m.intra.strength_scatter, m.intra.softening()) else { continue };
        // The classes' slots: materials past the scenario's, intra slot even as law_slot has it.
        let first = laws.len() / 2;
        for factor in sc.factors() {
            let class = scenario::Softening { tensile_strength: factor * f.tensile_strength, ..f };
            laws.push(class.law(m.intra.e, lambda, BondState::Broken).into());
            laws.push(laws[law_slot(mi, BondKind::Inter)]);
        }
        for b in model.bonds.iter_mut().filter(|b| b.material == mi && b.kind == BondKind::Intra) {
            let (ta, tb) = (model.node_tags[b.nodes[0]], model.node_tags[b.nodes[1]]);
            b.material = first + dvib::scatter::strength_class(sc.seed, ta, tb);
        }
    }
    laws
}

/// Index of `v` in `list`, appending it when new.
fn key_of(list: &mut Vec<BondLaw>, v: BondLaw) -> u64 {
    match list.iter().position(|x| *x == v) {
        Some(i) => i as u64,
        None => {
            list.push(v);
            list.len() as u64 - 1
        }
    }
}

/// Calibration constants per material (sorted names), with law keys that tell identical laws
/// apart: equal laws of one kind get equal keys.
pub fn material_constants(s: &Scenario) -> Vec<MaterialConstants> {
    let (mut intra, mut inter) = (Vec::new(), Vec::new());
    let lambda = s.plane.lambda();
    s.materials
        .values()
        .map(|m| MaterialConstants {
            density: m.density,
            e_intra: m.intra.e,
            e_inter: m.inter.as_ref().map(|i| i.e),
            law_key: [
                key_of(&mut intra, intra_law(m, lambda)),
                inter_law(m, lambda).map_or(u64::MAX, |l| key_of(&mut inter, l)),
            ],
        })
        .collect()
}

/// The inter-block rule of the scenario, as calibration takes it.
pub fn rule(s: &Scenario) -> Rule {
    match s.inter_block_rule {
        InterBlockRule::Bond => Rule::Bond,
        InterBlockRule::Cell => Rule::Cell,
    }
}

/// A model read from a file must be of this scenario: every cell's and bond's material index
/// names one of its materials (sorted-name order), and every node's body one of its bodies. A
/// model of another scenario is an input error, not an out-of-bounds index later.
pub fn check_model(s: &Scenario, model: &Model) -> Result<(), String> {
    let n = s.materials.len();
    if let Some(c) = model.cells.iter().find(|c| c.material >= n) {
        return Err(format!(
            "cell {} has material index {}, but the scenario defines {n} materials: a model of another scenario?",
            c.tag, c.material
        ));
    }
    if let Some((i, b)) = model.bonds.iter().enumerate().find(|(_, b)| b.material >= n) {
        return Err(format!(
            "bond {i} has material index {}, but the scenario defines {n} materials: a model of another scenario?",
            b.material
        ));
    }
    if let Some(b) = model.body.iter().find(|&&b| b >= s.bodies.len()) {
        return Err(format!("body index {b} is past the scenario's {} bodies", s.bodies.len()));
    }
    Ok(())
}
