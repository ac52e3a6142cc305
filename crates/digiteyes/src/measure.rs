//! Feature measurement (section 4): local trackers placed at the projection of the previous
//! estimate find each link's axis line and each tip's centre in the grey image.
//!
//! **Links.** A link tracker samples the image in `slices_per_link` slices perpendicular to
//! the projected axis, evenly spaced over the middle of the link (15 % to 85 % of its length,
//! away from the joints where neighbouring links overlap). On each side of each slice it
//! searches a window beyond the predicted occluding edge (and up to the same distance, at most
//! 75 % of the half-width, inside it) for the derivative peak of the expected sign nearest to
//! the prediction (`vision::profile`). The window is `search_window_px`, or
//! `search_window_radii` projected radii if that is less. The slice's axis point is
//! the prediction shifted by the mean displacement of the edges found: the midpoint rule when
//! both sides are found, extrapolation by the projected radius when only one is (the predicted
//! half-width is exact for both camera models, see [`crate::geometry`]). A slice whose two
//! edges measure a width more than `max_width_change` off the predicted one is dropped (its
//! edges belong to different objects). A total-least-squares line through two or more axis
//! points is the measured link feature; while its farthest point is more than
//! `line_outlier_px` off (and more than two remain), that point is dropped and the line
//! refitted. Links seen nearly end-on (`min_foreshortening`) or shorter than
//! `min_link_length_px` are not measured: their outline is mostly end caps and neighbours.
//!
//! **Tips.** A tip tracker casts `tip_rays` rays from the predicted tip centre, fanned over
//! ±60 degrees about the projected dome direction (all round when the finger points at the
//! camera), and searches each for the tip's outline near its predicted distance. Each edge
//! found measures the displacement of the outline along its ray; the least-squares 2-D
//! displacement from two or more rays moves the predicted centre to the measured one.
//!
//! **Polarity.** The expected sign is that of a bright body on a darker background
//! ([`Contrast::Brighter`]), the reverse, either sign, or learned per camera from the first
//! frame at the known start ([`Contrast::Auto`]).
//!
//! **Self-occlusion.** With [`OcclusionMap`] given, slice sides and tip rays whose predicted
//! edge is covered, just inside or just outside, by a nearer solid of another link in the
//! predicted configuration are skipped (see [`crate::occlusion`]).
//!
//! Nothing allocates once the buffers have grown to the largest slice.

use crate::features::FeatureModel;
use crate::geometry::{crossing, project, project_cylinder, sphere_outline_distance};
use crate::occlusion::{Candidates, OcclusionMap};
use kinematics::{Camera, Poses};
use nalgebra::{Matrix2, Point2, Point3, Vector2, Vector3};
use vision::GrayF32;
use vision::profile::{PeakChoice, Polarity, Segment, derivative, find_peak, sample_segment};

/// Fractions of a link's axis covered by its slices (away from the joints).
pub const SLICE_SPAN: (f64, f64) = (0.15, 0.85);
/// Half-angle of the fan of tip rays about the projected dome direction (degrees).
pub const TIP_FAN_DEG: f64 = 60.0;
/// Largest angle (degrees) between a measured link line and the predicted axis.
pub const MAX_LINE_TURN_DEG: f64 = 30.0;
/// Distance (px) inside and outside a predicted edge at which occlusion is tested.
const OCCLUSION_PROBE_PX: f64 = 1.5;

/// The expected brightness of the body against what surrounds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Contrast {
    /// The body is brighter than the background: edges darken going outwards.
    Brighter,
    /// The body is darker than the background.
    Darker,
    /// Accept either sign (the nearest peak of any sign).
    Either,
    /// Learn the sign per camera from the first frame at the known start state (majority
    /// of the edges found near their predictions); [`Contrast::Brighter`] if none is found.
    Auto,
}

impl Contrast {
    /// The `vision::profile` polarity of an edge searched from inside the body outwards.
    /// `Auto` must be resolved first; before it is, it searches for either sign.
    pub fn outward_polarity(self) -> Polarity {
        match self {
            Contrast::Brighter => Polarity::Falling,
            Contrast::Darker => Polarity::Rising,
            Contrast::Either | Contrast::Auto => Polarity::Either,
        }
    }

    /// Name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Contrast::Brighter => "brighter",
            Contrast::Darker => "darker",
            Contrast::Either => "either",
            Contrast::Auto => "auto",
        }
    }
}

/// How a slice's intensity profile is differentiated before the peak search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Differences {
    /// Central differences `(p[i + 1] - p[i - 1]) / 2` at the samples
    /// (`vision::profile::derivative`).
    Central,
    /// Forward differences `p[i + 1] - p[i]` at the half-sample positions: the narrowest
    /// derivative, least pulled towards the body by the shading ramp inside a hard silhouette
    /// (see the crate's tests and report for the bias it removes).
    Forward,
}

/// Parameters of the local trackers.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureSettings {
    /// How far beyond (and inside) a predicted edge the search reaches, at most (px).
    pub search_window_px: f64,
    /// ... and at most this many projected radii of the link or tip, so that small (distant)
    /// fingers are not searched as far as their neighbours (a neighbour one finger width away
    /// would otherwise be the "nearest feature").
    pub search_window_radii: f64,
    /// Slices per link.
    pub slices_per_link: usize,
    /// Rays per tip.
    pub tip_rays: usize,
    /// Smallest derivative peak accepted as an edge (grey levels per pixel).
    #[serde(with = "vision::serde_f32")]
    pub min_gradient: f32,
    /// Axis points farther than this from the line fit are dropped, worst first (px).
    pub line_outlier_px: f64,
    /// Links whose projected axis is shorter than this are not measured (px).
    pub min_link_length_px: f64,
    /// Links seen more end-on than this are not measured: the sine of the angle between the
    /// axis and the line of sight (their silhouette is then mostly end caps and neighbours).
    pub min_foreshortening: f64,
    /// A slice whose two edges measure a width that differs from the predicted one by more
    /// than this fraction of it is dropped (the edges belong to different objects).
    pub max_width_change: f64,
    /// How profiles are differentiated.
    pub differences: Differences,
}

impl Default for MeasureSettings {
    fn default() -> Self {
        Self {
            search_window_px: 10.0,
            search_window_radii: 1.5,
            slices_per_link: 6,
            tip_rays: 5,
            min_gradient: 0.05,
            line_outlier_px: 1.5,
            min_link_length_px: 6.0,
            min_foreshortening: 0.4,
            max_width_change: 0.35,
            differences: Differences::Forward,
        }
    }
}

impl MeasureSettings {
    /// The search window (px) for an edge predicted `radius_px` from its axis or centre.
    pub fn window_px(&self, radius_px: f64) -> f64 {
        self.search_window_px
            .min(self.search_window_radii * radius_px)
            .max(MIN_WINDOW_PX)
    }
}

/// The search window never shrinks below this (px).
const MIN_WINDOW_PX: f64 = 2.0;

/// A measured link feature: the image line `normal . p = offset_px`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineMeasurement {
    /// Unit normal of the line, oriented like the predicted slice normal.
    pub normal: Vector2<f64>,
    /// Signed distance of the line from the pixel origin along `normal` (px).
    pub offset_px: f64,
    /// Axis points the line was fitted to.
    pub points: u16,
}

impl LineMeasurement {
    /// Signed distance (px) of pixel `p` from the line (DigitEyes eq. 3).
    #[inline]
    pub fn distance(&self, p: &Point2<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset_px
    }
}

/// A measured tip feature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipMeasurement {
    /// The measured projection of the tip centre (px).
    pub point_px: Point2<f64>,
    /// Rays whose edge was found.
    pub rays: u16,
}

/// What a feature is, for the record of edges found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeatureRef {
    /// Link feature `i` of the feature model.
    Link(usize),
    /// Tip feature `i`.
    Tip(usize),
}

/// An edge found by a local tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgePoint {
    /// The feature whose tracker found it.
    pub feature: FeatureRef,
    /// Image position (px).
    pub point_px: Point2<f64>,
    /// Where the edge was predicted on the same slice or ray (px).
    pub predicted_px: Point2<f64>,
    /// Derivative at the edge, outwards, grey levels per pixel (negative: the body is brighter).
    pub gradient: f32,
}

/// Counts of one camera's measurement pass.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeasureCounts {
    /// Link features predicted in view and long enough to measure.
    pub predicted_links: usize,
    /// Link features measured.
    pub measured_links: usize,
    /// Tip features predicted in view.
    pub predicted_tips: usize,
    /// Tip features measured.
    pub measured_tips: usize,
    /// Slice sides and tip rays searched.
    pub searches: usize,
    /// Slice sides and tip rays skipped as self-occluded in the prediction.
    pub occluded: usize,
    /// Searches that found an edge.
    pub edges: usize,
}

/// One camera's measured features (indexed like the feature model's links and tips).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ViewMeasurements {
    /// Per link feature, its measured line.
    pub lines: Vec<Option<LineMeasurement>>,
    /// Per tip feature, its measured centre.
    pub tips: Vec<Option<TipMeasurement>>,
    /// Every edge found (for overlays and tests).
    pub edges: Vec<EdgePoint>,
    /// Counts.
    pub counts: MeasureCounts,
}

impl ViewMeasurements {
    /// Empty measurements for `features`.
    pub fn for_features(features: &FeatureModel) -> Self {
        Self {
            lines: vec![None; features.links.len()],
            tips: vec![None; features.tips.len()],
            edges: Vec::new(),
            counts: MeasureCounts::default(),
        }
    }

    fn clear(&mut self, features: &FeatureModel) {
        self.lines.clear();
        self.lines.resize(features.links.len(), None);
        self.tips.clear();
        self.tips.resize(features.tips.len(), None);
        self.edges.clear();
        self.counts = MeasureCounts::default();
    }

    /// Perfect measurements of every feature in view at the link poses `poses`: the exact
    /// projected axis lines and tip centres (no image). For studying the estimator on its own
    /// (tests, the Cramér-Rao floor).
    pub fn ideal(features: &FeatureModel, camera: &Camera, poses: &Poses) -> Self {
        let mut out = Self::for_features(features);
        let to_camera =
            |link, p: &Point3<f64>| camera.point_in_camera(&poses.point_in_world(link, p));
        for (i, f) in features.links.iter().enumerate() {
            let a = project(camera, &to_camera(f.link, &f.start_in_link));
            let b = project(camera, &to_camera(f.link, &f.end_in_link));
            if let (Some(a), Some(b)) = (a, b) {
                let d = b - a;
                if d.norm() > 1e-9 {
                    let normal = Vector2::new(-d.y, d.x).normalize();
                    out.lines[i] = Some(LineMeasurement {
                        normal,
                        offset_px: normal.dot(&a.coords),
                        points: 2,
                    });
                    out.counts.predicted_links += 1;
                    out.counts.measured_links += 1;
                }
            }
        }
        for (i, f) in features.tips.iter().enumerate() {
            if let Some(point_px) = project(camera, &to_camera(f.link, &f.centre_in_link)) {
                out.tips[i] = Some(TipMeasurement { point_px, rays: 0 });
                out.counts.predicted_tips += 1;
                out.counts.measured_tips += 1;
            }
        }
        out
    }

    /// Measured features (lines plus tips).
    pub fn measured(&self) -> usize {
        self.counts.measured_links + self.counts.measured_tips
    }

    /// Predicted features (lines plus tips).
    pub fn predicted(&self) -> usize {
        self.counts.predicted_links + self.counts.predicted_tips
    }
}

/// The local trackers' reusable buffers.
#[derive(Clone, Debug, Default)]
pub struct Measurer {
    profile: Vec<f32>,
    derivative: Vec<f32>,
    axis_points: Vec<Point2<f64>>,
    candidates: Candidates,
}

/// One camera's inputs to a measurement pass.
pub struct ViewInput<'a> {
    /// The camera.
    pub camera: &'a Camera,
    /// Its grey image in [0, 1].
    pub grey: &'a GrayF32,
    /// The body's solids placed for this camera at the predicted configuration, if
    /// self-occlusion is to be handled.
    pub occlusion: Option<&'a OcclusionMap>,
}

/// An edge search along `origin + s * direction` around `predicted_s` (px).
struct Search {
    origin: Point2<f64>,
    direction: Vector2<f64>,
    predicted_s: f64,
}

impl Search {
    fn at(&self, s: f64) -> Point2<f64> {
        self.origin + self.direction * s
    }
}

impl Measurer {
    /// Measures every feature of `features` in one camera at the link poses `poses` (the
    /// predicted configuration), into `out`.
    pub fn measure(
        &mut self,
        view: &ViewInput<'_>,
        features: &FeatureModel,
        poses: &Poses,
        settings: &MeasureSettings,
        polarity: Polarity,
        out: &mut ViewMeasurements,
    ) {
        out.clear(features);
        let camera_from_world = view.camera.camera_from_world();
        for (i, f) in features.links.iter().enumerate() {
            let world_from_link = poses.world_from_link(f.link);
            let start = camera_from_world * (world_from_link * f.start_in_link);
            let end = camera_from_world * (world_from_link * f.end_in_link);
            out.lines[i] = self.measure_link(
                view,
                (i, f.link.0, f.radius_m),
                (&start, &end),
                settings,
                polarity,
                out,
            );
        }
        for (i, f) in features.tips.iter().enumerate() {
            let world_from_link = poses.world_from_link(f.link);
            let centre = camera_from_world * (world_from_link * f.centre_in_link);
            let dome = camera_from_world.rotation * (world_from_link.rotation * f.dome_in_link);
            let dome_end = centre + dome * f.radius_m;
            out.tips[i] = self.measure_tip(
                view,
                (i, f.link.0, f.radius_m),
                (&centre, &dome_end),
                settings,
                polarity,
                out,
            );
        }
    }

    /// One link tracker. `id` = (feature index, link index, radius).
    fn measure_link(
        &mut self,
        view: &ViewInput<'_>,
        id: (usize, usize, f64),
        (start, end): (&Point3<f64>, &Point3<f64>),
        settings: &MeasureSettings,
        polarity: Polarity,
        out: &mut ViewMeasurements,
    ) -> Option<LineMeasurement> {
        let (feature, link, radius) = id;
        let projected = project_cylinder(view.camera, start, end, radius)?;
        if projected.length_px() < settings.min_link_length_px
            || foreshortening(view.camera, start, end) < settings.min_foreshortening
        {
            return None;
        }
        out.counts.predicted_links += 1;
        let reach = settings.search_window_px + 2.0 * OCCLUSION_PROBE_PX;
        let corners = projected.edges_px.iter().flatten();
        self.select_candidates(view, link, bounds_of(corners, reach));
        let direction = projected.direction();
        let normal = Vector2::new(-direction.y, direction.x);
        self.axis_points.clear();
        let slices = settings.slices_per_link.max(2);
        for j in 0..slices {
            let t = SLICE_SPAN.0 + (SLICE_SPAN.1 - SLICE_SPAN.0) * j as f64 / (slices - 1) as f64;
            let axis_point = start + (end - start) * t;
            let Some(centre) = project(view.camera, &axis_point) else {
                continue;
            };
            // Per side: (sign along the normal, predicted distance, measured outward shift).
            let mut sides = [None, None];
            for (side, edge) in sides.iter_mut().zip(&projected.edges_px) {
                let Some(s) = crossing(&centre, &normal, &edge[0], &edge[1]) else {
                    continue;
                };
                if s.abs() < 0.5 {
                    continue;
                }
                let sign = s.signum();
                let search = Search {
                    origin: centre,
                    direction: normal * sign,
                    predicted_s: s.abs(),
                };
                let hit = self.search_side(
                    view,
                    &search,
                    (FeatureRef::Link(feature), axis_point.z),
                    settings,
                    polarity,
                    out,
                );
                *side = hit.map(|measured_s| (sign, s.abs(), measured_s - s.abs()));
            }
            if let Some(shift) = axis_shift(&sides, settings.max_width_change) {
                self.axis_points.push(centre + normal * shift);
            }
        }
        let line = fit_line(&mut self.axis_points, settings.line_outlier_px)?;
        let turn = line.normal.dot(&normal);
        if turn.abs() < MAX_LINE_TURN_DEG.to_radians().cos() {
            return None;
        }
        out.counts.measured_links += 1;
        Some(if turn < 0.0 {
            LineMeasurement {
                normal: -line.normal,
                offset_px: -line.offset_px,
                points: line.points,
            }
        } else {
            line
        })
    }

    /// One tip tracker. `id` = (feature index, link index, radius); `dome_end` is the
    /// camera-frame point one radius out along the dome axis.
    fn measure_tip(
        &mut self,
        view: &ViewInput<'_>,
        id: (usize, usize, f64),
        (centre, dome_end): (&Point3<f64>, &Point3<f64>),
        settings: &MeasureSettings,
        polarity: Polarity,
        out: &mut ViewMeasurements,
    ) -> Option<TipMeasurement> {
        let (feature, link, radius) = id;
        let centre_px = project(view.camera, centre)?;
        let dome_px = project(view.camera, dome_end)?;
        let axis = dome_px - centre_px;
        let radius_px =
            sphere_outline_distance(view.camera, centre, radius, &centre_px, &Vector2::x())
                .unwrap_or(0.0);
        if !view.camera.in_image(&centre_px) || radius_px.is_nan() || radius_px <= 0.5 {
            return None;
        }
        out.counts.predicted_tips += 1;
        let reach = radius_px * 1.5 + settings.search_window_px + 2.0 * OCCLUSION_PROBE_PX;
        self.select_candidates(view, link, bounds_of(std::iter::once(&centre_px), reach));
        let rays = settings.tip_rays.max(2);
        // Fan about the dome direction, or all round when it is foreshortened to a point.
        let (base_angle, spread) = if axis.norm() > 0.3 * radius_px {
            let fan = TIP_FAN_DEG.to_radians();
            (axis.y.atan2(axis.x) - fan, 2.0 * fan / (rays - 1) as f64)
        } else {
            (0.0, std::f64::consts::TAU / rays as f64)
        };
        let mut normal_matrix = Matrix2::zeros();
        let mut rhs = Vector2::zeros();
        let mut found: u16 = 0;
        for k in 0..rays {
            let angle = base_angle + spread * k as f64;
            let direction = Vector2::new(angle.cos(), angle.sin());
            let Some(t) =
                sphere_outline_distance(view.camera, centre, radius, &centre_px, &direction)
            else {
                continue;
            };
            let search = Search {
                origin: centre_px,
                direction,
                predicted_s: t,
            };
            let depth = centre.z - radius;
            let hit = self.search_side(
                view,
                &search,
                (FeatureRef::Tip(feature), depth),
                settings,
                polarity,
                out,
            );
            if let Some(measured_s) = hit {
                normal_matrix += direction * direction.transpose();
                rhs += direction * (measured_s - t);
                found += 1;
            }
        }
        if found < 2 || normal_matrix.determinant() < 0.05 {
            return None;
        }
        let displacement = normal_matrix.try_inverse()? * rhs;
        if displacement.norm() > 2.0 * settings.window_px(radius_px) {
            return None;
        }
        out.counts.measured_tips += 1;
        Some(TipMeasurement {
            point_px: centre_px + displacement,
            rays: found,
        })
    }

    /// Searches one slice side or tip ray for the edge of `polarity` (outwards) nearest to
    /// its prediction, unless self-occlusion rules it out; returns the measured distance from
    /// the search origin (px). `owner` = (feature, fallback depth of its link); the occlusion
    /// candidates must have been selected for the feature.
    fn search_side(
        &mut self,
        view: &ViewInput<'_>,
        search: &Search,
        owner: (FeatureRef, f64),
        settings: &MeasureSettings,
        polarity: Polarity,
        out: &mut ViewMeasurements,
    ) -> Option<f64> {
        let (feature, depth_m) = owner;
        let predicted = search.predicted_s;
        if let Some(map) = view.occlusion {
            let inside = search.at((predicted - OCCLUSION_PROBE_PX).max(0.5 * predicted));
            let outside = search.at(predicted + OCCLUSION_PROBE_PX);
            let clear = map.edge_is_clear(
                view.camera,
                &self.candidates,
                inside.into(),
                outside.into(),
                depth_m,
            );
            if !clear {
                out.counts.occluded += 1;
                return None;
            }
        }
        out.counts.searches += 1;
        let window = settings.window_px(predicted);
        let inward = window.min(0.75 * predicted);
        let (s0, s1) = (predicted - inward, predicted + window);
        let samples = (s1 - s0).ceil() as usize + 1;
        if samples < 3 {
            return None;
        }
        if self.profile.len() < samples {
            self.profile.resize(samples, 0.0);
            self.derivative.resize(samples, 0.0);
        }
        let (a, b) = (search.at(s0), search.at(s1));
        let segment = Segment::new([a.x as f32, a.y as f32], [b.x as f32, b.y as f32]);
        let profile = &mut self.profile[..samples];
        sample_segment(view.grey, &segment, profile).ok()?;
        let spacing = (s1 - s0) / (samples - 1) as f64;
        // Position of derivative sample i, in samples of the profile.
        let (slope, origin) = match settings.differences {
            Differences::Central => {
                let slope = &mut self.derivative[..samples];
                derivative(profile, slope);
                (&self.derivative[..samples], 0.0)
            }
            Differences::Forward => {
                let slope = &mut self.derivative[..samples - 1];
                for (d, w) in slope.iter_mut().zip(profile.windows(2)) {
                    *d = w[1] - w[0];
                }
                (&self.derivative[..samples - 1], 0.5)
            }
        };
        let predicted_index = (inward / spacing - origin) as f32;
        let min_peak = settings.min_gradient * spacing as f32;
        let peak = find_peak(
            slope,
            polarity,
            min_peak,
            PeakChoice::NearestTo(predicted_index),
        )?;
        let measured = s0 + (f64::from(peak.position) + origin) * spacing;
        out.counts.edges += 1;
        out.edges.push(EdgePoint {
            feature,
            point_px: search.at(measured),
            predicted_px: search.at(predicted),
            gradient: peak.value / spacing as f32,
        });
        Some(measured)
    }
}

impl Measurer {
    /// Selects the occlusion candidates for a feature of `link` inside `bounds_px`.
    fn select_candidates(&mut self, view: &ViewInput<'_>, link: usize, bounds_px: [f64; 4]) {
        if let Some(map) = view.occlusion {
            map.candidates(link, bounds_px, &mut self.candidates);
        }
    }
}

/// How much of a link's length survives projection: the sine of the angle between its axis
/// and the line of sight to its middle (1: across the view, 0: end-on).
fn foreshortening(camera: &Camera, start: &Point3<f64>, end: &Point3<f64>) -> f64 {
    let axis = (end - start).normalize();
    let sight = match camera.projection() {
        kinematics::Projection::Orthographic => Vector3::z(),
        kinematics::Projection::Pinhole => nalgebra::center(start, end).coords.normalize(),
    };
    (axis - sight * axis.dot(&sight)).norm()
}

/// The slice's axis displacement along the normal (px) from the edges found on its two sides
/// (sign along the normal, predicted distance, measured outward shift): the mean of the
/// sides' displacements (the midpoint rule when both are found, extrapolation by the
/// projected radius when one is). `None` when neither is found, or when both are but the
/// width they measure differs from the predicted one by more than `max_width_change` of it
/// (two different objects' edges).
fn axis_shift(sides: &[Option<(f64, f64, f64)>; 2], max_width_change: f64) -> Option<f64> {
    match sides {
        [Some((s0, w0, d0)), Some((s1, w1, d1))] => {
            ((d0 + d1).abs() <= max_width_change * (w0 + w1)).then(|| 0.5 * (s0 * d0 + s1 * d1))
        }
        [Some((s, _, d)), None] | [None, Some((s, _, d))] => Some(s * d),
        [None, None] => None,
    }
}

/// The pixel box around `points`, grown by `margin` px.
fn bounds_of<'a>(points: impl Iterator<Item = &'a Point2<f64>>, margin: f64) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in points {
        b = [b[0].min(p.x), b[1].min(p.y), b[2].max(p.x), b[3].max(p.y)];
    }
    [b[0] - margin, b[1] - margin, b[2] + margin, b[3] + margin]
}

/// Total-least-squares line through `points` (at least two, spanning at least 2 px). While
/// the farthest point is more than `outlier_px` from the fit and more than two remain, it is
/// dropped and the line refitted. `points` is reordered and shortened.
pub fn fit_line(points: &mut Vec<Point2<f64>>, outlier_px: f64) -> Option<LineMeasurement> {
    loop {
        let line = fit_once(points)?;
        let worst = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i, line.distance(p).abs()))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match worst {
            Some((i, d)) if d > outlier_px && points.len() > 2 => {
                points.swap_remove(i);
            }
            _ => return Some(line),
        }
    }
}

fn fit_once(points: &[Point2<f64>]) -> Option<LineMeasurement> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold(Vector2::zeros(), |acc, p| acc + p.coords)
        / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p.coords - mean;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    // The line direction is the eigenvector of the larger eigenvalue of the scatter matrix.
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let direction = Vector2::new(angle.cos(), angle.sin());
    let spread = points
        .iter()
        .map(|p| direction.dot(&(p.coords - mean)))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s), hi.max(s))
        });
    if spread.1 - spread.0 < 2.0 {
        return None;
    }
    let normal = Vector2::new(-direction.y, direction.x);
    Some(LineMeasurement {
        normal,
        offset_px: normal.dot(&mean),
        points: points.len().min(u16::MAX as usize) as u16,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_fit_recovers_a_line_and_drops_an_outlier() {
        let mut pts: Vec<Point2<f64>> = (0..6)
            .map(|i| Point2::new(10.0 + 4.0 * i as f64, 20.0 + 2.0 * i as f64))
            .collect();
        pts.push(Point2::new(18.0, 40.0));
        let line = fit_line(&mut pts, 1.5).expect("line");
        assert_eq!(line.points, 6);
        for i in 0..6 {
            let p = Point2::new(10.0 + 4.0 * i as f64, 20.0 + 2.0 * i as f64);
            assert!(line.distance(&p).abs() < 1e-9);
        }
        assert!((line.normal.norm() - 1.0).abs() < 1e-12);
        let mut one = vec![Point2::new(1.0, 1.0)];
        assert_eq!(fit_line(&mut one, 1.0), None);
        let mut close = vec![Point2::new(1.0, 1.0), Point2::new(1.5, 1.0)];
        assert_eq!(fit_line(&mut close, 1.0), None);
    }
}
