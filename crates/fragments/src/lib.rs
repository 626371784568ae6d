//! What a state of a run is made of (docs/physics.md, section 6): its fragments (connected
//! pieces of nodes over the bonds neither broken nor failed), the blocks they smash, which
//! pieces the statistics count (the census: host, unblocked and loose pieces left out), and
//! the size distribution with its Rosin-Rammler fit, and after an excavation what moved into the
//! opening (`opening`). No I/O and no pictures (the `pictures` crate draws them).

mod census;
pub mod distribution;
pub mod opening;
mod pieces;

pub use census::*;
pub use pieces::*;
