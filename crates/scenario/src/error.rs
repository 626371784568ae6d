//! The one error type of the crate: a key path and what is wrong there.

/// A scenario error: the key path (e.g. `bodies[0].blocks.count`) and what is wrong there.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", if key.is_empty() { String::new() } else { format!("{key}: ") })]
pub struct ScenarioError {
    /// JSON path of the offending key; empty for the document itself.
    pub key: String,
    pub message: String,
}

pub(crate) fn err(key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError { key: key.into(), message: message.into() }
}
