//! Contact between pieces (PHYSICS.md section 5) inside the explicit loop: the `contact`
//! crate's penalty forces are added to the external force array before each force pass, the
//! pieces are recomputed when bonds have broken, and the contact stiffness is counted in the
//! stable bound after every rebuild of the candidate list. With one piece nothing is done.

use contact::{Contact, ContactParams};
use dvib::BondState;

/// Steps between two recomputations of the pieces while bonds keep breaking: a new piece
/// only needs contact once it comes back towards its neighbours, so a short delay is harmless.
const PIECE_INTERVAL: u64 = 10;

pub(crate) struct ContactStage {
    pub contact: Contact,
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
    /// Broken + failed bonds when the pieces were last computed.
    pub broken_seen: u64,
    /// Step of the last piece computation.
    pub pieces_step: u64,
    /// Whether more than one piece exists.
    pub active: bool,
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
            contact,
            bonds,
            fc: vec![[0.0; 2]; reference.len()],
            energy: 0.0,
            friction: 0.0,
            deepest: 0.0,
            broken_seen: u64::MAX,
            pieces_step: 0,
            active: false,
            pending_dt: None,
        })
    }

    /// Recompute the pieces from the bonds' states (model order).
    pub fn set_pieces(&mut self, states: &[BondState], n: usize, broken: u64, step: u64) -> Result<(), contact::ContactError> {
        let intact = self.bonds.iter().zip(states).filter(|(_, s)| s.is_intact()).map(|(b, _)| *b);
        let pieces = contact::pieces(n, intact)?;
        self.active = pieces.iter().any(|&p| p != pieces[0]);
        self.contact.set_pieces(&pieces)?;
        self.broken_seen = broken;
        self.pieces_step = step;
        Ok(())
    }

    /// Whether the pieces are due for recomputation.
    pub fn pieces_due(&self, broken: u64, step: u64) -> bool {
        broken != self.broken_seen && (self.broken_seen == u64::MAX || step >= self.pieces_step + PIECE_INTERVAL)
    }
}
