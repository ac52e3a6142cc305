//! The link tracker on a rendered cylinder (noise-free): its edges lie on the exact projected
//! silhouette to sub-pixel accuracy, at several image angles and tilts, for both camera models.
//!
//! Two effects limit the accuracy of a single edge, and this test's bounds are set by them:
//!
//! * the renderer does not anti-alias (a pixel shows the surface at its centre), so a hard
//!   edge can lie anywhere between the two pixel centres that straddle it: up to 0.5 px off;
//! * under a directional light the surface darkens towards the rim where it turns away from
//!   the light, so the steepest grey-level change sits up to about half a pixel inside the
//!   true silhouette on the lit side (with ambient light only the mean error is about 0.15 px
//!   and unbiased).
//!
//! Slices cross the pixel grid at different phases unless the edge is axis-aligned, and both
//! sides shift inwards together, so the fitted axis line is better than single edges.

use digiteyes::FeatureModel;
use digiteyes::geometry::project_cylinder;
use digiteyes::measure::{FeatureRef, MeasureSettings, Measurer, ViewInput, ViewMeasurements};
use digiteyes::synthetic::{SyntheticRig, intrinsics_640x480};
use kinematics::model::{LinkSpec, ModelBuilder};
use kinematics::{BaseKind, Camera, Model, Projection, Shape, ShapeKind};
use nalgebra::{Point2, Point3, UnitQuaternion, Vector3};
use std::sync::Arc;
use vision::profile::Polarity;

const RADIUS_M: f64 = 0.01;

/// A floating rod: one link carrying a 60 mm cylinder of radius 10 mm along its x axis.
fn rod() -> Arc<Model> {
    let mut b = ModelBuilder::new("rod", "");
    b.base = BaseKind::Floating;
    let skin = b.material("skin", Some([0.86, 0.64, 0.52]));
    b.links.push(LinkSpec {
        name: "rod".into(),
        visuals: vec![Shape {
            kind: ShapeKind::Cylinder {
                radius: RADIUS_M,
                length: 0.06,
            },
            link_from_shape: kinematics::pose::pose_from_xyz_rpy(
                [0.0; 3],
                [0.0, std::f64::consts::FRAC_PI_2, 0.0],
            ),
            material: skin,
        }],
        ..LinkSpec::default()
    });
    Arc::new(b.build().expect("rod model"))
}

fn camera(projection: Projection) -> Arc<Camera> {
    let eye = Point3::new(0.0, -0.05, 0.4);
    let target = Point3::origin();
    let k = intrinsics_640x480(projection, (target - eye).norm());
    Arc::new(Camera::look_at("top", k, projection, eye, target, Vector3::y()).expect("camera"))
}

/// The rod state: turned by `angle_deg` about world z, then tilted by `tilt_deg` about its own
/// y axis (towards the camera), centred at `offset`.
fn state(angle_deg: f64, tilt_deg: f64, offset: [f64; 2]) -> Vec<f64> {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt_deg.to_radians());
    vec![offset[0], offset[1], 0.0, r.w, r.i, r.j, r.k]
}

fn distance_to_line(p: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let d = (b - a).normalize();
    (p - a).perp(&d).abs()
}

/// Error statistics (px) of one set-up.
#[derive(Default)]
struct Errors {
    edge_sum: f64,
    edges: usize,
    edge_worst: f64,
    line_sum: f64,
    lines: usize,
    line_worst: f64,
}

#[test]
fn edges_lie_on_the_rendered_silhouette() {
    let model = rod();
    let features = FeatureModel::of_model(&model).expect("features");
    let settings = MeasureSettings::default();
    let mut measurer = Measurer::default();
    let mut measured = ViewMeasurements::for_features(&features);
    let mut errors = Errors::default();
    for projection in [Projection::Pinhole, Projection::Orthographic] {
        let cam = camera(projection);
        let mut rig = SyntheticRig::new(Arc::clone(&model), vec![Arc::clone(&cam)]);
        for (angle, tilt, offset) in [
            (0.0, 0.0, [0.0, 0.0]),
            (12.0, 0.0, [0.01, -0.004]),
            (33.0, 20.0, [-0.02, 0.01]),
            (45.0, 0.0, [0.0, 0.0]),
            (62.0, -30.0, [0.015, 0.02]),
            (90.0, 0.0, [0.003, 0.0]),
            (127.0, 35.0, [-0.01, -0.015]),
        ] {
            let q = state(angle, tilt, offset);
            let observation = rig.observe(0, 0.0, &q).expect("render");
            let poses = model.forward(&q).expect("state");
            let view = ViewInput {
                camera: &cam,
                grey: observation.views[0].grey().expect("grey"),
                occlusion: None,
            };
            measurer.measure(
                &view,
                &features,
                &poses,
                &settings,
                Polarity::Falling,
                &mut measured,
            );
            let f = &features.links[0];
            let to_camera = |p: &Point3<f64>| cam.point_in_camera(&poses.point_in_world(f.link, p));
            let truth = project_cylinder(
                &cam,
                &to_camera(&f.start_in_link),
                &to_camera(&f.end_in_link),
                RADIUS_M,
            )
            .expect("in view");
            let case = format!("{projection:?} at {angle} deg, tilt {tilt} deg");
            let edges: Vec<_> = measured
                .edges
                .iter()
                .filter(|e| e.feature == FeatureRef::Link(0))
                .collect();
            assert_eq!(
                edges.len(),
                2 * settings.slices_per_link,
                "{case}: every slice side finds its edge"
            );
            for e in &edges {
                let d = truth
                    .edges_px
                    .iter()
                    .map(|[a, b]| distance_to_line(&e.point_px, a, b))
                    .fold(f64::INFINITY, f64::min);
                errors.edge_sum += d;
                errors.edges += 1;
                errors.edge_worst = errors.edge_worst.max(d);
            }
            let line = measured.lines[0].expect("line measured");
            let line_error = line
                .distance(&truth.start_px)
                .abs()
                .max(line.distance(&truth.end_px).abs());
            errors.line_sum += line_error;
            errors.lines += 1;
            errors.line_worst = errors.line_worst.max(line_error);
            assert!(line_error < 0.65, "{case}: axis off by {line_error:.3} px");
        }
    }
    let edge_mean = errors.edge_sum / errors.edges as f64;
    let line_mean = errors.line_sum / errors.lines as f64;
    eprintln!(
        "edges: mean {edge_mean:.3} px, worst {:.3} px over {} edges; axis lines: mean {line_mean:.3} px, worst {:.3} px",
        errors.edge_worst, errors.edges, errors.line_worst
    );
    assert!(edge_mean < 0.45, "mean edge error {edge_mean:.3} px");
    assert!(
        errors.edge_worst < 1.0,
        "worst edge error {:.3} px",
        errors.edge_worst
    );
    assert!(line_mean < 0.35, "mean axis-line error {line_mean:.3} px");
}
