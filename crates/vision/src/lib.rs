//! Image buffers and the image operations that artrack's trackers share.
//!
//! This room knows pixels only: no kinematics, no scenes, no ground truth. The renderer writes
//! its outputs into these buffers and the trackers read them.
//!
//! | module | what for | used by |
//! |---|---|---|
//! | [`image`] | [`Image<T>`] buffers, [`Rect`], bilinear sampling | everyone |
//! | [`convert`] | sRGB <-> linear, RGB -> grey, RGB <-> HSV | all trackers |
//! | [`filter`] | Gaussian blur, gradients (also at a point), pyramids | Canny, flow, shading |
//! | [`canny`] | edge mask with per-pixel edge normals | coarse_to_fine, shading_flow |
//! | [`distance`] | exact distance transform, nearest edge pixel (or within a radius) | edge pairing |
//! | [`flow`] | pyramidal Lucas-Kanade at points, dense over a mask | shading_flow |
//! | [`histogram`] | HSV histograms, Bhattacharyya distance | cpmc |
//! | [`components`] | connected components with area, box, centroid | cpmc |
//! | [`profile`] | line-slice sampling, derivative peaks to sub-pixel | digiteyes |
//! | [`io`] | PNG read/write: 8-bit RGB, 16-bit depth (mm), 8-bit masks | datasets, CLI |
//!
//! Conventions that hold in every module (details in each module's docs):
//!
//! * pixel (x, y) is column x, row y; x grows to the right, y downwards;
//! * **pixel centres sit at integer coordinates** (see [`image`]);
//! * grey levels are `f32` in [0, 1]; gradients are in grey units per pixel;
//! * angles are in radians;
//! * whatever runs in parallel (rayon, by rows or by points) gives bit-identical results for
//!   any thread count;
//! * `_into` variants and reusable structs ([`canny::Canny`],
//!   [`distance::DistanceTransform`], [`distance::NearestWithin`], [`profile::EdgeSearch`]) keep
//!   their buffers across frames.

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
pub mod serde_f32;

pub use image::{DepthImage, GrayF32, Image, LabelImage, Mask, NormalImage, Rect, Rgb8};
