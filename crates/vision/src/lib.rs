//! Image buffers and the image operations that artrack's trackers share.
//!
//! This room knows pixels only: no kinematics, no scenes, no ground truth. The renderer writes
//! its outputs into these buffers and the trackers read them.
//!
//! Conventions that hold in every module (details in each module's docs):
//!
//! * pixel (x, y) is column x, row y; x grows to the right, y downwards;
//! * **pixel centres sit at integer coordinates** (see [`image`]);
//! * grey levels are `f32` in [0, 1]; gradients are in grey units per pixel;
//! * angles are in radians;
//! * whatever runs in parallel (rayon, by rows or by points) gives bit-identical results for
//!   any thread count.

pub mod canny;
pub mod components;
pub mod convert;
pub mod distance;
pub mod filter;
pub mod flow;
pub mod histogram;
pub mod image;
pub mod io;
pub mod profile;

pub use image::{DepthImage, GrayF32, Image, LabelImage, Mask, NormalImage, Rect, Rgb8};
