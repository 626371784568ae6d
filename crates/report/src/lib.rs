//! What the last stages show: pictures of models and states (and, later, fragment statistics).

pub mod distribution;
pub mod field_picture;
pub mod figures;
pub mod fragments;
pub mod picture;
