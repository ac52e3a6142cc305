//! The shading constraint's two limiting cases (seed 001, sec. 4), on rendered images of the
//! hand: brightness constancy under ambient light and pure translation, and the static
//! shading constraint without motion.

use crate::support::{camera, hand, rig, start};
use kinematics::{LinkId, Poses};
use nalgebra::{UnitQuaternion, Vector3};
use shading_flow::images::{FrameImages, INTENSITY_SIGMA_PX};
use shading_flow::segments::{InteriorSample, Sampling, SegmentRenderer};
use shading_flow::shading::Lambertian;
use vision::filter::GaussianBlur;

const ALPHA: f64 = 0.3;

fn sampling() -> Sampling {
    Sampling {
        contour_stride: 3,
        interior_stride: 2,
        band_px: 4,
        max_interior_per_link: 400,
    }
}

fn images(directional: bool, q: &[f64]) -> FrameImages {
    let mut rig = rig(directional);
    let obs = rig.observe(0, 0.0, q).unwrap_or_else(|e| panic!("{e}"));
    FrameImages::of_view(&obs.views[0], &GaussianBlur::new(INTENSITY_SIGMA_PX), 3)
        .unwrap_or_else(|e| panic!("{e}"))
}

fn samples(poses: &Poses) -> Vec<InteriorSample> {
    let model = hand();
    SegmentRenderer::new(&model)
        .view(&model, poses, &camera(), &sampling())
        .interior
}

fn normal(poses: &Poses, s: &InteriorSample) -> Vector3<f64> {
    poses.world_from_link(LinkId(s.link)).rotation * s.normal_in_link
}

fn pixel(poses: &Poses, s: &InteriorSample) -> [f64; 2] {
    let p = camera()
        .project(&(poses.world_from_link(LinkId(s.link)) * s.point_in_link))
        .unwrap_or_else(|| panic!("behind the camera"));
    [p.x, p.y]
}

fn fit(img: &FrameImages, poses: &Poses, s: &[InteriorSample]) -> Lambertian {
    let pairs: Vec<_> = s
        .iter()
        .filter_map(|s| img.sample(s.pixel).map(|i| (normal(poses, s), i)))
        .collect();
    Lambertian::fit(&pairs).unwrap_or_else(|| panic!("no fit from {} samples", pairs.len()))
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    s / n.max(1) as f64
}

#[test]
fn ambient_light_and_pure_translation_give_brightness_constancy() {
    let model = hand();
    let q0 = start(&model);
    let mut q1 = q0.clone();
    q1[0] += 0.004; // 4 mm sideways, about 3 px
    q1[2] += 0.002;
    let (i0, i1) = (images(false, &q0), images(false, &q1));
    let (p0, p1) = (
        model.forward(&q0).unwrap_or_else(|e| panic!("{e}")),
        model.forward(&q1).unwrap_or_else(|e| panic!("{e}")),
    );
    let s = samples(&p0);
    assert!(s.len() > 200, "{} samples", s.len());
    let light = fit(&i0, &p0, &s);
    // ambient only: no directional term, so L_q q' = 0 and the rotation step vanishes
    assert!(light.light.norm() < 0.05 * light.ambient, "{light:?}");
    let generalized = |poses: &Poses| {
        mean(s.iter().filter_map(|s| {
            let c0 = i0.sample(s.pixel)? - light.intensity(&normal(&p0, s));
            let now = i1.sample(pixel(poses, s))?;
            Some(light.residual(now, &normal(poses, s), c0, ALPHA).abs())
        }))
    };
    let classical = |poses: &Poses| {
        mean(
            s.iter()
                .filter_map(|s| Some((i1.sample(pixel(poses, s))? - i0.sample(s.pixel)?).abs())),
        )
    };
    let (g_true, c_true) = (generalized(&p1), classical(&p1));
    let g_wrong = generalized(&p0);
    assert!(
        (g_true - c_true).abs() < 0.1 * c_true.max(0.002),
        "generalized {g_true} vs brightness constancy {c_true}"
    );
    assert!(
        g_true < 0.5 * g_wrong,
        "true pose {g_true}, unmoved pose {g_wrong}"
    );
}

#[test]
fn without_motion_the_constraint_is_the_static_shading_constraint() {
    let model = hand();
    let q0 = start(&model);
    let img = images(true, &q0);
    let p0 = model.forward(&q0).unwrap_or_else(|e| panic!("{e}"));
    let s = samples(&p0);
    let light = fit(&img, &p0, &s);
    // the light is recovered: the scene's light travels along (0, 1, -0.5)
    let towards = -Vector3::new(0.0, 1.0, -0.5).normalize();
    let cos = light.light.normalize().dot(&towards);
    assert!(
        cos > 0.9,
        "fitted light {light:?}, cosine to the true direction {cos}"
    );
    // same image, same pose: r = alpha C, and C is small at the true pose
    let c: Vec<f64> = s
        .iter()
        .filter(|s| light.cosine(&normal(&p0, s)) > 0.1)
        .filter_map(|s| Some(img.sample(s.pixel)? - light.intensity(&normal(&p0, s))))
        .collect();
    let mut abs: Vec<f64> = c.iter().map(|v| v.abs()).collect();
    abs.sort_by(f64::total_cmp);
    assert!(
        abs[abs.len() / 2] < 0.02,
        "median |C| {}",
        abs[abs.len() / 2]
    );
    for (s, cv) in s.iter().zip(&c).take(20) {
        let i = img.sample(s.pixel).unwrap_or_default();
        let r = light.residual(i, &normal(&p0, s), *cv, ALPHA);
        assert!((r - ALPHA * (i - light.intensity(&normal(&p0, s)))).abs() < 1e-12);
    }
    // a palm turned away from the truth: the shading torques turn it back
    let axis = Vector3::new(1.0, 0.3, 0.0).normalize();
    let turn = UnitQuaternion::from_scaled_axis(axis * 4f64.to_radians());
    let palm_normals: Vec<(Vector3<f64>, f64)> = s
        .iter()
        .filter(|s| s.link == 0)
        .filter_map(|s| Some((turn * normal(&p0, s), img.sample(s.pixel)?)))
        .collect();
    assert!(palm_normals.len() > 50);
    let restoring: Vector3<f64> = palm_normals
        .iter()
        .filter(|(n, _)| light.cosine(n) > 0.1)
        .map(|(n, i)| {
            let r = light.residual(*i, n, 0.0, 1.0); // static: drive C to zero
            light.rotation_step(n, r)
        })
        .sum();
    assert!(
        restoring.dot(&axis) < 0.0,
        "shading torque {restoring:?} should turn back about {axis:?}"
    );
}
