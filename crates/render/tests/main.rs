//! Integration tests of the renderer (one binary; see each module).

mod common;
mod depth;
mod determinism;
mod gltf_roundtrip;
mod overlay;
mod segmentation;
mod sensor;
mod shading;
