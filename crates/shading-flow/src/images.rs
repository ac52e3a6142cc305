//! One observed frame as the cues read it: linear intensity (sRGB undone, Rec. 709 luminance,
//! `vision::convert::rgb_to_linear_luminance`) smoothed with a small Gaussian (8-bit `I_t` is
//! noisy, the reading's pitfall), its central-difference gradient and its pyramid for
//! Lucas-Kanade (level 0 is the intensity itself, not a copy). The gradient is computed where
//! it is read (`vision::filter::central_difference_bilinear`, bit for bit the gradient images'
//! interpolation): the cues read it at a few thousand points of the 640 x 480 frame. Canny
//! reads the view's encoded grey image instead (edge contrast is perceptual: the dark side of a
//! side-lit finger is a few linear levels above the background but a clear step in the encoded
//! grey).

use track_api::{TrackError, View};
use vision::GrayF32;
use vision::filter::{
    GaussianBlur, Pyramid, bilinear_with_central_difference, central_difference_bilinear,
};

/// Smoothing of the linear intensity before differentiation (px).
pub const INTENSITY_SIGMA_PX: f32 = 1.0;

/// The images of one frame.
#[derive(Clone, Debug)]
pub struct FrameImages {
    /// The pyramid of the smoothed linear intensity in [0, 1]; level 0 is the intensity
    /// itself ([`FrameImages::intensity`]).
    pub pyramid: Pyramid,
}

impl FrameImages {
    /// The images of `view` (colour required), with a `levels`-level pyramid. Canny reads the
    /// view's encoded grey image directly.
    pub fn of_view(view: &View, blur: &GaussianBlur, levels: usize) -> Result<Self, TrackError> {
        let linear = vision::convert::rgb_to_linear_luminance(view.colour()?);
        let mut intensity = GrayF32::new(0, 0, 0.0);
        blur.apply(&linear, &mut intensity);
        Ok(Self {
            pyramid: Pyramid::from_base(intensity, levels),
        })
    }

    /// Smoothed linear intensity in [0, 1].
    pub fn intensity(&self) -> &GrayF32 {
        self.pyramid.level(0)
    }

    /// Intensity at a sub-pixel position (None outside the image).
    pub fn sample(&self, p: [f64; 2]) -> Option<f64> {
        self.intensity()
            .bilinear(p[0] as f32, p[1] as f32)
            .map(f64::from)
    }

    /// Central-difference gradient (per px) of the smoothed intensity at a sub-pixel position
    /// (None outside the image).
    pub fn gradient(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let [gx, gy] = central_difference_bilinear(self.intensity(), p[0] as f32, p[1] as f32)?;
        Some([f64::from(gx), f64::from(gy)])
    }

    /// [`Self::sample`] and [`Self::gradient`] at the same position, from one interpolation
    /// cell.
    pub fn sample_with_gradient(&self, p: [f64; 2]) -> Option<(f64, [f64; 2])> {
        let (i, [gx, gy]) =
            bilinear_with_central_difference(self.intensity(), p[0] as f32, p[1] as f32)?;
        Some((f64::from(i), [f64::from(gx), f64::from(gy)]))
    }
}
