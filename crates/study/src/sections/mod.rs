//! The study's sweeps (issue 6), each a section of the report: what was run, a table of
//! every run, plots of result or error against cost, and what follows for the defaults. One
//! module per section; the plan, the shared helpers and the impact outcome beside them.

mod closed_forms;
mod common;
mod compression_cap;
mod impact;
mod impact_mesh;
mod inter_block_rule;
mod plan;
mod size_fields;
mod time_step;
mod tunnel;
mod unused_features;

pub use closed_forms::closed_forms;
pub use common::{Choice, TOLERANCE, VALID_ENERGY_ERROR};
pub use compression_cap::compression_cap;
pub use impact::{Outcome, outcome};
pub use impact_mesh::impact_mesh_and_seeds;
pub use inter_block_rule::inter_block_rule;
pub use plan::Plan;
pub use size_fields::size_fields;
pub use time_step::time_step;
pub use tunnel::{TunnelRef, tunnel_mesh};
pub use unused_features::{pipeline_has_static, pipeline_scenes, unused_features};
