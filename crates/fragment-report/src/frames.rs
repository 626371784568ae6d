//! Reading the frames of dynamic.msh (DESIGN.md): the model's nodes and elements, then per
//! frame `$NodeData` `displacement` and `velocity` and `$ElementData` `state` (0 intact,
//! 1 broken, 2 failed on bonds, -1 on cells), real tag = time, integer tag = frame index.
//! Every check names what is wrong; the caller adds the file name.

use msh::{DataBlock, Mesh, TagIndex};

/// The fields this stage reads; the others (`force`, `stress`: most of the file) are blanked
/// out before parsing.
pub const FIELDS: [&str; 3] = ["displacement", "velocity", "state"];

/// Blank out (with spaces, keeping every newline so that the reader's line numbers stay
/// right) each `$NodeData` / `$ElementData` section whose field is not in `keep`. The MSH
/// reader skips blank lines. A section it cannot make sense of is left for the reader to
/// report.
pub fn drop_fields(text: String, keep: &[&str]) -> String {
    let mut bytes = text.into_bytes();
    // Line starts and ends (end excludes the newline).
    let mut lines = Vec::new();
    let mut start = 0;
    for (i, b) in bytes.iter().enumerate() {
        if *b == b'\n' {
            lines.push((start, i));
            start = i + 1;
        }
    }
    if start < bytes.len() {
        lines.push((start, bytes.len()));
    }
    let trimmed = |bytes: &[u8], (a, b): (usize, usize)| -> (usize, usize) {
        let s = &bytes[a..b];
        let lead = s.iter().take_while(|c| c.is_ascii_whitespace()).count();
        let trail = s[lead..].iter().rev().take_while(|c| c.is_ascii_whitespace()).count();
        (a + lead, b - trail)
    };
    let mut k = 0;
    while k < lines.len() {
        let (a, b) = trimmed(&bytes, lines[k]);
        let header = &bytes[a..b];
        let end: &[u8] = match header {
            b"$NodeData" => b"$EndNodeData",
            b"$ElementData" => b"$EndElementData",
            _ => {
                k += 1;
                continue;
            }
        };
        // The next two non-blank lines: the string tag count and the name.
        let mut next = (k + 1..lines.len()).filter(|&j| {
            let (a, b) = trimmed(&bytes, lines[j]);
            a < b
        });
        let name = next.nth(1).map(|j| {
            let (a, b) = trimmed(&bytes, lines[j]);
            String::from_utf8_lossy(&bytes[a..b]).trim_matches('"').to_string()
        });
        let close = (k + 1..lines.len()).find(|&j| {
            let (a, b) = trimmed(&bytes, lines[j]);
            &bytes[a..b] == end
        });
        match (name, close) {
            (Some(name), Some(close)) if !keep.contains(&name.as_str()) => {
                for &(a, b) in &lines[k..=close] {
                    bytes[a..b].fill(b' ');
                }
                k = close + 1;
            }
            (_, Some(close)) => k = close + 1,
            _ => k += 1,
        }
    }
    // Only whole lines were overwritten with ASCII, so the text is still UTF-8.
    String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// How the model's nodes and bonds are found in the state file.
pub struct Layout {
    /// Model node tags (model order).
    pub node_tags: Vec<usize>,
    /// Tags of the bond elements (model bond order: the 2-node lines in file order).
    pub bond_tags: Vec<usize>,
    node_index: TagIndex,
    element_index: TagIndex,
    /// Position of each model element tag among the bonds (usize::MAX for cells).
    bond_of_element: Vec<usize>,
}

impl Layout {
    /// The layout of model.msh, whose bonds are its 2-node lines in file order (as
    /// `chain_files::from_msh` reads them).
    pub fn new(model_mesh: &Mesh) -> Self {
        let node_tags: Vec<usize> = model_mesh.nodes.iter().map(|n| n.tag).collect();
        let bond_tags: Vec<usize> = model_mesh
            .elements
            .iter()
            .filter(|e| e.entity_dim == 1 && e.element_type == msh::LINE2)
            .map(|e| e.tag)
            .collect();
        let element_index = model_mesh.element_index();
        let mut bond_of_element = vec![usize::MAX; model_mesh.elements.len()];
        for (b, t) in bond_tags.iter().enumerate() {
            if let Some(e) = element_index.get(*t) {
                bond_of_element[e] = b;
            }
        }
        Layout { node_index: model_mesh.node_index(), element_index, node_tags, bond_tags, bond_of_element }
    }

    /// Check that the state file holds the model's mesh: the same node tags, and every bond
    /// of the model as an element with the same two nodes.
    pub fn check_mesh(&self, model_mesh: &Mesh, state: &Mesh) -> Result<(), String> {
        let index = state.node_index();
        if state.nodes.len() != self.node_tags.len() || self.node_tags.iter().any(|t| index.get(*t).is_none()) {
            return Err(format!(
                "holds {} nodes, but the model has {}: it is not a state of this model",
                state.nodes.len(),
                self.node_tags.len()
            ));
        }
        let elements = state.element_index();
        for t in &self.bond_tags {
            let want = &model_mesh.elements[self.element_index.get(*t).expect("own tag")].nodes;
            match elements.get(*t) {
                Some(e) if &state.elements[e].nodes == want => {}
                Some(_) => {
                    return Err(format!(
                        "element {t} joins other nodes than bond {t} of the model: it is not a state of this model"
                    ));
                }
                None => {
                    return Err(format!(
                        "has no element {t}, a bond of the model ({} elements, the model has {}): it is not a state of this model",
                        state.elements.len(),
                        model_mesh.elements.len()
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The frames of a state file: the distinct integer tags of its `state` blocks, ascending,
/// with the time of each.
pub fn frame_list(state: &Mesh) -> Result<Vec<(i64, f64)>, String> {
    let mut frames: Vec<(i64, f64)> =
        state.element_data.iter().filter(|b| b.name == "state").map(|b| (b.step, b.time)).collect();
    if frames.is_empty() {
        return Err("no $ElementData \"state\": not a state file (solve-dynamic writes one per frame)".into());
    }
    frames.sort_by_key(|f| f.0);
    frames.dedup_by_key(|f| f.0);
    Ok(frames)
}

/// A frame's fields in model order.
pub struct Frame {
    /// The frame index (integer tag).
    pub index: i64,
    /// Its time (s).
    pub time: f64,
    /// Per node (m).
    pub displacement: Vec<[f64; 2]>,
    /// Per node (m/s).
    pub velocity: Vec<[f64; 2]>,
    /// Per bond: 0 intact, 1 broken, 2 failed.
    pub state: Vec<u8>,
}

fn block<'a>(blocks: &'a [DataBlock], name: &str, index: i64, section: &str) -> Result<&'a DataBlock, String> {
    blocks
        .iter()
        .find(|b| b.name == name && b.step == index)
        .ok_or_else(|| format!("frame {index} has no ${section} \"{name}\""))
}

impl Layout {
    fn node_vectors(&self, b: &DataBlock, index: i64) -> Result<Vec<[f64; 2]>, String> {
        if b.components < 2 {
            return Err(format!("\"{}\" at frame {index} has {} components, expected 3", b.name, b.components));
        }
        let n = self.node_tags.len();
        let mut out = vec![[f64::NAN; 2]; n];
        let mut seen = vec![false; n];
        for (tag, v) in b.iter() {
            let i = self.node_index.get(tag).ok_or_else(|| {
                format!("\"{}\" at frame {index} names node {tag}, which the model does not have", b.name)
            })?;
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(format!("\"{}\" at frame {index} is not finite at node {tag}", b.name));
            }
            out[i] = [v[0], v[1]];
            seen[i] = true;
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(format!(
                "\"{}\" at frame {index} has {} entries but the model has {n} nodes (no value for node {})",
                b.name,
                b.len(),
                self.node_tags[i]
            ));
        }
        Ok(out)
    }

    fn bond_states(&self, b: &DataBlock, index: i64) -> Result<Vec<u8>, String> {
        if b.components != 1 {
            return Err(format!("\"state\" at frame {index} has {} components, expected 1", b.components));
        }
        let mut out = vec![u8::MAX; self.bond_tags.len()];
        for (tag, v) in b.iter() {
            let e = self.element_index.get(tag).ok_or_else(|| {
                format!("\"state\" at frame {index} names element {tag}, which the model does not have")
            })?;
            let bond = self.bond_of_element[e];
            if bond == usize::MAX {
                continue; // a cell: -1
            }
            let x = v[0];
            out[bond] = if x == 0.0 {
                0
            } else if x == 1.0 {
                1
            } else if x == 2.0 {
                2
            } else {
                return Err(format!("\"state\" at frame {index} is {x} on bond {tag}, expected 0, 1 or 2"));
            };
        }
        if let Some(k) = out.iter().position(|s| *s == u8::MAX) {
            return Err(format!(
                "\"state\" at frame {index} has no value for bond {} (the model has {} bonds)",
                self.bond_tags[k],
                self.bond_tags.len()
            ));
        }
        Ok(out)
    }

    /// The fields of frame `index`.
    pub fn frame(&self, state: &Mesh, index: i64) -> Result<Frame, String> {
        let s = block(&state.element_data, "state", index, "ElementData")?;
        let u = block(&state.node_data, "displacement", index, "NodeData")?;
        let v = block(&state.node_data, "velocity", index, "NodeData")?;
        Ok(Frame {
            index,
            time: s.time,
            displacement: self.node_vectors(u, index)?,
            velocity: self.node_vectors(v, index)?,
            state: self.bond_states(s, index)?,
        })
    }
}

/// The part of a model that a state file holds (an excavation removes cells, their nodes and
/// some bonds): the model mesh restricted to the state's node and element tags, with its data
/// blocks restricted alike; `true` when anything was removed.
pub fn restrict_to_state(model: Mesh, state: &Mesh) -> (Mesh, bool) {
    let nodes: std::collections::HashSet<usize> = state.nodes.iter().map(|n| n.tag).collect();
    let elements: std::collections::HashSet<usize> = state.elements.iter().map(|e| e.tag).collect();
    // An excavation removes cells: a state that lacks no cell, or holds a node or element the
    // model does not have, is left to `Layout::check_mesh` to refuse.
    let model_nodes: std::collections::HashSet<usize> = model.nodes.iter().map(|n| n.tag).collect();
    let model_elements: std::collections::HashSet<usize> = model.elements.iter().map(|e| e.tag).collect();
    let subset = nodes.is_subset(&model_nodes) && elements.is_subset(&model_elements);
    let cells_removed = model.elements.iter().any(|e| e.entity_dim == 2 && !elements.contains(&e.tag));
    if !subset || !cells_removed || nodes.is_empty() {
        return (model, false);
    }
    let keep = |b: &msh::DataBlock, set: &std::collections::HashSet<usize>| {
        let mut out = msh::DataBlock::new(b.name.clone(), b.time, b.step, b.components);
        for (t, v) in b.iter() {
            if set.contains(&t) {
                out.push(t, v);
            }
        }
        out
    };
    let out = Mesh {
        nodes: model.nodes.iter().filter(|n| nodes.contains(&n.tag)).cloned().collect(),
        elements: model.elements.iter().filter(|e| elements.contains(&e.tag)).cloned().collect(),
        node_data: model.node_data.iter().map(|b| keep(b, &nodes)).collect(),
        element_data: model.element_data.iter().map(|b| keep(b, &elements)).collect(),
        ..model
    };
    (out, true)
}

/// Lumped masses from the remaining cells (rho V_c shared equally by a cell's nodes), for a
/// model an excavation has cut.
pub fn lump_masses(model: &mut dvib::Model, s: &scenario::Scenario) {
    let densities: Vec<f64> = s.materials.values().map(|m| m.density).collect();
    let mut mass = vec![0.0; model.nodes.len()];
    for c in &model.cells {
        let share = densities.get(c.material).copied().unwrap_or(0.0) * c.volume / c.nodes.len() as f64;
        for &i in &c.nodes {
            mass[i] += share;
        }
    }
    model.mass = mass;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropped_fields_become_blank_lines() {
        let text = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$ElementData\n1\n\"stress\"\n1\n0\n3\n0\n9\n0\n$EndElementData\n$NodeData\n1\n\"velocity\"\n1\n0\n3\n0\n3\n0\n$EndNodeData\n";
        let out = drop_fields(text.to_string(), &FIELDS);
        assert_eq!(out.len(), text.len());
        assert_eq!(out.lines().count(), text.lines().count());
        assert!(!out.contains("stress") && !out.contains("$ElementData") && out.contains("\"velocity\""));
        assert!(out.lines().nth(3).unwrap().trim().is_empty());
    }
}
