//! Geometry of a scene: block seeds, the clipped Voronoi blocks of each body (CGAL through the
//! bridge), exact point location of nodes in blocks, and the gmsh script that meshes the bodies.

pub mod blocks;
pub mod geo;
pub mod locate;
pub mod mesh;
pub mod seeds;

pub use blocks::{Block, BlockSet, BodyBlocks};

/// A geometry error; the key names the scenario or blocks.json key concerned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct GeometryError {
    pub key: String,
    pub message: String,
}

pub(crate) fn err(key: impl Into<String>, message: impl Into<String>) -> GeometryError {
    GeometryError { key: key.into(), message: message.into() }
}
