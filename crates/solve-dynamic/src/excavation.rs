//! The state the dynamic stage starts from after a static stage (PHYSICS.md section 4,
//! "Excavation"): the static displacements and bond states, with the cells of the excavation
//! region (by centroid) removed together with their share of every bond and of the lumped
//! mass; nodes left without cells are removed.

use dvib::{BondKind, BondState, Model};
use msh::{DataSection, Mesh};
use scenario::polygon::{self, Location};
use scenario::{InterBlockRule, Scenario};

/// The initial state of a dynamic run, in the (excavated) model's order.
pub struct Initial {
    pub model: Model,
    /// Element tags of the remaining bonds, model order (for writing frames).
    pub bond_tags: Vec<usize>,
    pub displacement: Vec<[f64; 2]>,
    pub state: Vec<BondState>,
    /// Cells, bonds and nodes removed.
    pub removed: [usize; 3],
}

/// The last block of a field in a state file.
fn last<'a>(m: &'a Mesh, section: DataSection, name: &str) -> Result<&'a msh::DataBlock, String> {
    let blocks = match section {
        DataSection::Node => &m.node_data,
        DataSection::Element => &m.element_data,
    };
    blocks.iter().rfind(|b| b.name == name).ok_or_else(|| format!("no ${} field \"{name}\"", section.name()))
}

/// Read the static state (displacement per node tag, state per bond tag) and excavate.
pub fn from_static(s: &Scenario, model: Model, bond_tags: Vec<usize>, state_file: &Mesh) -> Result<Initial, String> {
    let disp = last(state_file, DataSection::Node, "displacement")?;
    let st = last(state_file, DataSection::Element, "state")?;
    if disp.components != 3 || st.components != 1 {
        return Err("fields `displacement` (3 components) and `state` (1) expected".into());
    }
    let node_pos: std::collections::HashMap<usize, usize> =
        disp.tags.iter().enumerate().map(|(i, t)| (*t, i)).collect();
    let mut displacement = Vec::with_capacity(model.nodes.len());
    for t in &model.node_tags {
        let i = *node_pos
            .get(t)
            .ok_or_else(|| format!("`displacement` has no value for node {t}: a state of another model?"))?;
        let v = disp.value(i);
        displacement.push([v[0], v[1]]);
    }
    let bond_pos: std::collections::HashMap<usize, usize> = st.tags.iter().enumerate().map(|(i, t)| (*t, i)).collect();
    let mut state = Vec::with_capacity(bond_tags.len());
    for t in &bond_tags {
        let i = *bond_pos
            .get(t)
            .ok_or_else(|| format!("`state` has no value for bond element {t}: a state of another model?"))?;
        let code = st.value(i)[0];
        state.push(
            BondState::from_code(code as u8)
                .filter(|_| code.fract() == 0.0 && code >= 0.0)
                .ok_or_else(|| format!("bond element {t} has state {code}, expected 0, 1 or 2"))?,
        );
    }
    let Some(ex) = &s.excavation else {
        return Ok(Initial { model, bond_tags, displacement, state, removed: [0; 3] });
    };
    excavate(s, model, bond_tags, displacement, state, &ex.polygon)
}

fn excavate(
    s: &Scenario,
    mut model: Model,
    bond_tags: Vec<usize>,
    displacement: Vec<[f64; 2]>,
    state: Vec<BondState>,
    region: &[[f64; 2]],
) -> Result<Initial, String> {
    let materials = s.material_list();
    let lambda = s.plane.lambda();
    // Bond index by (node pair, kind).
    let index: std::collections::HashMap<([usize; 2], BondKind), usize> =
        model.bonds.iter().enumerate().map(|(b, x)| ((x.nodes, x.kind), b)).collect();
    let mut removed_k = vec![0.0; model.bonds.len()];
    let mut keep_cell = vec![true; model.cells.len()];
    for (ci, c) in model.cells.iter().enumerate() {
        let n = c.nodes.len() as f64;
        let g = c.nodes.iter().fold([0.0, 0.0], |a, &i| [a[0] + model.nodes[i][0] / n, a[1] + model.nodes[i][1] / n]);
        if polygon::locate(g, region, 0.0) != Location::Inside {
            continue;
        }
        keep_cell[ci] = false;
        let m = materials[c.material].1;
        let nc = c.nodes.len();
        let pairs = (nc * (nc - 1) / 2) as f64;
        let cut = c.nodes.iter().any(|&i| model.block[i] != model.block[c.nodes[0]]);
        for &i in &c.nodes {
            model.mass[i] -= m.density * c.volume / n;
        }
        for a in 0..nc {
            for b in a + 1..nc {
                let (i, j) = (c.nodes[a].min(c.nodes[b]), c.nodes[a].max(c.nodes[b]));
                let inter = match s.inter_block_rule {
                    InterBlockRule::Bond => model.block[i] != model.block[j],
                    InterBlockRule::Cell => cut,
                };
                let (kind, e) = match (inter, &m.inter) {
                    (true, Some(x)) => (BondKind::Inter, x.e),
                    _ => (BondKind::Intra, m.intra.e),
                };
                let l0 = (model.nodes[j][0] - model.nodes[i][0]).hypot(model.nodes[j][1] - model.nodes[i][1]);
                if let Some(&bi) = index.get(&([i, j], kind)) {
                    removed_k[bi] += lambda * e * c.volume / (pairs * l0 * l0);
                }
            }
        }
    }
    let removed_cells = keep_cell.iter().filter(|k| !**k).count();
    // Bonds: keep those with a remaining share (relative to their stiffness, to round-off).
    let mut bonds = Vec::new();
    let (mut tags, mut states) = (Vec::new(), Vec::new());
    for (b, bond) in model.bonds.iter().enumerate() {
        let left = bond.stiffness - removed_k[b];
        if left > 1e-9 * bond.stiffness {
            let mut kept = bond.clone();
            kept.stiffness = left;
            bonds.push(kept);
            tags.push(bond_tags[b]);
            states.push(state[b]);
        }
    }
    let removed_bonds = model.bonds.len() - bonds.len();
    // A merged bond whose owning cell was removed is owned by a remaining cell holding it.
    let mut owner: std::collections::HashMap<[usize; 2], usize> = std::collections::HashMap::new();
    for (c, _) in model.cells.iter().zip(&keep_cell).filter(|(_, k)| **k) {
        let nc = c.nodes.len();
        for a in 0..nc {
            for b in a + 1..nc {
                let (i, j) = (c.nodes[a].min(c.nodes[b]), c.nodes[a].max(c.nodes[b]));
                owner.entry([i, j]).or_insert(c.tag);
            }
        }
    }
    let removed_tags: std::collections::HashSet<usize> =
        model.cells.iter().zip(&keep_cell).filter(|(_, k)| !**k).map(|(c, _)| c.tag).collect();
    for b in bonds.iter_mut().filter(|b| removed_tags.contains(&b.cell)) {
        b.cell = *owner.get(&b.nodes).ok_or("a bond kept after excavation lies in no remaining cell")?;
    }
    // Nodes: keep those some remaining cell holds, renumbered in order.
    let mut used = vec![false; model.nodes.len()];
    let cells: Vec<dvib::Cell> =
        model.cells.iter().zip(&keep_cell).filter(|(_, k)| **k).map(|(c, _)| c.clone()).collect();
    for c in &cells {
        for &i in &c.nodes {
            used[i] = true;
        }
    }
    let mut new_index = vec![usize::MAX; model.nodes.len()];
    let mut next = 0;
    for (i, u) in used.iter().enumerate() {
        if *u {
            new_index[i] = next;
            next += 1;
        }
    }
    let pick =
        |v: &Vec<[f64; 2]>| -> Vec<[f64; 2]> { v.iter().zip(&used).filter(|(_, u)| **u).map(|(x, _)| *x).collect() };
    let out = Model {
        node_tags: model.node_tags.iter().zip(&used).filter(|(_, u)| **u).map(|(x, _)| *x).collect(),
        nodes: pick(&model.nodes),
        mass: model.mass.iter().zip(&used).filter(|(_, u)| **u).map(|(x, _)| x.max(0.0)).collect(),
        body: model.body.iter().zip(&used).filter(|(_, u)| **u).map(|(x, _)| *x).collect(),
        block: model.block.iter().zip(&used).filter(|(_, u)| **u).map(|(x, _)| *x).collect(),
        cells: cells
            .into_iter()
            .map(|mut c| {
                c.nodes.iter_mut().for_each(|i| *i = new_index[*i]);
                c
            })
            .collect(),
        bonds: bonds
            .into_iter()
            .map(|mut b| {
                b.nodes = [new_index[b.nodes[0]], new_index[b.nodes[1]]];
                b
            })
            .collect(),
    };
    if out.bonds.iter().any(|b| b.nodes.contains(&usize::MAX)) {
        return Err("a bond kept after excavation joins a removed node (inconsistent model)".into());
    }
    let removed_nodes = model.nodes.len() - out.nodes.len();
    Ok(Initial {
        model: out,
        bond_tags: tags,
        displacement: pick(&displacement),
        state: states,
        removed: [removed_cells, removed_bonds, removed_nodes],
    })
}
