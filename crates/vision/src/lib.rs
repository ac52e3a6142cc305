//! Image buffers and the image operations that artrack's trackers share.
//!
//! This room knows pixels only: no kinematics, no scenes, no ground truth. The renderer writes
//! its outputs into these buffers and the trackers read them.

pub mod image;

pub use image::{DepthImage, GrayF32, Image, LabelImage, NormalImage, Rgb8};
