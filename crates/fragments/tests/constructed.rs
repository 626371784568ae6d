//! Fragments of constructed states on the real small model (see common/mod.rs): the counts,
//! masses and smashed blocks are what the construction says, and the masses always add up.

mod common;

use common::*;
use dvib::Model;
use fragments::{Census, Fragmentation, Role};
use math::Vector;

fn analyse(model: &Model, state: &[u8]) -> Fragmentation {
    let zero = vec![Vector::zeros(); model.nodes.len()];
    fragments::fragmentation(model, state, &zero, &zero).expect("a valid state")
}

fn smashed(s: &Small, f: &Fragmentation, fraction: f64) -> Vec<usize> {
    let splits = fragments::block_splits(&s.model, f, s.blocks, fraction).unwrap();
    splits.iter().filter(|b| b.smashed).map(|b| b.id).collect()
}

fn total(model: &Model) -> f64 {
    model.mass.iter().sum()
}

/// The fragment masses sum to the model's mass to 1e-12 relative.
fn assert_mass_adds_up(model: &Model, f: &Fragmentation) {
    let (sum, want) = (f.total_mass(), total(model));
    assert!((sum - want).abs() <= 1e-12 * want, "fragments hold {sum} kg, the model {want} kg");
}

/// The census of a frame of the small model (it has no supports), checked to account for
/// every piece and every kilogram (1e-12 relative).
fn census(model: &Model, f: &Fragmentation, include_unblocked: bool) -> Census {
    let c = fragments::census(model, f, &[], include_unblocked).unwrap();
    assert_eq!(c.role.len(), f.fragments.len());
    assert_eq!(c.tally.iter().map(|t| t.count).sum::<usize>(), f.fragments.len());
    let (sum, want) = (c.tally.iter().map(|t| t.mass).sum::<f64>(), total(model));
    assert!((sum - want).abs() <= 1e-12 * want, "the roles hold {sum} kg, the model {want} kg");
    c
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

/// The fragment holding node `i`.
fn of(f: &Fragmentation, i: usize) -> &fragments::Fragment {
    &f.fragments[f.label[i]]
}

/// The block with the most nodes (ties: the lowest id).
fn biggest_block(s: &Small) -> i64 {
    (0..s.blocks as i64).max_by_key(|&b| (block_nodes(&s.model, b).len(), -b)).unwrap()
}

#[test]
fn the_small_model_is_what_the_constructions_assume() {
    let s = small();
    assert_eq!((s.model.nodes.len(), s.model.bonds.len(), s.blocks), (56, 134, 6));
    assert!((0..6).all(|b| block_nodes(&s.model, b).len() >= 4), "every block has nodes");
}

#[test]
fn nothing_broken_leaves_the_two_bodies() {
    let s = small();
    let f = analyse(&s.model, &vec![0; s.model.bonds.len()]);
    assert_eq!(f.fragments.len(), 2, "target and flyer");
    assert_mass_adds_up(&s.model, &f);
    for (k, body) in [0usize, 1].iter().enumerate() {
        let nodes: Vec<usize> = (0..s.model.nodes.len()).filter(|&i| s.model.body[i] == *body).collect();
        let frag = of(&f, nodes[0]);
        assert!(nodes.iter().all(|&i| f.label[i] == frag.id), "body {body} is one fragment");
        assert!(close(frag.mass, mass_of(&s.model, &nodes)));
        assert_eq!(frag.id, k);
    }
    // The target (0.02 m square, 2400 kg/m^3, 1 m thick) and the flyer (0.01 x 0.004 m).
    assert!(close(f.fragments[0].mass, 0.96) && close(f.fragments[1].mass, 0.096));
    assert!(close(f.fragments[0].area, 0.02 * 0.02) && close(f.fragments[1].area, 0.01 * 0.004));
    assert!(close(f.fragments[0].size, (4.0 * 4e-4 / std::f64::consts::PI).sqrt()));
    assert_eq!(f.fragments[0].blocks, vec![0, 1, 2, 3, 4, 5]);
    assert!(f.fragments[1].blocks.is_empty());
    assert!(smashed(&s, &f, 0.05).is_empty());
    assert_eq!(fragments::broken_bonds(&s.model, &[0; 134]).unwrap(), fragments::BrokenBonds::default());
    // Nothing to count: the target is its own host, the flyer has no blocks.
    assert_eq!(census(&s.model, &f, false).role, vec![Role::Host, Role::Unblocked]);
    assert_eq!(census(&s.model, &f, true).role, vec![Role::Host, Role::Host]);
}

#[test]
fn a_block_cut_in_two_is_smashed_and_nothing_else() {
    let s = small();
    let b = biggest_block(&s);
    let mut state = vec![0; s.model.bonds.len()];
    let (left, right) = cut_block(&s.model, b, &mut state);
    assert!(!left.is_empty() && !right.is_empty());
    let f = analyse(&s.model, &state);
    assert_eq!(f.fragments.len(), 4, "the rest of the target, two halves of block {b}, the flyer");
    assert_mass_adds_up(&s.model, &f);
    let (l, r) = (of(&f, left[0]), of(&f, right[0]));
    assert_ne!(l.id, r.id);
    assert!(left.iter().all(|&i| f.label[i] == l.id) && right.iter().all(|&i| f.label[i] == r.id));
    assert_eq!((l.nodes, r.nodes), (left.len(), right.len()));
    assert!(close(l.mass, mass_of(&s.model, &left)) && close(r.mass, mass_of(&s.model, &right)));
    assert_eq!((l.blocks.clone(), r.blocks.clone()), (vec![b as usize], vec![b as usize]));
    let block_mass = mass_of(&s.model, &block_nodes(&s.model, b));
    let rest: Vec<usize> = (0..56).filter(|&i| s.model.body[i] == 0 && s.model.block[i] != b).collect();
    assert!(close(of(&f, rest[0]).mass, 0.96 - block_mass) || close(of(&f, rest[0]).mass, mass_of(&s.model, &rest)));
    assert!(rest.iter().all(|&i| f.label[i] == f.label[rest[0]]), "the rest of the target holds together");
    assert_eq!(smashed(&s, &f, 0.05), vec![b as usize]);
    // A smash fraction above the smaller half's share: not smashed.
    let share = l.mass.min(r.mass) / block_mass;
    assert!(share >= 0.05);
    if share * 1.01 <= 0.5 {
        assert!(smashed(&s, &f, share * 1.01).is_empty());
    }
    assert_eq!(smashed(&s, &f, share * 0.999), vec![b as usize]);
    // The rest of the target is the host; the halves are fragments if they hold a whole cell.
    let c = census(&s.model, &f, false);
    assert_eq!(c.role[of(&f, rest[0]).id], Role::Host);
    for half in [&left, &right] {
        let whole = s.model.cells.iter().any(|cell| cell.nodes.iter().all(|i| half.contains(i)));
        assert_eq!(c.role[of(&f, half[0]).id], if whole { Role::Counted } else { Role::Loose });
    }
    // The cut broke intra bonds only inside the block, the freeing inter (and intra) bonds.
    let broken = fragments::broken_bonds(&s.model, &state).unwrap();
    assert_eq!(broken.intra + broken.inter, state.iter().filter(|x| **x != 0).count());
    assert!(broken.intra > 0 && broken.inter > 0);
}

#[test]
fn two_blocks_freed_from_the_rest_are_whole_fragments() {
    let s = small();
    let b = biggest_block(&s);
    let c = (0..s.blocks as i64).filter(|&x| x != b).max_by_key(|&x| (block_nodes(&s.model, x).len(), -x)).unwrap();
    let mut state = vec![0; s.model.bonds.len()];
    free_block(&s.model, b, &mut state);
    free_block(&s.model, c, &mut state);
    let f = analyse(&s.model, &state);
    assert_eq!(f.fragments.len(), 4, "the rest of the target, blocks {b} and {c}, the flyer");
    assert_mass_adds_up(&s.model, &f);
    for x in [b, c] {
        let nodes = block_nodes(&s.model, x);
        let frag = of(&f, nodes[0]);
        assert_eq!(frag.nodes, nodes.len(), "block {x} is a fragment of its own");
        assert!(close(frag.mass, mass_of(&s.model, &nodes)));
        assert_eq!(frag.blocks, vec![x as usize]);
    }
    assert!(smashed(&s, &f, 0.05).is_empty(), "freed blocks are whole, not smashed");
    // No supports: the rest of the target would be its host with more than half of its
    // 0.96 kg, but the two biggest blocks leave it 0.43 kg. All three are counted.
    let roles = census(&s.model, &f, false);
    let rest = f
        .fragments
        .iter()
        .find(|x| {
            x.id != of(&f, block_nodes(&s.model, b)[0]).id
                && x.id != of(&f, block_nodes(&s.model, c)[0]).id
                && !x.blocks.is_empty()
        })
        .unwrap();
    assert!(rest.mass < 0.48, "{}", rest.mass);
    let counted: Vec<usize> = f.fragments.iter().filter(|x| roles.role[x.id] == Role::Counted).map(|x| x.id).collect();
    assert_eq!(counted.len(), 3);
    assert!(close(roles.of(Role::Counted).mass, 0.96));
    assert_eq!(roles.of(Role::Unblocked).count, 1);
    // Freeing only the second block leaves the rest more than half: the host.
    let mut state = vec![0; s.model.bonds.len()];
    free_block(&s.model, c, &mut state);
    let f = analyse(&s.model, &state);
    let roles = census(&s.model, &f, false);
    let freed = of(&f, block_nodes(&s.model, c)[0]);
    assert_eq!(roles.role[freed.id], Role::Counted);
    assert_eq!(roles.of(Role::Counted), fragments::Tally { count: 1, mass: freed.mass });
    assert!(close(roles.of(Role::Host).mass, 0.96 - freed.mass));
    // Under the bond rule every bond that leaves a block is inter-block.
    assert_eq!(fragments::broken_bonds(&s.model, &state).unwrap().intra, 0);
}

#[test]
fn everything_broken_leaves_every_node_alone() {
    let s = small();
    let state: Vec<u8> = s.model.bonds.iter().map(|b| broken(b.kind)).collect();
    let f = analyse(&s.model, &state);
    assert_eq!(f.fragments.len(), s.model.nodes.len());
    assert_mass_adds_up(&s.model, &f);
    for (i, frag) in f.fragments.iter().enumerate() {
        assert_eq!((frag.lowest_node, frag.nodes, frag.mass), (i, 1, s.model.mass[i]));
        assert!((0..2).all(|k| (frag.centroid[k] - s.model.nodes[i][k]).abs() <= 1e-15), "node {i}");
    }
    let areas: f64 = f.fragments.iter().map(|x| x.area).sum();
    assert!(close(areas, 0.02 * 0.02 + 0.01 * 0.004), "the node shares add up to the model area");
    // A block is smashed when its heaviest node holds at most 95 % of its mass.
    let want: Vec<usize> = (0..s.blocks)
        .filter(|&b| {
            let nodes = block_nodes(&s.model, b as i64);
            let m = mass_of(&s.model, &nodes);
            nodes.iter().map(|&i| s.model.mass[i]).fold(0.0, f64::max) <= 0.95 * m
        })
        .collect();
    assert_eq!(smashed(&s, &f, 0.05), want);
    assert_eq!(want, vec![0, 1, 2, 3, 4, 5]);
    let broken = fragments::broken_bonds(&s.model, &state).unwrap();
    assert_eq!((broken.intra, broken.inter), (98, 36));
    // Every node alone holds no whole cell: the target is all loose, nothing is counted.
    let c = census(&s.model, &f, false);
    let target: Vec<usize> = (0..56).filter(|&i| s.model.body[i] == 0).collect();
    assert!(target.iter().all(|&i| c.role[i] == Role::Loose));
    assert!(close(c.of(Role::Loose).mass, 0.96) && close(c.of(Role::Unblocked).mass, 0.096));
    assert_eq!(c.of(Role::Counted), fragments::Tally::default());
}

/// SplitMix64: a tiny seeded generator, the same everywhere.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

#[test]
fn random_breakage_partitions_the_nodes_like_a_graph_search() {
    let s = small();
    let m = &s.model;
    let mut rng = Rng(42);
    for round in 0..200 {
        let p = (round % 10) as u64; // break 0 %, 10 %, ... 90 % of the bonds
        let state: Vec<u8> = m.bonds.iter().map(|b| if rng.next() % 10 < p { broken(b.kind) } else { 0 }).collect();
        let f = analyse(m, &state);
        assert_mass_adds_up(m, &f);
        // Depth-first search over the intact bonds, independently of the union-find.
        let mut adj = vec![Vec::new(); m.nodes.len()];
        for (b, st) in m.bonds.iter().zip(&state) {
            if *st == 0 {
                adj[b.nodes[0]].push(b.nodes[1]);
                adj[b.nodes[1]].push(b.nodes[0]);
            }
        }
        let mut seen = vec![usize::MAX; m.nodes.len()];
        let mut count = 0;
        for start in 0..m.nodes.len() {
            if seen[start] != usize::MAX {
                continue;
            }
            let mut stack = vec![start];
            seen[start] = count;
            while let Some(i) = stack.pop() {
                for &j in &adj[i] {
                    if seen[j] == usize::MAX {
                        seen[j] = count;
                        stack.push(j);
                    }
                }
            }
            count += 1;
        }
        // Both number components by their lowest node, so the labels agree exactly.
        assert_eq!(f.label, seen, "round {round}");
        assert_eq!(f.fragments.len(), count);
        let areas: f64 = f.fragments.iter().map(|x| x.area).sum();
        assert!(close(areas, 0.02 * 0.02 + 0.01 * 0.004));
        // Every piece has one role and the roles hold the model's mass.
        census(m, &f, round % 2 == 0);
    }
}

#[test]
fn centroid_and_velocity_are_mass_weighted_at_the_deformed_positions() {
    let s = small();
    let m = &s.model;
    let b = biggest_block(&s);
    let mut spec = FrameSpec::rest(m, 2e-5);
    free_block(m, b, &mut spec.state);
    let nodes = block_nodes(m, b);
    spec.drift(&nodes, Vector::new(30.0, -10.0));
    let f = fragments::fragmentation(m, &spec.state, &spec.displacement, &spec.velocity).unwrap();
    let frag = of(&f, nodes[0]);
    let mass = mass_of(m, &nodes);
    for k in 0..2 {
        let want = nodes.iter().map(|&i| m.mass[i] * m.nodes[i][k]).sum::<f64>() / mass + [30.0, -10.0][k] * 2e-5;
        assert!((frag.centroid[k] - want).abs() < 1e-15, "centroid {k}");
    }
    assert!((frag.velocity[0] - 30.0).abs() < 1e-12 && (frag.velocity[1] + 10.0).abs() < 1e-12);
    // The rest of the target does not move.
    let rest = of(&f, 0);
    assert_eq!(rest.velocity, Vector::zeros());
}
