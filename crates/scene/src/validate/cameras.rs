//! Validation of cameras: projection, intrinsics, pose, and the depth and colour sensor
//! models (overrides of the renderer's Kinect-v1 parameters).

use super::Validator;
use crate::error::ScenarioError;
use crate::scenario::CameraSpec;
use crate::schema::*;
use crate::spans::FieldPath;
use kinematics::{Camera, Intrinsics, Projection};
use nalgebra::Point3;
use render::{ColourSensor, DepthSensor, KinectV1Params};
use std::sync::Arc;

impl Validator<'_, '_> {
    pub(super) fn camera(
        &self,
        p: &FieldPath,
        c: &CameraFile,
    ) -> Result<CameraSpec, ScenarioError> {
        let name = self.name(&p.key("name"), &c.name, "camera")?;
        let side = |k: usize| -> Result<u32, ScenarioError> {
            let v = c.resolution[k];
            u32::try_from(v)
                .ok()
                .filter(|v| (1..=kinematics::camera::MAX_IMAGE_SIDE).contains(v))
                .ok_or_else(|| {
                    self.invalid(
                        &p.key("resolution").index(k),
                        v,
                        format!(
                            "image sides are 1 to {} pixels",
                            kinematics::camera::MAX_IMAGE_SIDE
                        ),
                    )
                })
        };
        let (width, height) = (side(0)?, side(1)?);
        let centre = ((width as f64 - 1.0) / 2.0, (height as f64 - 1.0) / 2.0);
        let cx =
            c.cx.map(|v| self.finite(&p.key("cx"), v))
                .transpose()?
                .unwrap_or(centre.0);
        let cy =
            c.cy.map(|v| self.finite(&p.key("cy"), v))
                .transpose()?
                .unwrap_or(centre.1);
        let (projection, fx, fy) = match c.projection {
            ProjectionKind::Pinhole => {
                self.unused(
                    &p.key("pixels_per_m"),
                    &c.pixels_per_m,
                    "a pinhole camera takes horizontal_fov or fx",
                )?;
                match (c.horizontal_fov, c.fx) {
                    (Some(_), Some(_)) => {
                        return Err(self.invalid(
                            &p.key("fx"),
                            "(given)",
                            "give horizontal_fov or fx/fy, not both",
                        ));
                    }
                    (None, None) => {
                        return Err(self.invalid(
                            &p.key("horizontal_fov"),
                            "(missing)",
                            "give horizontal_fov (angle unit) or fx (pixels)",
                        ));
                    }
                    (Some(fov), None) => {
                        self.unused(&p.key("fy"), &c.fy, "fy goes with fx")?;
                        let fov = self.angle(fov);
                        if !(fov.is_finite() && fov > 0.0 && fov < std::f64::consts::PI * 0.99) {
                            return Err(self.invalid(
                                &p.key("horizontal_fov"),
                                c.horizontal_fov.unwrap_or_default(),
                                "use a field of view between 0 and 178 degrees",
                            ));
                        }
                        let f = width as f64 / 2.0 / (fov / 2.0).tan();
                        (Projection::Pinhole, f, f)
                    }
                    (None, Some(fx)) => {
                        let fx = self.positive(&p.key("fx"), fx, "pixels")?;
                        let fy =
                            c.fy.map(|v| self.positive(&p.key("fy"), v, "pixels"))
                                .transpose()?
                                .unwrap_or(fx);
                        (Projection::Pinhole, fx, fy)
                    }
                }
            }
            ProjectionKind::Orthographic => {
                for (field, given) in [
                    ("horizontal_fov", c.horizontal_fov.is_some()),
                    ("fx", c.fx.is_some()),
                    ("fy", c.fy.is_some()),
                ] {
                    if given {
                        return Err(self.invalid(
                            &p.key(field),
                            "(given)",
                            "an orthographic camera takes pixels_per_m",
                        ));
                    }
                }
                let s = c.pixels_per_m.ok_or_else(|| {
                    self.invalid(
                        &p.key("pixels_per_m"),
                        "(missing)",
                        "an orthographic camera needs pixels_per_m",
                    )
                })?;
                let s = self.positive(&p.key("pixels_per_m"), s, "pixels per metre")?;
                (Projection::Orthographic, s, s)
            }
        };
        let intrinsics = Intrinsics {
            fx,
            fy,
            cx,
            cy,
            width,
            height,
        };
        let camera_error = |source| ScenarioError::Camera {
            at: self.at(p),
            field: p.to_string(),
            source: Box::new(source),
        };
        let camera = match (&c.look_at, &c.pose) {
            (Some(_), Some(_)) => return Err(self.invalid(&p.key("pose"), "(given)", "give look_at or pose, not both")),
            (None, None) => return Err(self.invalid(&p.key("look_at"), "(missing)", "place the camera with look_at = { eye = [..], target = [..] } or pose = { xyz = [..], rpy = [..] } (OpenCV axes: z forward, y down)")),
            (Some(l), None) => {
                let lp = p.key("look_at");
                let eye = Point3::from(self.vector(&lp.key("eye"), l.eye)?);
                let target = Point3::from(self.vector(&lp.key("target"), l.target)?);
                let up = self.vector(&lp.key("up"), l.up.unwrap_or([0.0, 0.0, 1.0]))?;
                Camera::look_at(name, intrinsics, projection, eye, target, up).map_err(camera_error)?
            }
            (None, Some(pose)) => {
                let world_from_camera = self.pose(&p.key("pose"), pose)?;
                Camera::new(name, intrinsics, projection, world_from_camera).map_err(camera_error)?
            }
        };
        let depth = match &c.depth {
            None => DepthSensor::Perfect,
            Some(d) => self.depth_sensor(&p.key("depth"), d)?,
        };
        let colour = match &c.colour {
            None => ColourSensor::Perfect,
            Some(col) => {
                let cp = p.key("colour");
                let sigma = self.in_range(
                    &cp.key("noise_sigma"),
                    col.noise_sigma,
                    0.0,
                    64.0,
                    "a noise standard deviation (8-bit levels)",
                )?;
                let shot = col
                    .shot_noise
                    .map(|s| {
                        self.in_range(
                            &cp.key("shot_noise"),
                            s,
                            0.0,
                            16.0,
                            "a shot-noise variance per level",
                        )
                    })
                    .transpose()?
                    .unwrap_or(0.0);
                if sigma == 0.0 && shot == 0.0 {
                    ColourSensor::Perfect
                } else {
                    ColourSensor::Noisy {
                        sigma: sigma as f32,
                        shot: shot as f32,
                    }
                }
            }
        };
        Ok(CameraSpec {
            camera: Arc::new(camera),
            depth,
            colour,
        })
    }

    fn depth_sensor(
        &self,
        p: &FieldPath,
        d: &DepthSensorFile,
    ) -> Result<DepthSensor, ScenarioError> {
        let overrides = [
            ("min_range_m", d.min_range_m),
            ("max_range_m", d.max_range_m),
            ("baseline_m", d.baseline_m),
            ("focal_px", d.focal_px),
            ("disparity_step_px", d.disparity_step_px),
            ("axial_base_m", d.axial_base_m),
            ("axial_quadratic", d.axial_quadratic),
            ("axial_angle", d.axial_angle),
            ("lateral_base_px", d.lateral_base_px),
            ("lateral_angle_px", d.lateral_angle_px),
            ("max_incidence_deg", d.max_incidence_deg),
            ("discontinuity_fraction", d.discontinuity_fraction),
            ("discontinuity_dropout", d.discontinuity_dropout),
        ];
        match d.model {
            DepthModelKind::Perfect => {
                let given = overrides
                    .iter()
                    .find(|(_, v)| v.is_some())
                    .map(|(f, _)| *f)
                    .or(d.projector_shadow.map(|_| "projector_shadow"));
                if let Some(field) = given {
                    return Err(self.invalid(&p.key(field), "(given)", "a perfect sensor has no parameters; set model = \"kinect_v1\" or remove it"));
                }
                Ok(DepthSensor::Perfect)
            }
            DepthModelKind::KinectV1 => {
                let mut k = KinectV1Params::default();
                let get = |field: &str,
                           v: Option<f64>,
                           lo: f64,
                           hi: f64,
                           default: f64,
                           what: &str|
                 -> Result<f64, ScenarioError> {
                    v.map(|v| self.in_range(&p.key(field), v, lo, hi, what))
                        .transpose()
                        .map(|v| v.unwrap_or(default))
                };
                k.min_range_m = get(
                    "min_range_m",
                    d.min_range_m,
                    0.01,
                    100.0,
                    k.min_range_m,
                    "a range (m)",
                )?;
                k.max_range_m = get(
                    "max_range_m",
                    d.max_range_m,
                    0.01,
                    100.0,
                    k.max_range_m,
                    "a range (m)",
                )?;
                k.baseline_m = get(
                    "baseline_m",
                    d.baseline_m,
                    1e-3,
                    1.0,
                    k.baseline_m,
                    "a baseline (m)",
                )?;
                k.focal_px = get(
                    "focal_px",
                    d.focal_px,
                    1.0,
                    1e5,
                    k.focal_px,
                    "a focal length (px)",
                )?;
                k.disparity_step_px = get(
                    "disparity_step_px",
                    d.disparity_step_px,
                    0.0,
                    10.0,
                    k.disparity_step_px,
                    "a disparity step (px; 0 disables quantisation)",
                )?;
                k.axial_base_m = get(
                    "axial_base_m",
                    d.axial_base_m,
                    0.0,
                    1.0,
                    k.axial_base_m,
                    "a noise level (m)",
                )?;
                k.axial_quadratic = get(
                    "axial_quadratic",
                    d.axial_quadratic,
                    0.0,
                    1.0,
                    k.axial_quadratic,
                    "a coefficient (m per m^2)",
                )?;
                k.axial_angle = get(
                    "axial_angle",
                    d.axial_angle,
                    0.0,
                    1.0,
                    k.axial_angle,
                    "a coefficient",
                )?;
                k.lateral_base_px = get(
                    "lateral_base_px",
                    d.lateral_base_px,
                    0.0,
                    20.0,
                    k.lateral_base_px,
                    "a noise level (px)",
                )?;
                k.lateral_angle_px = get(
                    "lateral_angle_px",
                    d.lateral_angle_px,
                    0.0,
                    20.0,
                    k.lateral_angle_px,
                    "a coefficient (px)",
                )?;
                k.max_incidence_rad = get(
                    "max_incidence_deg",
                    d.max_incidence_deg,
                    1.0,
                    90.0,
                    k.max_incidence_rad.to_degrees(),
                    "an angle (degrees)",
                )?
                .to_radians();
                k.discontinuity_fraction = get(
                    "discontinuity_fraction",
                    d.discontinuity_fraction,
                    0.0,
                    10.0,
                    k.discontinuity_fraction,
                    "a relative depth jump",
                )?;
                k.discontinuity_dropout = get(
                    "discontinuity_dropout",
                    d.discontinuity_dropout,
                    0.0,
                    1.0,
                    k.discontinuity_dropout,
                    "a probability",
                )?;
                k.projector_shadow = d.projector_shadow.unwrap_or(k.projector_shadow);
                if k.min_range_m >= k.max_range_m {
                    return Err(self.invalid(
                        &p.key("max_range_m"),
                        k.max_range_m,
                        format!("must exceed min_range_m ({})", k.min_range_m),
                    ));
                }
                Ok(DepthSensor::KinectV1(k))
            }
        }
    }
}
