//! The blocks of every body: blocks.json's content (docs/files.md field names), how it is made from
//! a scenario, and the checks a hand-edited file must pass before nodes are assigned to it.

use crate::{GeometryError, err, seeds};
use scenario::Scenario;
use scenario::polygon::{self, Point};
use serde::{Deserialize, Serialize};

/// One Voronoi block: a seed's cell clipped to its body (or one piece of it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Global block id (across bodies).
    pub id: usize,
    /// The seed whose cell this is (m).
    pub seed: Point,
    /// Counter-clockwise outline (m).
    pub polygon: Vec<Point>,
    /// Area (m^2).
    pub area: f64,
    /// Ids of the blocks sharing an edge with this one.
    pub neighbours: Vec<usize>,
}

/// The blocks of one body (empty when the body has none).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyBlocks {
    pub name: String,
    /// Seeds used (after relaxation).
    #[serde(default)]
    pub seeds: usize,
    /// Extra blocks made where a non-convex outline cuts one cell into several pieces.
    #[serde(default)]
    pub outline_pieces: usize,
    pub blocks: Vec<Block>,
}

/// blocks.json: per body, its blocks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockSet {
    pub bodies: Vec<BodyBlocks>,
}

/// blocks.json's text read and checked against the scenario (every stage that reads
/// blocks.json reads it here): a JSON error names the key path; see [`check`] for the rest.
pub fn parse(text: &str, s: &Scenario) -> Result<BlockSet, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let blocks: BlockSet = serde_path_to_error::deserialize(de).map_err(|e| format!("{}: {}", e.path(), e.inner()))?;
    check(s, &blocks).map_err(|e| e.to_string())?;
    Ok(blocks)
}

/// Make the blocks of every body of a scenario (voronoi-gen).
pub fn generate(s: &Scenario) -> Result<BlockSet, GeometryError> {
    let mut next_id = 0;
    let mut bodies = Vec::with_capacity(s.bodies.len());
    for (bi, body) in s.bodies.iter().enumerate() {
        let key = format!("bodies[{bi}].blocks");
        let Some(spec) = &body.blocks else {
            bodies.push(BodyBlocks { name: body.name.clone(), seeds: 0, outline_pieces: 0, blocks: vec![] });
            continue;
        };
        let mut pts = match (&spec.seeds, spec.count, spec.seed) {
            (Some(given), _, _) => given.clone(),
            (None, Some(count), Some(seed)) => seeds::draw(&body.polygon, count, seed),
            _ => return Err(err(key, "needs `count` with `seed`, or `seeds`")),
        };
        seeds::relax(&body.polygon, &mut pts, spec.relax, &key)?;
        let cells = cgal_bridge::clipped_voronoi(&pts, &body.polygon)
            .map_err(|e| err(&key, format!("Voronoi diagram failed: {e}")))?;
        let first = next_id;
        let blocks: Vec<Block> = cells
            .iter()
            .enumerate()
            .map(|(i, c)| Block {
                id: first + i,
                seed: pts[c.seed],
                polygon: c.polygon.clone(),
                area: c.area,
                neighbours: c.neighbours.iter().map(|n| first + n).collect(),
            })
            .collect();
        next_id += blocks.len();
        bodies.push(BodyBlocks {
            name: body.name.clone(),
            seeds: pts.len(),
            outline_pieces: blocks.len() - pts.len(),
            blocks,
        });
    }
    Ok(BlockSet { bodies })
}

/// Check that a (possibly hand-edited) block set fits its scenario: one entry per body in
/// order, ids 0.. in order, simple counter-clockwise polygons inside their body whose areas
/// add up to the body's. Overlaps and gaps that hide from the area sum are caught when nodes
/// are located (see `locate`).
pub fn check(s: &Scenario, set: &BlockSet) -> Result<(), GeometryError> {
    if set.bodies.len() != s.bodies.len() {
        return Err(err("bodies", format!("{} bodies, but the scenario has {}", set.bodies.len(), s.bodies.len())));
    }
    let mut next_id = 0;
    for (bi, (bb, body)) in set.bodies.iter().zip(&s.bodies).enumerate() {
        let key = format!("bodies[{bi}]");
        if bb.name != body.name {
            return Err(err(
                format!("{key}.name"),
                format!("'{}', but the scenario's body is '{}'", bb.name, body.name),
            ));
        }
        if body.blocks.is_none() && !bb.blocks.is_empty() {
            return Err(err(format!("{key}.blocks"), format!("body '{}' has no blocks in the scenario", body.name)));
        }
        if body.blocks.is_some() && bb.blocks.is_empty() {
            return Err(err(format!("{key}.blocks"), format!("body '{}' needs its blocks", body.name)));
        }
        let body_area = polygon::signed_area(&body.polygon);
        let tol = 1e-9 * body_area.sqrt();
        let mut sum = 0.0;
        for (k, b) in bb.blocks.iter().enumerate() {
            let bk = format!("{key}.blocks[{k}]");
            if b.id != next_id {
                return Err(err(format!("{bk}.id"), format!("expected id {next_id}, found {}", b.id)));
            }
            next_id += 1;
            if b.polygon.len() < 3 || b.polygon.iter().flatten().any(|v| !v.is_finite()) {
                return Err(err(format!("{bk}.polygon"), "needs at least 3 finite vertices"));
            }
            if !cgal_bridge::is_simple(&b.polygon) {
                return Err(err(format!("{bk}.polygon"), "the polygon is not simple"));
            }
            let area = cgal_bridge::signed_area(&b.polygon);
            if area <= 0.0 {
                return Err(err(format!("{bk}.polygon"), "the polygon is clockwise; blocks are counter-clockwise"));
            }
            if (area - b.area).abs() > 1e-9 * area {
                return Err(err(format!("{bk}.area"), format!("{} but its polygon has area {area}", b.area)));
            }
            if let Some(p) =
                b.polygon.iter().find(|p| polygon::locate(**p, &body.polygon, tol) == polygon::Location::Outside)
            {
                return Err(err(format!("{bk}.polygon"), format!("vertex {p:?} lies outside body '{}'", body.name)));
            }
            sum += area;
        }
        if !bb.blocks.is_empty() && (sum - body_area).abs() > 1e-9 * body_area {
            return Err(err(
                format!("{key}.blocks"),
                format!(
                    "the block areas sum to {sum} m^2 but body '{}' has {body_area} m^2: blocks overlap or leave a gap",
                    body.name
                ),
            ));
        }
    }
    Ok(())
}
