//! Pictures of models and states (PNG via plotters): the model with its blocks, a field over
//! the cells, the fragments of a run and their size distribution, and the study's trade-off
//! plots.

pub mod field_picture;
pub mod figures;
pub mod picture;
pub mod trade;
