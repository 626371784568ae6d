//! dynamic.msh and dynamic.json: the model mesh once, then per frame the fields of DESIGN.md
//! as MSH data blocks (real tag = time, integer tag = frame index, as gmsh numbers steps).
//! Element data covers every element in file order (meshio reads it by position): cells get
//! -1 for `state` and 0 for `force`, bonds 0 for `stress`.

use msh::{DataBlock, DataSection, Mesh};
use solve::{ExplicitSolver, SolveError};
use stage::StageError;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Element tags of the model's cells and bonds, in model order (= file order).
pub struct FileLayout {
    node_tags: Vec<usize>,
    cell_tags: Vec<usize>,
    bond_tags: Vec<usize>,
    /// Per bond its nodes and its (cell, weight) shares of the cell stress, per cell V_c.
    bond_nodes: Vec<[usize; 2]>,
    shares: Vec<Vec<(usize, f64)>>,
    volumes: Vec<f64>,
}

impl FileLayout {
    /// `bond_tags`: the element tag of each model bond, model order.
    pub fn new(model: &dvib::Model, bond_tags: Vec<usize>) -> Self {
        FileLayout {
            node_tags: model.node_tags.clone(),
            cell_tags: model.cells.iter().map(|c| c.tag).collect(),
            bond_tags,
            bond_nodes: model.bonds.iter().map(|b| b.nodes).collect(),
            shares: model.stress_shares(),
            volumes: model.cells.iter().map(|c| c.volume).collect(),
        }
    }

    /// Virial cell stress (Pa) `(1 / V_c) sum_b w_bc f_b l_b n (x) n`, merged bonds shared by
    /// their cells (`Model::stress_shares`), as static.msh writes it: [xx, xy, yy] per cell.
    fn cell_stress(&self, x: &[[f64; 2]], force: &[f64]) -> Vec<[f64; 3]> {
        let mut sigma = vec![[0.0; 3]; self.volumes.len()];
        for ((&[i, j], w), &f) in self.bond_nodes.iter().zip(&self.shares).zip(force) {
            let d = [x[j][0] - x[i][0], x[j][1] - x[i][1]];
            let l = d[0].hypot(d[1]);
            if !(l > 0.0) {
                continue;
            }
            let g = f / l;
            for &(c, weight) in w {
                sigma[c][0] += weight * g * d[0] * d[0];
                sigma[c][1] += weight * g * d[0] * d[1];
                sigma[c][2] += weight * g * d[1] * d[1];
            }
        }
        for (s, v) in sigma.iter_mut().zip(&self.volumes) {
            for c in s.iter_mut() {
                *c /= v;
            }
        }
        sigma
    }
}

/// The element tags of the bonds of a model file, in file (= model) order.
pub fn bond_tags(mesh: &Mesh) -> Vec<usize> {
    mesh.elements.iter().filter(|e| e.entity_dim == 1).map(|e| e.tag).collect()
}

/// The time of each frame: 0, interval, 2 interval, ..., and the end of the run.
pub fn frame_times(duration: f64, interval: f64) -> Vec<f64> {
    let frames = (duration / interval).floor() as u64;
    let mut out: Vec<f64> = (0..=frames).map(|k| k as f64 * interval).collect();
    if duration - out[out.len() - 1] > 1e-9 * duration {
        out.push(duration);
    }
    out
}

/// Streams dynamic.msh into a temporary file that is renamed into place when complete.
pub struct FrameWriter {
    tmp: PathBuf,
    /// None once finished.
    w: Option<BufWriter<File>>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> StageError + '_ {
    move |e| StageError::run(format!("cannot write {}: {e}", path.display()))
}

impl FrameWriter {
    /// Write the mesh (nodes, cells, bonds, groups; no model data) to a temporary file: the
    /// nodes and elements of the layout only (an excavation removes some), in file order.
    pub fn create(output: &Path, model_mesh: &Mesh, l: &FileLayout) -> Result<Self, StageError> {
        let tmp = stage::temporary_beside(output);
        let file = File::create(&tmp).map_err(io(&tmp))?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        let nodes: std::collections::HashSet<usize> = l.node_tags.iter().copied().collect();
        let elements: std::collections::HashSet<usize> = l.cell_tags.iter().chain(&l.bond_tags).copied().collect();
        let mesh = Mesh {
            node_data: vec![],
            element_data: vec![],
            nodes: model_mesh.nodes.iter().filter(|n| nodes.contains(&n.tag)).cloned().collect(),
            elements: model_mesh.elements.iter().filter(|e| elements.contains(&e.tag)).cloned().collect(),
            ..model_mesh.clone()
        };
        msh::write(&mesh, &mut w).map_err(io(&tmp))?;
        Ok(FrameWriter { tmp, w: Some(w) })
    }

    /// Append one frame of the solver's current state.
    pub fn frame(&mut self, l: &FileLayout, s: &ExplicitSolver, index: i64) -> Result<(), StageError> {
        let t = s.time();
        let tmp = self.tmp.clone();
        let Some(w) = self.w.as_mut() else { return Err(StageError::run("frame after finish")) };
        let node_vec = |name: &str, v: Vec<[f64; 2]>| {
            let mut b = DataBlock::new(name, t, index, 3);
            for (tag, x) in l.node_tags.iter().zip(v) {
                b.push(*tag, &[x[0], x[1], 0.0]);
            }
            b
        };
        let blocks = [
            (DataSection::Node, node_vec("displacement", s.displacements())),
            (DataSection::Node, node_vec("velocity", s.velocities())),
        ];
        for (section, b) in &blocks {
            msh::write_data_block(&mut *w, *section, b).map_err(io(&tmp))?;
        }
        let mut state = DataBlock::new("state", t, index, 1);
        let mut force = DataBlock::new("force", t, index, 1);
        let mut stress = DataBlock::new("stress", t, index, 9);
        let forces = s.bond_forces();
        for (&tag, sig) in l.cell_tags.iter().zip(l.cell_stress(&s.positions(), &forces)) {
            state.push(tag, &[-1.0]);
            force.push(tag, &[0.0]);
            stress.push(tag, &[sig[0], sig[1], 0.0, sig[1], sig[2], 0.0, 0.0, 0.0, 0.0]);
        }
        for ((&tag, st), f) in l.bond_tags.iter().zip(s.bond_states()).zip(forces) {
            state.push(tag, &[st.code() as f64]);
            force.push(tag, &[f]);
            stress.push(tag, &[0.0; 9]);
        }
        for b in [&state, &force, &stress] {
            msh::write_data_block(&mut *w, DataSection::Element, b).map_err(io(&tmp))?;
        }
        Ok(())
    }

    /// Flush and rename the file to `path`.
    pub fn finish_as(mut self, path: &Path) -> Result<(), StageError> {
        let tmp = self.tmp.clone();
        let Some(w) = self.w.take() else { return Err(StageError::run("finished twice")) };
        let file = w.into_inner().map_err(|e| io(&tmp)(e.into_error()))?;
        file.sync_all().map_err(io(&tmp))?;
        std::fs::rename(&tmp, path).map_err(io(&tmp))
    }
}

impl Drop for FrameWriter {
    fn drop(&mut self) {
        // A writer dropped without finish_as (an error) leaves no temporary file behind.
        if self.w.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// dynamic.json (DESIGN.md keys), plus the energy balance error and, after a failure, why.
pub fn summary(
    s: &ExplicitSolver,
    dt: f64,
    bound: Option<f64>,
    nodes: usize,
    bonds: usize,
    wall: f64,
    failure: Option<&SolveError>,
) -> serde_json::Value {
    let history = s.history();
    let total = |r: &solve::HistoryRecord| r.kinetic + r.strain + r.contact + r.dissipated - r.external_work;
    // The balance error relative to the largest energy the run held or received.
    let scale =
        history.iter().map(|r| r.kinetic.abs().max(r.strain.abs()).max(r.external_work.abs())).fold(0.0f64, f64::max);
    // The largest drift of the conserved total over the frames, relative to that scale.
    let balance = match history.first() {
        Some(a) if scale > 0.0 => history.iter().map(|r| (total(r) - total(a)).abs()).fold(0.0, f64::max) / scale,
        _ => 0.0,
    };
    let updates = s.steps() as f64 * bonds as f64;
    let _ = dt;
    serde_json::json!({
        "dt": dt,
        "dt_final": s.dt(),
        "dt_stable": bound,
        "contact": s.contact_summary().zip(s.contact_bound_exceeded()).map(|((active, deepest, friction), (above, lowest))| serde_json::json!({
            "active": active, "deepest_penetration": deepest, "friction_work": friction,
            "passes_cut": s.contact_passes_cut(),
            "rebuilds_with_bound_below_dt": above,
            "lowest_bound_below_dt": if above > 0 { Some(lowest) } else { None },
        })),
        "steps": s.steps(),
        "nodes": nodes,
        "bonds": bonds,
        "wall_seconds": wall,
        "bond_updates_per_second": if wall > 0.0 { updates / wall } else { 0.0 },
        "threads": s.threads(),
        "energy_balance_error": balance,
        "error": failure.map(|e| e.to_string()),
        "history": history,
    })
}
