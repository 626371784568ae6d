//! What the last stages show: pictures of models and states (and, later, fragment statistics).

pub mod picture;
