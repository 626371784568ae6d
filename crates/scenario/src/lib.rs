//! The scenario file: one JSON document per scene (DESIGN.md, "The scenario file"), its types,
//! defaults and validation. Every stage parses its scenario through [`parse`], so a broken scene
//! fails at its first stage with a message that names the key.

pub mod polygon;

use polygon::{Location, Point};
use serde::Deserialize;
use std::collections::BTreeMap;

/// A scenario error: the key path (e.g. `bodies[0].blocks.count`) and what is wrong there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", if key.is_empty() { String::new() } else { format!("{key}: ") })]
pub struct ScenarioError {
    /// JSON path of the offending key; empty for the document itself.
    pub key: String,
    pub message: String,
}

fn err(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError { key: key.into(), message: message.into() }
}

/// Plane stress or plane strain (2D only).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    Stress,
    Strain,
}

impl Plane {
    /// The DVIB calibration constant lambda of PHYSICS.md section 1: 3 (plane stress) or 3.2
    /// (plane strain). The implied Poisson's ratio is 1/3 or 1/4.
    pub fn lambda(self) -> f64 {
        match self {
            Plane::Stress => 3.0,
            Plane::Strain => 3.2,
        }
    }
}

/// Which bonds get the inter-block potential (PHYSICS.md section 2).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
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

/// The intra-block (elastobrittle) law of a material.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Intra {
    /// Young's modulus (Pa).
    #[serde(rename = "E")]
    pub e: f64,
    /// Breaking stretch ratio l/l0 (> = 1); null (required to be written) = linear elastic.
    #[serde(deserialize_with = "required_option")]
    pub beta: Option<f64>,
}

fn default_cap() -> Option<f64> {
    Some(1.0)
}
fn default_failure() -> f64 {
    10.0
}

/// The inter-block (exponential cohesion) law of a material.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Inter {
    /// Young's modulus used for calibration (Pa).
    #[serde(rename = "E")]
    pub e: f64,
    /// Stretch ratio at the force peak (> 1); dc = B - 1.
    #[serde(rename = "B")]
    pub b: f64,
    /// Compression cap m in units of dc (default 1); null keeps the pure exponential.
    #[serde(default = "default_cap")]
    pub compression_cap: Option<f64>,
    /// Failure at D = n dc (default 10).
    #[serde(default = "default_failure")]
    pub failure_factor: f64,
}

/// A material: density and its bond laws.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Density (kg/m^3).
    pub density: f64,
    pub intra: Intra,
    pub inter: Option<Inter>,
}

/// How a body's Voronoi seeds are made.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Blocks {
    /// Number of seeds drawn uniformly inside the body (with `seed`).
    pub count: Option<usize>,
    /// Seed of the portable random generator.
    pub seed: Option<u64>,
    /// Explicit seeds (instead of `count`).
    pub seeds: Option<Vec<Point>>,
    /// Lloyd iterations towards centroidal cells (default 0).
    #[serde(default)]
    pub relax: u32,
}

/// A region of a body with its own material.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Zone {
    pub name: String,
    pub polygon: Vec<Point>,
    pub material: String,
}

/// One body: an outline filled with a DVIB mesh.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Body {
    pub name: String,
    /// Counter-clockwise outline (m).
    pub polygon: Vec<Point>,
    pub material: String,
    /// Target element size: a number (m), or a size field (fine near features, coarse far).
    pub mesh_size: MeshSize,
    pub blocks: Option<Blocks>,
    #[serde(default)]
    pub zones: Vec<Zone>,
    /// Initial velocity (m/s), default at rest.
    pub initial_velocity: Option<[f64; 2]>,
}

/// A body's target element size (m): one number everywhere, or a size field.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSize {
    /// The same size over the whole body (m).
    Uniform(f64),
    /// A size that grows with the distance to some features.
    Field(SizeField),
}

impl MeshSize {
    /// The smallest size the body asks for (m): the number, or the field's `near`.
    pub fn min(&self) -> f64 {
        match self {
            MeshSize::Uniform(h) => *h,
            MeshSize::Field(f) => f.near,
        }
    }

    /// The field, if the size is one.
    pub fn field(&self) -> Option<&SizeField> {
        match self {
            MeshSize::Uniform(_) => None,
            MeshSize::Field(f) => Some(f),
        }
    }
}

impl From<f64> for MeshSize {
    fn from(h: f64) -> Self {
        MeshSize::Uniform(h)
    }
}

// Hand-written rather than `#[serde(untagged)]`: an untagged enum buffers its input and reports
// only "did not match any variant" at `mesh_size`, losing the key path of an error inside the
// field (`bodies[0].mesh_size.nera`). Dispatching on the JSON type keeps serde_path_to_error's
// tracking through the field's map, so its errors name the exact key.
impl<'de> Deserialize<'de> for MeshSize {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = MeshSize;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number (m) or a size field {near, far, from, to, around}")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<MeshSize, E> {
                Ok(MeshSize::Uniform(v))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<MeshSize, E> {
                Ok(MeshSize::Uniform(v as f64))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<MeshSize, E> {
                Ok(MeshSize::Uniform(v as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<MeshSize, A::Error> {
                SizeField::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(MeshSize::Field)
            }
        }
        d.deserialize_any(V)
    }
}

/// A mesh size field: `near` within `from` of the nearest feature of `around`, `far` beyond
/// `to`, linear in between (gmsh's Threshold field over a Distance field).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SizeField {
    /// Size (m) within `from` of the nearest feature; > 0.
    pub near: f64,
    /// Size (m) beyond `to`; >= `near`.
    pub far: f64,
    /// Distance (m) up to which the size is `near`; >= 0.
    pub from: f64,
    /// Distance (m) from which the size is `far`; > `from`.
    pub to: f64,
    /// The features the distance is measured to (the nearest counts); at least one.
    pub around: Vec<Feature>,
}

/// A feature a size field refines around.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum Feature {
    /// `{"point": [x, y]}` (m).
    Point(Point),
    /// `{"segment": [[x0, y0], [x1, y1]]}` (m), of non-zero length.
    Segment([Point; 2]),
    /// `"excavation"`: the outline edges of the scenario's `excavation.polygon`.
    Excavation,
}

impl SizeField {
    /// Distance (m) from p to the nearest feature; `excavation` is the scenario's excavation
    /// polygon (validation makes sure it exists when a feature names it).
    pub fn distance(&self, p: Point, excavation: Option<&[Point]>) -> f64 {
        self.around
            .iter()
            .map(|f| match f {
                Feature::Point(q) => (p[0] - q[0]).hypot(p[1] - q[1]),
                Feature::Segment([a, b]) => polygon::distance_to_segment(p, *a, *b),
                Feature::Excavation => excavation.map_or(f64::INFINITY, |e| polygon::distance_to_outline(p, e)),
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The size (m) at distance d from the features: gmsh's Threshold law.
    pub fn size_at_distance(&self, d: f64) -> f64 {
        if d <= self.from {
            self.near
        } else if d >= self.to {
            self.far
        } else {
            let r = (d - self.from) / (self.to - self.from);
            self.near * (1.0 - r) + self.far * r
        }
    }

    /// The size (m) at point p.
    pub fn size_at(&self, p: Point, excavation: Option<&[Point]>) -> f64 {
        self.size_at_distance(self.distance(p, excavation))
    }
}

/// A side of a body's bounding box.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Xmin,
    Xmax,
    Ymin,
    Ymax,
}

/// A displacement component.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
}

/// A boundary condition on one side of a body: fixed components or a normal pressure.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Boundary {
    pub body: String,
    pub side: Side,
    pub fix: Option<Vec<Axis>>,
    /// Compressive normal traction (Pa).
    pub pressure: Option<f64>,
}

fn default_one() -> f64 {
    1.0
}

/// Contact between separate pieces (PHYSICS.md section 5).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Coulomb friction coefficient (default 0).
    #[serde(default)]
    pub friction: f64,
    /// Contact distance (m); default half the median initial bond length.
    pub distance: Option<f64>,
    /// Penalty stiffness in units of the median bond stiffness (default 1).
    #[serde(default = "default_one")]
    pub stiffness_factor: f64,
}

impl Default for Contact {
    fn default() -> Self {
        Contact { friction: 0.0, distance: None, stiffness_factor: 1.0 }
    }
}

/// The implicit static stage.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Static {
    pub load_steps: usize,
    /// Convergence on the residual relative to the load.
    pub tolerance: f64,
    pub max_iterations: usize,
}

/// Cells whose centroid lies inside are removed after the static stage.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Excavation {
    pub polygon: Vec<Point>,
}

/// The explicit step: a number (s) or the largest stable one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStep {
    Auto,
    Fixed(f64),
}

impl<'de> Deserialize<'de> for TimeStep {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Text(String),
        }
        match Raw::deserialize(d)
            .map_err(|_| serde::de::Error::custom("expected a number (s) or the string \"auto\""))?
        {
            Raw::Number(v) => Ok(TimeStep::Fixed(v)),
            Raw::Text(s) if s == "auto" => Ok(TimeStep::Auto),
            Raw::Text(s) => Err(serde::de::Error::custom(format!("expected a number (s) or \"auto\", found \"{s}\""))),
        }
    }
}

/// Damping of the explicit stage.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Mass-proportional damping a (1/s), C = a M.
    #[serde(default)]
    pub mass: f64,
    /// Local (non-viscous) damping factor alpha, 0 <= alpha < 1.
    #[serde(default)]
    pub local: f64,
}

/// The explicit dynamic stage.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Dynamic {
    pub dt: TimeStep,
    /// Simulated time (s).
    pub duration: f64,
    /// Time between frames (s).
    pub output_interval: f64,
    #[serde(default)]
    pub damping: Damping,
}

/// A whole scene.
#[derive(Clone, Debug, Deserialize, PartialEq)]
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
    #[serde(rename = "static")]
    pub statics: Option<Static>,
    pub excavation: Option<Excavation>,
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

/// Parse and validate a scenario document.
pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let scenario: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let key = if key == "." { String::new() } else { key };
        err(key, e.into_inner().to_string())
    })?;
    validate(&scenario)?;
    Ok(scenario)
}

/// The largest number of cells a mesh may have before a scene is taken for a typo.
const MAX_CELLS: f64 = 5e7;

fn finite(key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() { Ok(()) } else { Err(err(key, "must be a finite number")) }
}

fn positive(key: &str, v: f64, unit: &str) -> Result<(), ScenarioError> {
    finite(key, v)?;
    if v > 0.0 { Ok(()) } else { Err(err(key, format!("must be > 0 ({unit}), found {v}"))) }
}

fn check_polygon(key: &str, poly: &[Point]) -> Result<(), ScenarioError> {
    if poly.len() < 3 {
        return Err(err(key, format!("a polygon needs at least 3 vertices, found {}", poly.len())));
    }
    for (i, p) in poly.iter().enumerate() {
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(err(format!("{key}[{i}]"), "coordinates must be finite"));
        }
    }
    if let Some((i, j)) = polygon::self_intersection(poly) {
        return Err(if i == j {
            err(key, format!("vertices {i} and {} coincide", (i + 1) % poly.len()))
        } else {
            err(key, format!("the polygon intersects itself (edges {i} and {j})"))
        });
    }
    let area = polygon::signed_area(poly);
    if area <= 0.0 {
        return Err(err(key, "the polygon is clockwise; outlines must be counter-clockwise"));
    }
    // gmsh's CAD kernel (OpenCASCADE) merges points closer than 1e-7 m, and then cannot make
    // the edge between them ("Could not create line"): refuse such edges here, with a margin.
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let l = (b[0] - a[0]).hypot(b[1] - a[1]);
        if l < MIN_EDGE {
            return Err(err(
                key,
                format!(
                    "edge {i} is {l:.3e} m long, shorter than {MIN_EDGE:e} m (below the tolerance gmsh's CAD kernel meshes with)"
                ),
            ));
        }
    }
    Ok(())
}

/// The shortest polygon edge accepted (m): 10 x OpenCASCADE's confusion tolerance.
pub const MIN_EDGE: f64 = 1e-6;

/// Check every rule of DESIGN.md's scenario section that can be checked before meshing.
pub fn validate(s: &Scenario) -> Result<(), ScenarioError> {
    if s.dimension != 2 {
        return Err(err("dimension", format!("only 2 is supported yet, found {}", s.dimension)));
    }
    positive("thickness", s.thickness, "m")?;
    if s.materials.is_empty() {
        return Err(err("materials", "at least one material is needed"));
    }
    for (name, m) in &s.materials {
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
                positive(&format!("{k}.inter.compression_cap"), cap, "units of B - 1")?;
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
    if s.bodies.is_empty() {
        return Err(err("bodies", "at least one body is needed"));
    }
    for (bi, b) in s.bodies.iter().enumerate() {
        validate_body(s, bi, b)?;
    }
    // Bodies must neither overlap nor start within the contact distance of each other.
    let gap = s.nominal_contact_distance();
    for (i, a) in s.bodies.iter().enumerate() {
        for (j, b) in s.bodies.iter().enumerate().skip(i + 1) {
            if polygon::interiors_overlap(&a.polygon, &b.polygon) {
                return Err(err(
                    format!("bodies[{j}].polygon"),
                    format!("body '{}' overlaps body '{}'", b.name, a.name),
                ));
            }
            let d = polygon::outline_distance(&a.polygon, &b.polygon);
            if d <= gap {
                return Err(err(
                    format!("bodies[{j}].polygon"),
                    format!(
                        "body '{}' starts {d:.3e} m from body '{}', within the contact distance {gap:.3e} m",
                        b.name, a.name
                    ),
                ));
            }
        }
    }
    for (i, bc) in s.boundary.iter().enumerate() {
        let k = format!("boundary[{i}]");
        if !s.bodies.iter().any(|b| b.name == bc.body) {
            return Err(err(format!("{k}.body"), format!("no body is named '{}'", bc.body)));
        }
        match (&bc.fix, bc.pressure) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(err(&k, "give exactly one of `fix` and `pressure`"));
            }
            (Some(fix), None) => {
                let mut sorted = fix.clone();
                sorted.sort();
                sorted.dedup();
                if fix.is_empty() || sorted.len() != fix.len() {
                    return Err(err(format!("{k}.fix"), "list \"x\", \"y\" or both, once each"));
                }
            }
            (None, Some(p)) => finite(&format!("{k}.pressure"), p)?,
        }
    }
    for (i, g) in s.gravity.iter().enumerate() {
        finite(&format!("gravity[{i}]"), *g)?;
    }
    finite("contact.friction", s.contact.friction)?;
    if s.contact.friction < 0.0 {
        return Err(err("contact.friction", "must be >= 0"));
    }
    if let Some(d) = s.contact.distance {
        positive("contact.distance", d, "m")?;
    }
    positive("contact.stiffness_factor", s.contact.stiffness_factor, "units of the median bond stiffness")?;
    if let Some(st) = &s.statics {
        if st.load_steps == 0 {
            return Err(err("static.load_steps", "must be >= 1"));
        }
        if st.max_iterations == 0 {
            return Err(err("static.max_iterations", "must be >= 1"));
        }
        finite("static.tolerance", st.tolerance)?;
        if !(st.tolerance > 0.0 && st.tolerance < 1.0) {
            return Err(err("static.tolerance", "must lie in (0, 1): a residual relative to the load"));
        }
    }
    if let Some(ex) = &s.excavation {
        check_polygon("excavation.polygon", &ex.polygon)?;
    }
    if let Some(d) = &s.dynamic {
        if let TimeStep::Fixed(dt) = d.dt {
            positive("dynamic.dt", dt, "s")?;
        }
        positive("dynamic.duration", d.duration, "s")?;
        positive("dynamic.output_interval", d.output_interval, "s")?;
        finite("dynamic.damping.mass", d.damping.mass)?;
        if d.damping.mass < 0.0 {
            return Err(err("dynamic.damping.mass", "must be >= 0 (1/s)"));
        }
        finite("dynamic.damping.local", d.damping.local)?;
        if !(0.0..1.0).contains(&d.damping.local) {
            return Err(err("dynamic.damping.local", "must lie in [0, 1)"));
        }
    }
    Ok(())
}

fn validate_body(s: &Scenario, bi: usize, b: &Body) -> Result<(), ScenarioError> {
    let k = format!("bodies[{bi}]");
    if b.name.is_empty() || b.name.contains(['/', '"']) {
        return Err(err(format!("{k}.name"), "a body name must be non-empty, without '/' or '\"'"));
    }
    if s.bodies[..bi].iter().any(|o| o.name == b.name) {
        return Err(err(format!("{k}.name"), format!("two bodies are named '{}'", b.name)));
    }
    check_polygon(&format!("{k}.polygon"), &b.polygon)?;
    let material = s
        .materials
        .get(&b.material)
        .ok_or_else(|| err(format!("{k}.material"), format!("material '{}' is not defined", b.material)))?;
    let area = polygon::signed_area(&b.polygon);
    let scale = b.polygon.iter().flat_map(|p| p.iter()).fold(0.0f64, |m, v| m.max(v.abs()));
    let mk = format!("{k}.mesh_size");
    // `capacity` is the integral of 1/h^2 over the body (area / h^2 for a uniform size): a
    // triangle mesh has about 2 cells per h^2, and a block needs at least about one h^2.
    let (capacity, size_text) = match &b.mesh_size {
        MeshSize::Uniform(h) => {
            let h = *h;
            positive(&mk, h, "m")?;
            if area / (h * h) > MAX_CELLS {
                return Err(err(
                    &mk,
                    format!("{h:e} m would give about {:.1e} cells (more than {MAX_CELLS:.0e})", 2.0 * area / (h * h)),
                ));
            }
            if h > scale.max(area.sqrt()) {
                return Err(err(&mk, format!("{h:e} m is larger than the body")));
            }
            (area / (h * h), format!("mesh size {h:e} m"))
        }
        MeshSize::Field(f) => {
            let excavation = s.excavation.as_ref().map(|e| e.polygon.as_slice());
            if let Some(e) = excavation {
                // Checked here too: validate() reaches excavation.polygon after the bodies.
                check_polygon("excavation.polygon", e)?;
            }
            validate_field(&mk, f, excavation.is_some())?;
            let (capacity, largest) = field_capacity(f, &b.polygon, excavation);
            if capacity > MAX_CELLS {
                return Err(err(
                    &mk,
                    format!("the size field would give about {:.1e} cells (more than {MAX_CELLS:.0e})", 2.0 * capacity),
                ));
            }
            if largest > scale.max(area.sqrt()) {
                return Err(err(
                    format!("{mk}.far"),
                    format!("the field reaches {largest} m in the body, larger than the body"),
                ));
            }
            (capacity, "its mesh size field".to_string())
        }
    };
    if let Some(v) = b.initial_velocity {
        finite(&format!("{k}.initial_velocity[0]"), v[0])?;
        finite(&format!("{k}.initial_velocity[1]"), v[1])?;
    }
    let tol = 1e-9 * area.sqrt();
    for (zi, z) in b.zones.iter().enumerate() {
        let zk = format!("{k}.zones[{zi}]");
        if z.name.is_empty() || z.name.contains(['/', '"']) {
            return Err(err(format!("{zk}.name"), "a zone name must be non-empty, without '/' or '\"'"));
        }
        if b.zones[..zi].iter().any(|o| o.name == z.name) {
            return Err(err(format!("{zk}.name"), format!("two zones are named '{}'", z.name)));
        }
        check_polygon(&format!("{zk}.polygon"), &z.polygon)?;
        if !s.materials.contains_key(&z.material) {
            return Err(err(format!("{zk}.material"), format!("material '{}' is not defined", z.material)));
        }
        let n = z.polygon.len();
        for i in 0..n {
            let (p, q) = (z.polygon[i], z.polygon[(i + 1) % n]);
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            if polygon::locate(p, &b.polygon, tol) == Location::Outside
                || polygon::locate(mid, &b.polygon, tol) == Location::Outside
            {
                return Err(err(
                    format!("{zk}.polygon"),
                    format!("zone '{}' reaches outside its body '{}'", z.name, b.name),
                ));
            }
        }
        for (oi, o) in b.zones[..zi].iter().enumerate() {
            if polygon::interiors_overlap(&z.polygon, &o.polygon) {
                return Err(err(
                    format!("{zk}.polygon"),
                    format!("zone '{}' overlaps zone '{}' ({k}.zones[{oi}])", z.name, o.name),
                ));
            }
        }
        if let Some(blocks) = &b.blocks {
            let _ = blocks;
            if s.materials[&z.material].inter.is_none() {
                return Err(err(
                    format!("{zk}.material"),
                    format!("material '{}' has no `inter` law, but the body has blocks", z.material),
                ));
            }
        }
    }
    if let Some(blocks) = &b.blocks {
        let bk = format!("{k}.blocks");
        if material.inter.is_none() {
            return Err(err(
                format!("{k}.material"),
                format!("material '{}' has no `inter` law, but the body has blocks", b.material),
            ));
        }
        match (&blocks.count, &blocks.seeds) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(err(&bk, "give exactly one of `count` (with `seed`) and `seeds`"));
            }
            (Some(count), None) => {
                if blocks.seed.is_none() {
                    return Err(err(format!("{bk}.seed"), "`count` needs a `seed` for the generator"));
                }
                check_block_count(&format!("{bk}.count"), *count, capacity, &size_text)?;
            }
            (None, Some(seeds)) => {
                if blocks.seed.is_some() {
                    return Err(err(format!("{bk}.seed"), "`seed` applies to `count`, not to `seeds`"));
                }
                check_block_count(&format!("{bk}.seeds"), seeds.len(), capacity, &size_text)?;
                for (i, p) in seeds.iter().enumerate() {
                    let pk = format!("{bk}.seeds[{i}]");
                    if !p[0].is_finite() || !p[1].is_finite() {
                        return Err(err(pk, "coordinates must be finite"));
                    }
                    if polygon::locate(*p, &b.polygon, 0.0) != Location::Inside {
                        return Err(err(pk, format!("seed {p:?} is not inside body '{}'", b.name)));
                    }
                    if seeds[..i].contains(p) {
                        return Err(err(pk, format!("seed {p:?} is given twice")));
                    }
                }
            }
        }
        if blocks.relax > 1000 {
            return Err(err(format!("{bk}.relax"), "at most 1000 Lloyd iterations"));
        }
    }
    Ok(())
}

/// A block must be able to hold at least a couple of mesh cells. `capacity` is the integral of
/// 1/h^2 over the body (area / h^2 for a uniform size h), `size` says which size it is.
fn check_block_count(key: &str, count: usize, capacity: f64, size: &str) -> Result<(), ScenarioError> {
    if count == 0 {
        return Err(err(key, "at least one block is needed"));
    }
    let most = capacity.floor().max(1.0);
    if count as f64 > most {
        return Err(err(key, format!("{count} blocks is more than the body can hold at {size} (at most {most})")));
    }
    Ok(())
}

/// Check a size field's numbers and features; `key` is its path (`bodies[i].mesh_size`).
fn validate_field(key: &str, f: &SizeField, has_excavation: bool) -> Result<(), ScenarioError> {
    positive(&format!("{key}.near"), f.near, "m")?;
    finite(&format!("{key}.far"), f.far)?;
    if f.far < f.near {
        return Err(err(format!("{key}.far"), format!("must be >= near ({}), found {}", f.near, f.far)));
    }
    finite(&format!("{key}.from"), f.from)?;
    if f.from < 0.0 {
        return Err(err(format!("{key}.from"), format!("must be >= 0 (m), found {}", f.from)));
    }
    finite(&format!("{key}.to"), f.to)?;
    if f.to <= f.from {
        return Err(err(format!("{key}.to"), format!("must be > from ({} m), found {}", f.from, f.to)));
    }
    if f.around.is_empty() {
        return Err(err(
            format!("{key}.around"),
            "list at least one feature: {\"point\"}, {\"segment\"} or \"excavation\"",
        ));
    }
    for (i, feature) in f.around.iter().enumerate() {
        let fk = format!("{key}.around[{i}]");
        match feature {
            Feature::Point(p) => {
                if !p[0].is_finite() || !p[1].is_finite() {
                    return Err(err(format!("{fk}.point"), "coordinates must be finite"));
                }
            }
            Feature::Segment([a, b]) => {
                if !a.iter().chain(b).all(|v| v.is_finite()) {
                    return Err(err(format!("{fk}.segment"), "coordinates must be finite"));
                }
                if a == b {
                    return Err(err(format!("{fk}.segment"), "the segment has zero length"));
                }
            }
            Feature::Excavation => {
                if !has_excavation {
                    return Err(err(fk, "\"excavation\" needs the scenario's `excavation.polygon`, and there is none"));
                }
            }
        }
    }
    Ok(())
}

/// The integral of 1/h(x)^2 over a body for a size field (about half its cell count) and the
/// largest size the field reaches in it, by the midpoint rule on a grid over the bounding box.
/// The grid spacing is at most a tenth of `to` (the field's scale) and a 200th of the box, with
/// at most 512 samples a side: a typo guard (MAX_CELLS, blocks per body), not an exact count.
fn field_capacity(f: &SizeField, poly: &[Point], excavation: Option<&[Point]>) -> (f64, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in poly {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent = [hi[0] - lo[0], hi[1] - lo[1]];
    let spacing = (0.1 * f.to).min(extent[0].max(extent[1]) / 200.0);
    let n = |e: f64| ((e / spacing).ceil()).clamp(1.0, 512.0) as usize;
    let (nx, ny) = (n(extent[0]), n(extent[1]));
    let (dx, dy) = (extent[0] / nx as f64, extent[1] / ny as f64);
    let (mut capacity, mut largest) = (0.0, 0.0f64);
    for i in 0..nx {
        for j in 0..ny {
            let p = [lo[0] + (i as f64 + 0.5) * dx, lo[1] + (j as f64 + 0.5) * dy];
            if polygon::locate(p, poly, 0.0) == Location::Outside {
                continue;
            }
            let h = f.size_at(p, excavation);
            capacity += dx * dy / (h * h);
            largest = largest.max(h);
        }
    }
    if largest == 0.0 {
        // A sliver no sample hit: take the field's extreme sizes over the body's area.
        return (polygon::signed_area(poly) / (f.near * f.near), f.far);
    }
    (capacity, largest)
}

#[cfg(test)]
mod tests {
    use super::*;

    const IMPACT: &str = include_str!("../../../pipelines/impact/impact.json");
    const TUNNEL: &str = include_str!("../../../pipelines/tunnel/tunnel.json");

    #[test]
    fn the_paper_scenes_parse() {
        let s = parse(IMPACT).unwrap();
        assert_eq!(s.bodies.len(), 2);
        assert_eq!(s.materials["rock"].inter.as_ref().unwrap().compression_cap, Some(1.0));
        assert_eq!(s.dynamic.as_ref().unwrap().dt, TimeStep::Auto);
        let t = parse(TUNNEL).unwrap();
        assert_eq!(t.plane.lambda(), 3.2);
        assert_eq!(t.bodies[0].zones.len(), 3);
        assert_eq!(t.dynamic.as_ref().unwrap().dt, TimeStep::Fixed(1e-6));
    }

    fn with(edit: impl FnOnce(&mut serde_json::Value)) -> Result<Scenario, ScenarioError> {
        let mut v: serde_json::Value = serde_json::from_str(IMPACT).unwrap();
        edit(&mut v);
        parse(&v.to_string())
    }

    #[test]
    fn errors_name_the_key() {
        let e = with(|v| v["materials"]["rock"]["intra"]["E"] = (-1.0).into()).unwrap_err();
        assert_eq!(e.key, "materials.rock.intra.E");
        let e = with(|v| v["bodies"][0]["blocks"]["cuont"] = 3.into()).unwrap_err();
        assert_eq!(e.key, "bodies[0].blocks.cuont");
        let e = with(|v| v["bodies"][1]["mesh_size"] = "fine".into()).unwrap_err();
        assert_eq!(e.key, "bodies[1].mesh_size");
        let e =
            with(|v| v["materials"]["rock"]["intra"].as_object_mut().unwrap().remove("beta").map(|_| ()).unwrap_or(()))
                .unwrap_err();
        assert_eq!(e.key, "materials.rock.intra", "{e}");
        let e = with(|v| v["bodies"][1]["polygon"][0] = serde_json::json!([0.04, 0.095])).unwrap_err();
        assert_eq!(e.key, "bodies[1].polygon", "overlap: {e}");
        let e = with(|v| v["bodies"][0]["blocks"]["count"] = 100000.into()).unwrap_err();
        assert_eq!(e.key, "bodies[0].blocks.count");
        let e = with(|v| v["dynamic"]["dt"] = "fast".into()).unwrap_err();
        assert_eq!(e.key, "dynamic.dt");
    }

    /// The impact scene with body 0's mesh size replaced by `size` (and an excavation if asked).
    fn with_size(size: serde_json::Value, excavation: bool) -> Result<Scenario, ScenarioError> {
        with(|v| {
            v["bodies"][0]["mesh_size"] = size;
            if excavation {
                v["excavation"] =
                    serde_json::json!({"polygon": [[0.03, 0.04], [0.07, 0.04], [0.07, 0.06], [0.03, 0.06]]});
            }
        })
    }

    fn field() -> serde_json::Value {
        serde_json::json!({
            "near": 0.001, "far": 0.004, "from": 0.005, "to": 0.04,
            "around": [{"point": [0.05, 0.1]}, {"segment": [[0.04, 0.1], [0.06, 0.1]]}]
        })
    }

    #[test]
    fn mesh_size_is_a_number_or_a_field() {
        let s = parse(IMPACT).unwrap();
        assert_eq!(s.bodies[0].mesh_size, MeshSize::Uniform(0.004));
        assert_eq!(s.bodies[0].mesh_size.min(), 0.004);
        // An integer is a number too.
        let s = with_size(serde_json::json!(1), false);
        assert!(s.unwrap_err().message.contains("larger than the body"), "1 m parses as a number");
        let mut f = field();
        f["around"].as_array_mut().unwrap().push("excavation".into());
        let s = with_size(f, true).unwrap();
        let MeshSize::Field(f) = &s.bodies[0].mesh_size else { panic!("a field") };
        assert_eq!((f.near, f.far, f.from, f.to), (0.001, 0.004, 0.005, 0.04));
        assert_eq!(
            f.around,
            vec![Feature::Point([0.05, 0.1]), Feature::Segment([[0.04, 0.1], [0.06, 0.1]]), Feature::Excavation]
        );
        assert_eq!(s.bodies[0].mesh_size.min(), 0.001);
        // The default contact distance follows the smallest size: half of `near`.
        assert_eq!(s.nominal_contact_distance(), 0.0005);
        // The Threshold law: near within `from`, far beyond `to`, linear in between.
        let ex = s.excavation.as_ref().map(|e| e.polygon.as_slice());
        assert_eq!(f.size_at([0.05, 0.097], ex), 0.001);
        assert_eq!(f.size_at([0.05, 0.06], ex), 0.001, "on the excavation outline");
        assert!((f.size_at([0.05, 0.05], ex) - (0.001 + 0.003 * 5.0 / 35.0)).abs() < 1e-15, "10 mm inside it");
        assert!((f.size_at_distance(0.0225) - 0.0025).abs() < 1e-15, "half way");
        assert_eq!(f.size_at_distance(0.5), 0.004);
    }

    #[test]
    fn size_field_errors_name_the_key() {
        let key = |edit: fn(&mut serde_json::Value), excavation: bool| {
            let mut f = field();
            edit(&mut f);
            match with_size(f, excavation) {
                Ok(_) => (String::new(), "parsed".to_string()),
                Err(e) => (e.key.clone(), e.to_string()),
            }
        };
        assert_eq!(key(|f| f["near"] = 0.0.into(), false).0, "bodies[0].mesh_size.near");
        assert_eq!(key(|f| f["near"] = (-1e-3).into(), false).0, "bodies[0].mesh_size.near");
        assert_eq!(key(|f| f["far"] = 0.0005.into(), false).0, "bodies[0].mesh_size.far");
        assert_eq!(key(|f| f["to"] = 0.005.into(), false).0, "bodies[0].mesh_size.to");
        assert_eq!(key(|f| f["from"] = (-0.001).into(), false).0, "bodies[0].mesh_size.from");
        assert_eq!(key(|f| f["around"] = serde_json::json!([]), false).0, "bodies[0].mesh_size.around");
        let (k, m) = key(|f| f["nera"] = 0.001.into(), false);
        assert_eq!(k, "bodies[0].mesh_size.nera", "{m}");
        let (k, m) = key(|f| f.as_object_mut().unwrap().remove("far").map(|_| ()).unwrap_or(()), false);
        assert_eq!(k, "bodies[0].mesh_size", "{m}");
        assert!(m.contains("far"), "{m}");
        assert_eq!(key(|f| f["near"] = "fine".into(), false).0, "bodies[0].mesh_size.near");
        assert_eq!(key(|f| f["around"][1] = "excavation".into(), false).0, "bodies[0].mesh_size.around[1]");
        assert_eq!(key(|f| f["around"][1] = "excavation".into(), true).0, "", "with an excavation it parses");
        assert_eq!(
            key(|f| f["around"][0] = serde_json::json!({"pont": [0, 0]}), false).0,
            "bodies[0].mesh_size.around[0]"
        );
        assert_eq!(
            key(|f| f["around"][1] = serde_json::json!({"segment": [[0.01, 0.1], [0.01, 0.1]]}), false).0,
            "bodies[0].mesh_size.around[1].segment"
        );
        assert_eq!(
            key(|f| f["around"][0]["point"] = serde_json::json!([0.0]), false).0,
            "bodies[0].mesh_size.around[0].point"
        );
        let (k, m) = key(|f| f["around"] = "excavation".into(), true);
        assert_eq!(k, "bodies[0].mesh_size.around", "{m}");
        let e = with_size(serde_json::json!(true), false).unwrap_err();
        assert_eq!(e.key, "bodies[0].mesh_size");
        assert!(e.message.contains("a number (m) or a size field"), "{e}");
    }

    #[test]
    fn the_cell_estimate_integrates_the_field() {
        // A 0.1 m square: 1e-5 m everywhere is 1e8 h^2 (refused), but 1e-5 m only within 1 mm
        // of one corner is a quarter disc of pi/4 1e-6 m^2, about 8e3 h^2 there (accepted).
        let e = with_size(1e-5.into(), false).unwrap_err();
        assert_eq!(e.key, "bodies[0].mesh_size");
        let f = serde_json::json!({"near": 1e-5, "far": 0.002, "from": 0.001, "to": 0.01, "around": [{"point": [0.0, 0.0]}]});
        let s = with_size(f.clone(), false).unwrap();
        let MeshSize::Field(field) = &s.bodies[0].mesh_size else { panic!() };
        let (capacity, largest) = field_capacity(field, &s.bodies[0].polygon, None);
        // The near zone alone holds (pi/4) (1e-3 / 1e-5)^2 = 7854 h^2; the far part
        // (0.01 - pi/4 0.01^2) / 0.002^2 = 2304; the ramp adds some more. The grid (0.2 mm
        // spacing, 5 samples across the near zone) is good to a few tens of percent: a typo guard.
        assert!(capacity > 0.7 * (7854.0 + 2304.0) && capacity < 3.0 * (7854.0 + 2304.0), "{capacity}");
        assert_eq!(largest, 0.002);
        // A field whose fine zone covers the body is refused like the number.
        let mut big = f.clone();
        big["from"] = 0.2.into();
        big["to"] = 0.3.into();
        assert_eq!(with_size(big, false).unwrap_err().key, "bodies[0].mesh_size");
        // Blocks per body count against the field's capacity too: a uniform 2 mm takes at
        // most 2500 blocks; the field above takes more, and refuses more than it holds.
        let blocks = |n: usize, size: serde_json::Value| {
            with(|v| {
                v["bodies"][0]["mesh_size"] = size;
                v["bodies"][0]["blocks"]["count"] = n.into();
            })
        };
        assert_eq!(blocks(3000, 0.002.into()).unwrap_err().key, "bodies[0].blocks.count");
        blocks(3000, f.clone()).unwrap();
        assert_eq!(blocks(100_000, f.clone()).unwrap_err().key, "bodies[0].blocks.count");
        // A field reaching sizes larger than the body.
        let mut coarse = f;
        coarse["far"] = 0.5.into();
        assert_eq!(with_size(coarse, false).unwrap_err().key, "bodies[0].mesh_size.far");
    }

    #[test]
    fn bodies_closer_than_the_contact_distance_are_refused() {
        // The flyer's lower edge at 0.1005 is 0.5 mm above the target: inside 1 mm.
        let e = with(|v| {
            for (i, y) in [(0, 0.1005), (1, 0.1005)] {
                v["bodies"][1]["polygon"][i][1] = y.into();
            }
        })
        .unwrap_err();
        assert!(e.message.contains("contact distance"), "{e}");
    }
}
