//! The files the chain's stages exchange about a model (docs/files.md), read and written in
//! one place: model.msh ([`from_msh`], [`to_msh`]) and the state files static.msh and
//! dynamic.msh ([`state`]: their field names, their layout, the frame writer and reader).
//! No file system access: the stages open files and write them atomically around it.

mod model_file;
pub mod state;

pub use model_file::{ModelFileError, field, from_msh, from_msh_taking, to_msh};
pub use state::{FrameFields, StateFrame, StateLayout, StateReader, write_frame};
