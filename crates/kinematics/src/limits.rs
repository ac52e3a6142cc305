//! Resource limits of the model and mesh readers: what a file may ask for before anything
//! proportional to it is allocated. The figures are far above any real robot description
//! (the largest shipped model has 28 links; ROS descriptions of mobile manipulators have a few
//! hundred) and far below what exhausts these machines; `LoadOptions` overrides them where a
//! real user could need more.

use crate::error::ModelError;
use std::path::Path;

/// Largest model file (URDF or DH table) read, bytes (64 MiB).
pub const MAX_MODEL_BYTES: u64 = 64 << 20;
/// Most links a model may have.
pub const MAX_LINKS: usize = 10_000;
/// Largest mesh file read, bytes (512 MiB).
pub const MAX_MESH_BYTES: u64 = 512 << 20;
/// Most triangles a mesh may have.
pub const MAX_MESH_TRIANGLES: u64 = 20_000_000;

/// Reads a model file, refusing one beyond `max_bytes` before reading it.
pub fn read_model_text(path: &Path, max_bytes: u64) -> Result<String, ModelError> {
    let io = |source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > max_bytes {
        return Err(ModelError::TooLarge {
            path: path.to_path_buf(),
            what: "the file",
            found: size,
            limit: max_bytes,
            unit: "bytes",
        });
    }
    std::fs::read_to_string(path).map_err(io)
}

/// `Err` when a model declares more than `max_links` links.
pub fn check_link_count(path: &Path, links: usize, max_links: usize) -> Result<(), ModelError> {
    if links > max_links {
        return Err(ModelError::TooLarge {
            path: path.to_path_buf(),
            what: "the link count",
            found: links as u64,
            limit: max_links as u64,
            unit: "links",
        });
    }
    Ok(())
}
