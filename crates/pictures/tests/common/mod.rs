//! Constructed states on a real model: the small scene's model.msh (data/golden/small, the
//! output of voronoi-gen, dvib-mesh and classify-bonds on tests/scenes/small.json, which the
//! chain's golden test keeps equal to what the stages write), with bonds broken by hand, and
//! dynamic.msh-shaped files of such states. Shared by the report and fragment-report tests.
#![allow(dead_code)]

use dvib::{BondKind, Model};
use math::Vector;
use msh::{DataBlock, DataSection, Mesh};
use std::path::PathBuf;

/// The workspace root.
pub fn root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().and_then(|p| p.parent()).expect("crates/<name> sits two levels down").to_path_buf()
}

/// The real model of tests/scenes/small.json: 56 nodes, a 6-block target and a flyer.
pub struct Small {
    pub dir: PathBuf,
    pub mesh: Mesh,
    pub model: Model,
    pub blocks: usize,
}

/// Read the small scene's model (thickness 1 m, as small.json says).
pub fn small() -> Small {
    let dir = root().join("data/golden/small");
    let text = std::fs::read_to_string(dir.join("model.msh")).expect("data/golden/small/model.msh");
    let mesh = msh::read(&text).expect("model.msh reads");
    let model = chain_files::from_msh(&mesh, 1.0).expect("model.msh is a model");
    let blocks = (model.block.iter().copied().max().unwrap_or(-1) + 1) as usize;
    Small { dir, mesh, model, blocks }
}

/// The state code that breaking a bond gives: 1 (broken) intra, 2 (failed) inter.
pub fn broken(kind: BondKind) -> u8 {
    match kind {
        BondKind::Intra => 1,
        BondKind::Inter => 2,
    }
}

/// The nodes of block `b`.
pub fn block_nodes(model: &Model, b: i64) -> Vec<usize> {
    (0..model.nodes.len()).filter(|&i| model.block[i] == b).collect()
}

/// Free block `b` from everything around it: break every bond with one node inside it.
pub fn free_block(model: &Model, b: i64, state: &mut [u8]) {
    for (k, bond) in model.bonds.iter().enumerate() {
        if (model.block[bond.nodes[0]] == b) != (model.block[bond.nodes[1]] == b) {
            state[k] = broken(bond.kind);
        }
    }
}

/// Free block `b` and cut it in two along the vertical line through the mean x of its nodes:
/// break its bonds that cross the line. Returns its nodes left and right of the line.
pub fn cut_block(model: &Model, b: i64, state: &mut [u8]) -> (Vec<usize>, Vec<usize>) {
    free_block(model, b, state);
    let nodes = block_nodes(model, b);
    let x = nodes.iter().map(|&i| model.nodes[i][0]).sum::<f64>() / nodes.len() as f64;
    let left = |i: usize| model.nodes[i][0] < x;
    for (k, bond) in model.bonds.iter().enumerate() {
        let [i, j] = bond.nodes;
        if model.block[i] == b && model.block[j] == b && left(i) != left(j) {
            state[k] = broken(bond.kind);
        }
    }
    nodes.iter().partition(|&&i| left(i))
}

/// Sum of the masses of some nodes.
pub fn mass_of(model: &Model, nodes: &[usize]) -> f64 {
    nodes.iter().map(|&i| model.mass[i]).sum()
}

/// One frame of a constructed state.
#[derive(Clone)]
pub struct FrameSpec {
    pub time: f64,
    pub displacement: Vec<Vector>,
    pub velocity: Vec<Vector>,
    pub state: Vec<u8>,
}

impl FrameSpec {
    /// At rest, nothing broken.
    pub fn rest(model: &Model, time: f64) -> Self {
        let n = model.nodes.len();
        FrameSpec {
            time,
            displacement: vec![Vector::zeros(); n],
            velocity: vec![Vector::zeros(); n],
            state: vec![0; model.bonds.len()],
        }
    }

    /// Move some nodes rigidly with velocity `v` since time 0: `u = v t`.
    pub fn drift(&mut self, nodes: &[usize], v: Vector) {
        for &i in nodes {
            self.velocity[i] = v;
            self.displacement[i] = v * self.time;
        }
    }
}

/// A dynamic.msh as solve-dynamic writes it: the model mesh without its data, then per frame
/// `displacement`, `velocity` (3 components) and `state`, `force`, `stress` (9) on every
/// element in file order (cells: state -1), frame index = position in `frames`.
pub fn dynamic_msh(model_mesh: &Mesh, model: &Model, frames: &[FrameSpec]) -> Vec<u8> {
    let mesh = Mesh { node_data: vec![], element_data: vec![], ..model_mesh.clone() };
    let mut out = Vec::new();
    msh::write(&mesh, &mut out).expect("write mesh");
    let bond_of: std::collections::HashMap<usize, usize> =
        model_mesh.elements.iter().filter(|e| e.entity_dim == 1).enumerate().map(|(k, e)| (e.tag, k)).collect();
    for (index, f) in frames.iter().enumerate() {
        let index = index as i64;
        let mut u = DataBlock::new("displacement", f.time, index, 3);
        let mut v = DataBlock::new("velocity", f.time, index, 3);
        for (i, tag) in model.node_tags.iter().enumerate() {
            u.push(*tag, &[f.displacement[i].x, f.displacement[i].y, 0.0]);
            v.push(*tag, &[f.velocity[i].x, f.velocity[i].y, 0.0]);
        }
        let mut state = DataBlock::new("state", f.time, index, 1);
        let mut force = DataBlock::new("force", f.time, index, 1);
        let mut stress = DataBlock::new("stress", f.time, index, 9);
        for e in &mesh.elements {
            let s = bond_of.get(&e.tag).map_or(-1.0, |&k| f.state[k] as f64);
            state.push(e.tag, &[s]);
            force.push(e.tag, &[0.0]);
            stress.push(e.tag, &[0.0; 9]);
        }
        for (section, b) in [(DataSection::Node, &u), (DataSection::Node, &v)] {
            msh::write_data_block(&mut out, section, b).expect("write block");
        }
        for b in [&state, &force, &stress] {
            msh::write_data_block(&mut out, DataSection::Element, b).expect("write block");
        }
    }
    out
}
