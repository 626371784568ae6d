//! A piece that splits off starts at zero contact force against the piece it left: nodes
//! that were one piece a moment ago and are closer than d_c have their contact distance
//! (their reach) clamped to their gap, and it grows back to d_c as the gap opens. Without
//! this, a split across a thin or compressed cell released penalty energy from nothing (the
//! study's 100 m/s impact at 1.4 mm ran away). Pairs that were never one piece keep the full
//! d_c, and a split elsewhere leaves an ongoing contact's force as it was.

mod common;
use common::*;

use contact::{Contact, ContactParams};

/// Block A (8 x 4 cells) and block B (4 x 4) above it, `gap` d_c apart; A's node range and
/// the parameters.
fn stacked(gap: f64) -> (Scene, ContactParams, f64) {
    let mut s = Scene::default();
    s.add_block(Point::new(0.0, 0.0), 8, 4, H, 0.0, Vector::new(0.0, 0.0));
    let dc = s.default_params(0.0).distance;
    s.add_block(Point::new(0.02, 0.04 + gap * dc), 4, 4, H, 0.0, Vector::new(0.0, 0.0));
    let p = s.default_params(0.0);
    (s, p, dc)
}

const DT: f64 = 1e-7;

fn evaluate(c: &mut Contact, s: &Scene) -> (f64, Vec<Vector>) {
    let mut f = vec![Vector::zeros(); s.x.len()];
    let step = c.forces(&s.x, &s.v, DT, &mut f).unwrap();
    (step.energy, f)
}

/// Moves a block by `dy` in one step: its velocity is dy / DT, as a solver would pass it
/// (the contact cuts a pass that appears deeper than the motion explains).
fn shift(s: &mut Scene, block: usize, dy: f64) {
    for i in s.blocks[block].clone() {
        s.x[i][1] += dy;
        s.v[i] = Vector::new(0.0, dy / DT);
    }
}

#[test]
fn a_split_starts_at_zero_force_and_the_reach_grows_back_with_the_gap() {
    let (mut s, p, dc) = stacked(0.5);
    // Never one piece: half of d_c inside the contact distance, so a force.
    let mut apart = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    apart.set_pieces(&s.pieces()).unwrap();
    let (e_apart, _) = evaluate(&mut apart, &s);
    assert!(e_apart > 0.0, "pieces 0.5 d_c apart must touch");

    // One piece, then split: no force and no energy at the split.
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    c.set_pieces(&vec![0; s.x.len()]).unwrap();
    c.set_pieces(&s.pieces()).unwrap();
    let (e0, f0) = evaluate(&mut c, &s);
    assert_eq!(e0, 0.0, "penalty energy appeared at the split");
    assert!(f0.iter().all(|v| *v == Vector::zeros()));

    // Closer by 0.1 d_c: a force again, from the gap at the split (0.5 d_c), not from d_c.
    shift(&mut s, 1, -0.1 * dc);
    let (e1, _) = evaluate(&mut c, &s);
    assert!(e1 > 0.0, "pushing closer than at the split must be resisted");
    assert!(e1 < 0.1 * e_apart, "the reach stayed at d_c: {e1} vs {e_apart}");

    // Apart beyond d_c: nothing, and the reach is back at d_c ...
    shift(&mut s, 1, 2.0 * dc);
    assert_eq!(evaluate(&mut c, &s).0, 0.0);
    // ... so at 0.5 d_c again the pair acts as if it had never been one piece.
    shift(&mut s, 1, -1.9 * dc);
    let (e2, _) = evaluate(&mut c, &s);
    assert!((e2 - e_apart).abs() <= 1e-12 * e_apart, "{e2} vs {e_apart}");
}

#[test]
fn a_split_elsewhere_leaves_an_ongoing_contact_alone() {
    let (mut s, p, _) = stacked(0.5);
    // A third block far away, which then splits in two halves.
    let c_block = s.add_block(Point::new(1.0, 0.0), 4, 2, H, 0.0, Vector::new(0.0, 0.0));
    let mut c = Contact::new(&s.x, &s.cells, &s.mass, p).unwrap();
    let before = s.pieces();
    c.set_pieces(&before).unwrap();
    let (e_before, f_before) = evaluate(&mut c, &s);
    assert!(e_before > 0.0);
    let mut after = before.clone();
    let range = s.blocks[c_block].clone();
    for i in range.clone() {
        if s.x[i][0] > 1.02 {
            after[i] = u32::MAX;
        }
    }
    c.set_pieces(&after).unwrap();
    let (e_after, f_after) = evaluate(&mut c, &s);
    assert_eq!(e_after, e_before);
    assert_eq!(f_after, f_before);
}
