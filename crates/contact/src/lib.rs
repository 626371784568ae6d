//! Contact between the pieces of a 2D DVIB model (PHYSICS.md section 5): a penalty repulsion
//! between surface nodes and surface edges of pieces that are not joined by an intact bond,
//! with regularised Coulomb friction, a uniform-grid broad phase and a Verlet-skin candidate
//! list. No I/O; the explicit solver calls [`Contact::forces`] once per step.
//!
//! # Use
//! ```
//! use contact::{pieces, Contact, ContactParams};
//! // Two unit squares (two triangles each), 0.05 m apart.
//! let x = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0],
//!              [0.0, 1.05], [1.0, 1.05], [1.0, 2.05], [0.0, 2.05]];
//! let cells = vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
//! let mut c = Contact::new(&x, &cells, &[1.0; 8], ContactParams::new(0.1, 1e6, 0.3)).unwrap();
//! let bonds = [[0, 1], [1, 2], [2, 0], [2, 3], [3, 0], [4, 5], [5, 6], [6, 4], [6, 7], [7, 4]];
//! c.set_pieces(&pieces(8, bonds).unwrap()).unwrap();
//! let mut f = vec![[0.0; 2]; 8];
//! let step = c.forces(&x, &[[0.0; 2]; 8], 1e-4, &mut f).unwrap();
//! assert!(step.active > 0 && f[4][1] > 0.0 && f[3][1] < 0.0);
//! ```
//!
//! # Calling it from a solver
//! 1. Once: `Contact::new(&model.nodes, &cells, &model.mass, params)`, the cells as node
//!    index slices, `params` from [`ContactParams::from_bonds`] (the bonds' `l0` and
//!    `stiffness`, the scenario's `contact.stiffness_factor` and `friction`; overwrite
//!    `distance` when the scenario gives one). Positions, velocities and forces passed later
//!    must use the same node numbering.
//! 2. At the start and after every step that broke or failed a bond:
//!    `set_pieces(&pieces(n, intact_bonds))`. A scene of one body where nothing has broken
//!    stays at one piece and pays nothing.
//! 3. Every step: `let s = contact.forces(&x, &v, dt, &mut f)?` adds the contact forces to
//!    `f`; pass the latest velocities (the half-step ones in velocity Verlet). When
//!    `s.rebuilt`, re-read [`Contact::node_stiffness`] into the stable-step bound.
//! 4. Energies: `s.energy` is the `contact` term of the balance; add `s.friction_work` to
//!    `dissipated`.
//!
//! # Pieces and surfaces
//! The solver gives the partition of the nodes into pieces ([`Contact::set_pieces`]; the
//! union-find [`pieces`] computes it from the intact bonds). With one piece nothing is done
//! and nothing is allocated or built. A cell is *full* in a piece when all its nodes are in
//! that piece. The surface edges of a piece are the cell edges whose two nodes are in the
//! piece and that have fewer than two full cells beside them: before anything breaks, the
//! boundary edges; after, also the edges between a piece's intact cells and its torn cells.
//! An edge with one full cell is *one-sided* (outward normal known, signed gap); with none,
//! *two-sided* (unsigned gap). Surface nodes (endpoints of surface edges, and nodes in no
//! full cell, e.g. a node whose bonds all broke) are both the contacting nodes and the
//! vertices of the surfaces. Restricting edges to these (rather than every edge of the
//! piece) keeps the edges that run into a piece from its surface out of the contact, which
//! would double the force at every surface node. Self-contact within one piece (the faces of
//! a crack whose tip still holds) is not treated.
//!
//! # Law
//! Two passes, nodes of A against the surface of B and nodes of B against the surface of A,
//! each with the distance from a node to the other piece's surface polyline as the gap, so
//! that the energy is continuous and the surface smooth. Two kinds of contact:
//! - *node-edge*: a surface node p and a surface edge [a, b] of another piece, when p
//!   projects on the edge (0 <= t <= 1, t the projection parameter) and the edge is the
//!   nearest of the surface edges that meet it at its ends and over which p also lies: over
//!   a junction, or where the slabs of the two edges of a concave corner overlap, only the
//!   edge with the smaller |g| counts, and edges at equal |g| share (a node exactly over a
//!   junction of a flat face takes half from each). The gap g is the distance to the edge
//!   line, signed for a one-sided edge (negative behind it, so a node pushed past a face is
//!   still pushed back out).
//! - *node-vertex*: a surface node p and a *vertex* q of another piece's surface (a surface
//!   node with a surface edge), when p lies in q's *exterior region*: it projects strictly
//!   beyond q on every surface edge at q, and lies outside every full cell's corner there,
//!   so that its nearest point of that surface is q; g = |p - q|. A pair p, q counts once
//!   for each direction that holds (p in q's region, q in p's): twice for two corners facing
//!   each other, once for a corner against a face node. A loose node (no surface edge) is
//!   no vertex: it is pushed by the vertices whose region it is in, but the nodes of a face
//!   never push a loose node lying over the face; two loose nodes count once.
//!
//! So each pass is continuous: where p crosses from an edge's slab into a vertex's exterior
//! region, the edge gap is |p - q| with the same normal; at the limit of the overlap of a
//! concave corner, the edge left behind is the farther one. On a flat face the regions meet
//! with equal gaps and normals, so a node sliding over a face made of many edges feels
//! exactly the normal force k_p (d_c - g), with no bump at the junctions. (The first law
//! counted a node-node pair only when each node lay in the other's exterior region, and
//! both edges of an overlap: the energy then jumped by a whole contact wherever one of the
//! two regions was entered while the nodes were within d_c. At the faces of structured
//! meshes pressed together, nodes over nodes, each junction is made slightly concave or
//! convex by the deformation, and an elastic impact gained 3 % of its energy however small
//! dt.) The price of continuity: the face nodes within d_c of a block's corner and in its
//! exterior region push the corner, so a corner sliding over a face feels a small
//! conservative ripple, about sqrt(delta / (2 d_c)) of its normal force at penetration
//! delta (1e-4 of it for a block resting under gravity with the default penalty).
//!
//! While |g| < d_c the normal force f_n = k_p (d_c - g) (times the share or count) acts on p
//! along the normal n and on the edge ends with weights (1 - t) and t (or on the other
//! node), equal and opposite, so momentum (and, for the normal force, angular momentum) is
//! conserved. The force is the gradient of the penalty energy 0.5 k_p (d_c - g)^2, reported
//! as [`ContactStep::energy`]. Two flat faces in contact see about twice the stiffness of
//! one pass. The energy is continuous except where a node gets d_c behind a face, or passes
//! behind a concave corner (in no edge's slab) or behind a corner sharper than 90 degrees
//! (where the nearest edge can change between gaps of opposite signs); its gradient has a
//! kink at g = d_c and where the nearest edge of an overlap changes. The kink at g = d_c is
//! what is left of the energy error of an explicit step: a node that reaches d_c within a
//! step of relative motion v dt costs up to k_p (v dt)^2 / 8, second order in dt (a whole
//! flat face entering within one step at 0.9 of the stable bound, all its nodes at the same
//! phase: up to 0.4 % of the impact energy for a flyer of 8 x 8 cells, 0.9 % for 8 x 4).
//!
//! # Friction: viscous regularisation capped at Coulomb
//! With v_t the relative tangential velocity at the contact point (node minus edge point),
//! the tangential force is
//!
//! ```text
//! f_t = -min(mu f_n, c |v_t|) v_t / |v_t|,   c = eta m_eff / (n dt),
//! 1 / m_eff = sum_j w_j^2 / m_j   (w = 1, -(1 - t), -t over the contact's nodes),
//! ```
//!
//! n the largest number of active contacts at one of the contact's nodes, eta the
//! regularisation ([`ContactParams::friction_regularisation`], default 0.5). While sliding
//! (|v_t| > mu f_n / c, i.e. above about mu g dt / eta for a block resting on a face) this is
//! exact Coulomb friction, so a sliding block decelerates at mu g. In the stick range it is
//! a damper sized from dt and the masses: by Gershgorin on the mass-scaled damping matrix,
//! dt times its largest eigenvalue is at most sqrt(3) eta, however many contacts meet at a
//! node. So with eta <= 1 an explicit step is stable (friction never raises the kinetic
//! energy; tested on random crowded clusters), and with eta <= 1/sqrt(3) it does not
//! overshoot (no mode of the relative tangential velocities reverses in one step). It needs no history per contact, which an incremental tangential spring would
//! (its state must follow the contact point from edge to edge as it slides, and be
//! transferred across every candidate rebuild and partition change); it adds no stiffness to
//! the stable step. The price: no true static friction. A block resting on a slope, below
//! the friction angle, creeps instead of sticking, at about n (M / m_c) g sin(theta) dt /
//! eta, m_c the sum of its contacts' effective masses (about its bottom row of nodes): for a
//! block 100 nodes high at dt = 1e-7 s, 0.2 mm/s, negligible over a fragmentation run.
//! The work f_t . v_t dt dissipated is reported as [`ContactStep::friction_work`] (>= 0).
//!
//! # Broad phase and cost
//! Candidates are the (surface node, surface edge) and (surface node, surface node) pairs of
//! different pieces within r = d_c + s (s the skin, default d_c / 2), found by a hashed
//! uniform grid of cell size r: linear in the number of surface nodes and edges. The list is
//! rebuilt only when a surface node has moved more than s / 2 since the last build (the
//! distance of a node to a segment changes by at most the node's displacement plus the
//! largest displacement of an end, so no pair can come within d_c unseen), or the partition
//! changed. A force pass is linear in the candidates.
//!
//! # Stable step
//! [`Contact::node_stiffness`] gives, per node, k_p times the number of candidate pairs it
//! is in: a safe bound on the penalty stiffness it can see until the next rebuild, to be
//! added to the bond stiffness in the solver's bound omega^2 <= max_i 2 sum k / m_i and
//! re-checked after every rebuild (PHYSICS.md section 5). A dt chosen at a rebuild is safe
//! until the next one: any pair that can become active before it is a candidate already.
//! Friction adds no stiffness (see above).
//!
//! # Determinism
//! Single-threaded, with contacts summed in a fixed order (surface nodes ascending; for
//! each, its candidate edges then its candidate node pairs, ascending). The candidate list
//! is sorted, so the same inputs give bit-identical forces, and a stale list gives the same
//! bits as a fresh one.

// `!(x > 0.0)` is meant: it is also true for NaN, which must be skipped too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![warn(missing_docs)]

mod contact;
mod error;
mod grid;
mod params;
mod pieces;
mod topology;

pub use contact::{Contact, ContactStats, ContactStep, SurfaceEdge, point_segment_distance_squared};
pub use error::ContactError;
pub use params::{
    ContactParams, DEFAULT_FRICTION_REGULARISATION, DEFAULT_SKIN_FACTOR, DEFAULT_STIFFNESS_FACTOR, default_distance,
    default_stiffness,
};
pub use pieces::pieces;
