//! What a state of a run is made of (docs/physics.md, section 6): its fragments (connected
//! pieces of nodes over the bonds neither broken nor failed), the blocks they smash, and the
//! size distribution with its Rosin-Rammler fit. No I/O and no pictures (the `pictures`
//! crate draws them).

pub mod distribution;
mod pieces;

pub use pieces::*;
