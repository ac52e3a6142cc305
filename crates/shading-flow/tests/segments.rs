//! The model's samples against a plain re-derivation from a render of the same pose: every
//! contour pixel and interior grid point tested one by one, as the module docs define them.

use crate::support::{camera, hand, start};
use kinematics::{Camera, LinkId, Model, Poses};
use render::{BodyMeshes, LINK_LABEL_BASE, OBJECT_LABEL_BASE, Renderer, Tessellation};
use shading_flow::segments::{ModelView, OCCLUSION_STEP_M, Sampling, SegmentRenderer};
use vision::{DepthImage, LabelImage};

const SAMPLING: Sampling = Sampling {
    contour_stride: 3,
    interior_stride: 2,
    band_px: 4,
    max_interior_per_link: 20,
};

fn pose() -> (std::sync::Arc<Model>, Poses) {
    let model = hand();
    let mut q = start(&model);
    // fingers crossing in front of each other, so the contour has link-against-link parts
    for (name, deg) in [("index_j2", 60.0), ("middle_j3", 45.0), ("thumb_j1", 30.0)] {
        if let Some(i) = model.layout().index_of(name) {
            q[i] = f64::to_radians(deg);
        }
    }
    let poses = model.forward(&q).unwrap_or_else(|e| panic!("{e}"));
    (model, poses)
}

fn render(model: &Model, poses: &Poses, camera: &Camera) -> (DepthImage, LabelImage) {
    let mut instances = Vec::new();
    BodyMeshes::new(model, &Tessellation::default()).instances(model, poses, &mut instances);
    let mut renderer = Renderer::new(1, 1);
    let (d, l) = renderer.render_depth_labels(camera, &instances);
    (d.clone(), l.clone())
}

fn link_at(labels: &LabelImage, x: i64, y: i64) -> Option<u16> {
    labels
        .get(x, y)
        .copied()
        .filter(|l| (LINK_LABEL_BASE..OBJECT_LABEL_BASE).contains(l))
}

/// The pixel where a sample's link-frame point projects.
fn pixel_of(poses: &Poses, camera: &Camera, link: usize, p: &nalgebra::Point3<f64>) -> [i64; 2] {
    let px = camera
        .project(&(poses.world_from_link(LinkId(link)) * p))
        .unwrap_or_else(|| panic!("behind the camera"));
    [px.x.round() as i64, px.y.round() as i64]
}

/// Contour pixels, per link in raster order, then every `stride`-th.
fn expected_contour(depth: &DepthImage, labels: &LabelImage, stride: usize) -> Vec<[i64; 2]> {
    let (w, h) = labels.size();
    let mut count = std::collections::BTreeMap::<u16, usize>::new();
    let mut out = Vec::new();
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let Some(label) = link_at(labels, x, y) else {
                continue;
            };
            let here = depth.get(x, y).copied().unwrap_or(f32::NAN);
            let contour = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                match link_at(labels, x + dx, y + dy) {
                    None => true,
                    Some(other) if other == label => false,
                    Some(_) => depth
                        .get(x + dx, y + dy)
                        .is_some_and(|&there| there > here + OCCLUSION_STEP_M),
                }
            });
            if contour {
                let n = count.entry(label).or_default();
                *n += 1;
                if n.is_multiple_of(stride) {
                    out.push([x, y]);
                }
            }
        }
    }
    out
}

/// Interior grid points per link, thinned evenly to `max`, links in order.
fn expected_interior(labels: &LabelImage, s: &Sampling) -> Vec<[i64; 2]> {
    let (w, h) = labels.size();
    let mut per_link = std::collections::BTreeMap::<u16, Vec<[i64; 2]>>::new();
    let (step, band) = (s.interior_stride as i64, s.band_px as i64);
    for y in (0..h as i64).filter(|y| y % step == 0) {
        for x in (0..w as i64).filter(|x| x % step == 0) {
            let Some(label) = link_at(labels, x, y) else {
                continue;
            };
            let inside = (1..=band).all(|r| {
                [(r, 0), (-r, 0), (0, r), (0, -r)]
                    .iter()
                    .all(|(dx, dy)| link_at(labels, x + dx, y + dy) == Some(label))
            });
            if inside {
                per_link.entry(label).or_default().push([x, y]);
            }
        }
    }
    per_link
        .into_values()
        .flat_map(|p| {
            let n = p.len();
            if n <= s.max_interior_per_link {
                p
            } else {
                (0..s.max_interior_per_link)
                    .map(|i| p[i * n / s.max_interior_per_link])
                    .collect()
            }
        })
        .collect()
}

fn view(model: &Model, poses: &Poses, sampling: &Sampling) -> ModelView {
    SegmentRenderer::new(model).view(model, poses, &camera(), sampling)
}

#[test]
fn samples_are_the_contour_and_interior_pixels_of_the_render() {
    let (model, poses) = pose();
    let camera = camera();
    let (depth, labels) = render(&model, &poses, &camera);
    let v = view(&model, &poses, &SAMPLING);
    let contour: Vec<[i64; 2]> = v
        .contour
        .iter()
        .map(|s| pixel_of(&poses, &camera, s.link, &s.point_in_link))
        .collect();
    let expected = expected_contour(&depth, &labels, SAMPLING.contour_stride);
    assert!(expected.len() > 100, "{} contour samples", expected.len());
    assert!(
        v.contour.iter().any(|s| s.against_link),
        "the pose has no link-against-link contour"
    );
    // the tracker's order is raster order over all links
    let mut sorted = expected.clone();
    sorted.sort_by_key(|p| (p[1], p[0]));
    assert_eq!(contour, sorted);
    let interior: Vec<[i64; 2]> = v
        .interior
        .iter()
        .map(|s| {
            assert_eq!(
                pixel_of(&poses, &camera, s.link, &s.point_in_link),
                [s.pixel[0] as i64, s.pixel[1] as i64]
            );
            [s.pixel[0] as i64, s.pixel[1] as i64]
        })
        .collect();
    assert_eq!(interior, expected_interior(&labels, &SAMPLING));
    let (w, h) = labels.size();
    let body: Vec<[usize; 2]> = (0..h)
        .flat_map(|y| (0..w).map(move |x| [x, y]))
        .filter(|&[x, y]| link_at(&labels, x as i64, y as i64).is_some())
        .collect();
    let bounds = [
        body.iter().map(|p| p[0]).min(),
        body.iter().map(|p| p[1]).min(),
        body.iter().map(|p| p[0]).max(),
        body.iter().map(|p| p[1]).max(),
    ];
    assert_eq!(v.bounds.map(|b| b.map(Some)), Some(bounds));
}

#[test]
fn a_contour_only_view_has_the_same_contour_and_no_interior() {
    let (model, poses) = pose();
    let full = view(&model, &poses, &SAMPLING);
    let contour_only = view(
        &model,
        &poses,
        &Sampling {
            max_interior_per_link: 0,
            ..SAMPLING
        },
    );
    assert!(!full.interior.is_empty());
    assert!(contour_only.interior.is_empty());
    assert_eq!(contour_only.contour, full.contour);
    assert_eq!(contour_only.bounds, full.bounds);
}

/// The model's shadow map (`SegmentRenderer::cast_shadows`): for every visual shape whose
/// own origin lies at least 2 mm inside it, the point 12 cm beyond that origin along the
/// light's travel (past the far side of the largest shape, the 9.5 cm palm) is in the shape's
/// shadow, and the point 30 cm before it (towards the
/// light, clear of the hand) is lit.
#[test]
fn each_shape_shadows_the_points_behind_it_and_not_before_it() {
    let (model, poses) = pose();
    let mut segments = SegmentRenderer::new(&model);
    let mut checked = 0;
    for travel in [
        nalgebra::Vector3::new(0.77, 0.64, -0.5),
        nalgebra::Vector3::new(0.0, 1.0, -0.5),
        nalgebra::Vector3::new(-0.3, 0.2, 1.0),
    ] {
        assert!(segments.cast_shadows(&model, &poses, &travel));
        let d = travel.normalize();
        for (link, l) in model.links().iter().enumerate() {
            for shape in &l.visuals {
                let centre = nalgebra::Point3::origin();
                if shape.kind.signed_distance(&centre) > -0.002 {
                    continue;
                }
                let inside = poses.world_from_link(LinkId(link)) * shape.link_from_shape * centre;
                let behind = segments.light_visibility(&(inside + d * 0.12));
                let before = segments.light_visibility(&(inside - d * 0.3));
                assert_eq!(behind, 0.0, "link {link}, travel {travel:?}");
                assert_eq!(before, 1.0, "link {link}, travel {travel:?}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 3 * 16, "only {checked} shapes checked");
}
