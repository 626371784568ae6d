//! What the last stages show: fragments, size distributions and pictures of models and states.

pub mod distribution;
pub mod field_picture;
pub mod figures;
pub mod fragments;
pub mod picture;
pub mod trade;
