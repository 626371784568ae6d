//! Contact between pieces (PHYSICS.md section 5) inside the explicit loop: the `contact`
//! crate's penalty forces are added to the external force array before each force pass, the
//! pieces are recomputed when bonds have broken, and the contact stiffness is counted in the
//! stable bound after every rebuild of the candidate list. With one piece nothing is done.

use contact::{Contact, ContactParams};
use dvib::BondState;

/// Steps between two recomputations of the pieces while bonds keep breaking: a new piece
/// only needs contact once it comes back towards its neighbours, so a short delay is harmless.
const PIECE_INTERVAL: u64 = 10;

/// Contacts a surface node is assumed to have before any is seen, for the stable bound printed
/// at the start (each counts the penalty stiffness once, as `Contact::node_stiffness` does per
/// candidate): a node against a face, with a neighbour's corner besides.
pub const A_PRIORI_CONTACTS: f64 = 3.0;

pub(crate) struct ContactStage {
    pub contact: Contact,
    /// The a-priori contact stiffness per node (N/m), internal order: A_PRIORI_CONTACTS k_p on
    /// the initial surface nodes, so that the bound printed at the start already counts
    /// contact; the bound after a rebuild counts the larger of this and the candidates'.
    pub apriori: Vec<f64>,
    /// Internal node indices of every bond, model order.
    pub bonds: Vec<[usize; 2]>,
    /// Contact forces of the last evaluation (N), internal order.
    pub fc: Vec<[f64; 2]>,
    /// Penalty energy at the last evaluation (J).
    pub energy: f64,
    /// Friction work dissipated so far (J).
    pub friction: f64,
    /// Deepest penetration seen (m).
    pub deepest: f64,
    /// Contact passes cut so far because they appeared deeper than motion explains.
    pub cut: u64,
    /// Broken + failed bonds when the pieces were last computed.
    pub broken_seen: u64,
    /// Step of the last piece computation.
    pub pieces_step: u64,
    /// Whether more than one piece exists.
    pub active: bool,
    /// Rebuilds whose bound fell below a fixed dt, and the lowest such bound (s).
    pub above_bound: u64,
    pub lowest_bound: f64,
    /// A smaller automatic dt asked for by the last rebuild of the candidate list, to take
    /// effect once the step in progress is complete (its drift used the old dt, so its
    /// closing half kick must too).
    pub pending_dt: Option<f64>,
}

impl ContactStage {
    pub fn new(
        reference: &[[f64; 2]],
        cells: &[Vec<usize>],
        mass: &[f64],
        bonds: Vec<[usize; 2]>,
        params: ContactParams,
    ) -> Result<Self, contact::ContactError> {
        let contact = Contact::new(reference, cells, mass, params)?;
        Ok(ContactStage {
            apriori: vec![0.0; reference.len()],
            contact,
            bonds,
            fc: vec![[0.0; 2]; reference.len()],
            energy: 0.0,
            friction: 0.0,
            deepest: 0.0,
            cut: 0,
            broken_seen: u64::MAX,
            pieces_step: 0,
            active: false,
            pending_dt: None,
            above_bound: 0,
            lowest_bound: f64::INFINITY,
        })
    }

    /// Recompute the pieces from the bonds' states (model order).
    pub fn set_pieces(
        &mut self,
        states: &[BondState],
        n: usize,
        broken: u64,
        step: u64,
    ) -> Result<(), contact::ContactError> {
        let intact = self.bonds.iter().zip(states).filter(|(_, s)| s.is_intact()).map(|(b, _)| *b);
        let pieces = contact::pieces(n, intact)?;
        self.active = pieces.iter().any(|&p| p != pieces[0]);
        self.contact.set_pieces(&pieces)?;
        if self.broken_seen == u64::MAX {
            for &i in self.contact.surface_nodes() {
                self.apriori[i as usize] = A_PRIORI_CONTACTS * kp_of(&self.contact);
            }
        }
        self.broken_seen = broken;
        self.pieces_step = step;
        Ok(())
    }

    /// The a-priori stiffness where it is set, else nothing (an empty vector).
    pub fn apriori_extra(&self) -> Vec<f64> {
        if self.apriori.iter().any(|k| *k > 0.0) { self.apriori.clone() } else { Vec::new() }
    }

    /// Whether the pieces are due for recomputation.
    pub fn pieces_due(&self, broken: u64, step: u64) -> bool {
        broken != self.broken_seen && (self.broken_seen == u64::MAX || step >= self.pieces_step + PIECE_INTERVAL)
    }
}

fn kp_of(c: &Contact) -> f64 {
    c.params().stiffness
}
