//! The scenario turned into physics, in one place for every stage: the bond laws and the
//! calibration constants of its materials (`laws`), its supports and loads (`supports`), the
//! contact parameters (`contact`), the excavation (`excavation`) and the options of the static
//! and explicit solvers (`solvers`). The physics crates (`dvib`, `statics`, `explicit`,
//! `contact`) know nothing of scenario files; the stages know nothing of how keys become
//! physics.

pub mod contact;
pub mod dynamic;
pub mod excavation;
pub mod laws;
pub mod solvers;
pub mod supports;

pub use contact::{check_start_gaps, contact_params};
pub use dynamic::{dashpots, explained_speed, speed_limit, wave_speeds};
pub use excavation::excavate;
pub use laws::{bond_laws, check_model, laws, material_constants, rule};
pub use solvers::{explicit_options, static_options, time_step};
pub use supports::{Loads, Rule, boundary_edges, boundary_nodes, loads, region_nodes, side_nodes};
