//! `make study` (issue 6): what mesh size, time step, compression cap, inter-block rule,
//! Voronoi seed and size fields cost and change, measured by running the real stages.

pub mod measure;
pub mod report;
pub mod runner;
pub mod scenes;
pub mod sections;
