//! The BOP objects of a dataset and what the BOP toolkit's evaluation and visualisation
//! scripts read about them beyond `scene_gt.json`: full (unoccluded) masks, `scene_gt_info.json`
//! entries, `models/obj_NNNNNN.ply` with `models_info.json`, `camera.json`,
//! `dataset_params.json` and `test_targets_bop19.json`. [`crate::bop`] writes them.
//!
//! The objects, in `scene_gt` order: the whole body (obj_id 1, the root link's pose), each
//! scenario object k (obj_id 1000 + k), and with [`DatasetOptions::bop_links`] each link that
//! has visual shapes (obj_id 100 + link index, the link's pose), so 6-D pose methods can be
//! scored per rigid link.
//!
//! Definitions follow the toolkit's `scripts/calc_gt_info.py`: an object's full mask is the
//! object rendered alone; `px_count_all` and `bbox_obj` count it on a canvas twice the image's
//! size (the part outside the image included); `px_count_valid` is the in-image part with a
//! depth reading; `px_count_visib` is the visible mask (from the renderer's labels, exact,
//! where the toolkit estimates it from depth with a tolerance); `visib_fract` =
//! visib / all; boxes are `[x, y, w, h]` from the extreme pixels (`w = x_max - x_min`, as the
//! toolkit's `calc_2d_bbox`), `[-1, -1, -1, -1]` when nothing is visible.
//!
//! This room writes files only; it knows no tracker, detector or score.

use crate::rendering::SceneAssets;
use crate::scenario::Scenario;
use crate::truth::FrameTruth;
use kinematics::{Camera, Intrinsics, Pose, ShapeKind};
use nalgebra::{Matrix3, Point3, Vector3};
use render::Renderer;
use render::Tessellation;
use render::scene::{Instance, link_label, link_of_label, object_label};
use serde_json::{Value, json};
use vision::{Image, Mask};

/// BOP object id of link i in `--bop-links` datasets: `LINK_OBJ_ID_BASE + i`.
pub const LINK_OBJ_ID_BASE: u32 = 100;

/// How [`crate::bop::write_dataset_with`] writes a dataset.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DatasetOptions {
    /// Every link with visual shapes is a BOP object of its own (pose, model, masks, info),
    /// after the whole-body and scenario-object entries.
    pub bop_links: bool,
    /// Tessellation of the models and of the full-mask renders; use the one the sequence was
    /// rendered with so full and visible masks agree.
    pub tessellation: Tessellation,
}

/// What a `scene_gt` entry stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BopKind {
    /// The whole articulated body, posed by its root link.
    Body,
    /// Scenario object k.
    Object(usize),
    /// Link i of the body.
    Link(usize),
}

/// One BOP object of a dataset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BopEntry {
    /// What it is.
    pub kind: BopKind,
    /// Its BOP object id.
    pub obj_id: u32,
}

impl BopEntry {
    /// Whether a segmentation label belongs to this object.
    pub fn owns(&self, label: u16) -> bool {
        match self.kind {
            BopKind::Body => link_of_label(label).is_some(),
            BopKind::Object(k) => label == object_label(k),
            BopKind::Link(i) => label == link_label(i),
        }
    }

    /// The object's model frame at one frame (`None` when the truth lacks it).
    pub fn world_from_model(&self, truth: &FrameTruth) -> Option<Pose> {
        match self.kind {
            BopKind::Body => truth.world_from_link.first().copied(),
            BopKind::Object(k) => truth.world_from_object.get(k).copied(),
            BopKind::Link(i) => truth.world_from_link.get(i).copied(),
        }
    }
}

/// The BOP objects of `scenario` in `scene_gt` order.
pub fn bop_entries(scenario: &Scenario, bop_links: bool) -> Vec<BopEntry> {
    let mut out = vec![BopEntry {
        kind: BopKind::Body,
        obj_id: crate::bop::BODY_OBJ_ID,
    }];
    out.extend((0..scenario.objects().len()).map(|k| BopEntry {
        kind: BopKind::Object(k),
        obj_id: crate::bop::OBJECT_OBJ_ID_BASE + k as u32,
    }));
    if bop_links {
        let links = scenario.model().links();
        out.extend(
            links
                .iter()
                .enumerate()
                .filter(|(_, l)| !l.visuals.is_empty())
                .map(|(i, _)| BopEntry {
                    kind: BopKind::Link(i),
                    obj_id: LINK_OBJ_ID_BASE + i as u32,
                }),
        );
    }
    out
}

/// One `scene_gt_info.json` entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GtInfo {
    /// Box of the full silhouette, `[x, y, w, h]` (px), the part outside the image included.
    pub bbox_obj: [i64; 4],
    /// Box of the visible part.
    pub bbox_visib: [i64; 4],
    /// Pixels of the full silhouette (outside the image included).
    pub px_count_all: u64,
    /// In-image pixels of the full silhouette with a depth reading.
    pub px_count_valid: u64,
    /// Visible pixels.
    pub px_count_visib: u64,
}

impl GtInfo {
    /// Visible fraction of the silhouette (0 when it has no pixel).
    pub fn visib_fract(&self) -> f64 {
        if self.px_count_all == 0 {
            0.0
        } else {
            self.px_count_visib as f64 / self.px_count_all as f64
        }
    }

    /// The entry as the toolkit writes it.
    pub fn to_json(&self) -> Value {
        json!({
            "bbox_obj": self.bbox_obj,
            "bbox_visib": self.bbox_visib,
            "px_count_all": self.px_count_all,
            "px_count_valid": self.px_count_valid,
            "px_count_visib": self.px_count_visib,
            "visib_fract": self.visib_fract(),
        })
    }
}

/// Masks and info of one object in one image.
#[derive(Clone, Debug)]
pub struct ObjectMasks {
    /// The object rendered alone (in-image part).
    pub full: Mask,
    /// Its visible pixels in the scene.
    pub visible: Mask,
    /// Its `scene_gt_info.json` entry.
    pub info: GtInfo,
}

/// `[x, y, w, h]` of the set pixels of a `width`-wide row-major mask, shifted by `offset`, or
/// `[-1; 4]` when none is set.
fn bbox(pixels: impl Iterator<Item = (usize, usize)>, offset: (i64, i64)) -> [i64; 4] {
    let mut b: Option<[i64; 4]> = None;
    for (x, y) in pixels {
        let (x, y) = (x as i64 - offset.0, y as i64 - offset.1);
        b = Some(match b {
            None => [x, y, x, y],
            Some([x0, y0, x1, y1]) => [x0.min(x), y0.min(y), x1.max(x), y1.max(y)],
        });
    }
    b.map_or([-1; 4], |[x0, y0, x1, y1]| [x0, y0, x1 - x0, y1 - y0])
}

fn set_pixels(mask: &Mask) -> impl Iterator<Item = (usize, usize)> + '_ {
    let w = mask.width().max(1);
    mask.as_slice()
        .iter()
        .enumerate()
        .filter(|(_, v)| **v)
        .map(move |(i, _)| (i % w, i / w))
}

/// The camera with a canvas twice the image's size, the image in its middle.
fn large_camera(camera: &Camera) -> (Camera, (usize, usize)) {
    let k = camera.intrinsics();
    let (ox, oy) = (k.width / 2, k.height / 2);
    let intrinsics = Intrinsics {
        cx: k.cx + f64::from(ox),
        cy: k.cy + f64::from(oy),
        width: k.width * 2,
        height: k.height * 2,
        ..*k
    };
    let large = Camera::new(
        camera.name(),
        intrinsics,
        camera.projection(),
        *camera.world_from_camera(),
    )
    .unwrap_or_else(|_| camera.clone());
    let offset = if large.intrinsics().width == k.width {
        (0, 0)
    } else {
        (ox as usize, oy as usize)
    };
    (large, offset)
}

/// Renders every entry alone and measures it against the scene's labels and the depth on
/// disk (millimetres, 0 = no reading).
pub fn object_masks(
    assets: &SceneAssets,
    entries: &[BopEntry],
    camera: &Camera,
    truth: &FrameTruth,
    labels: &vision::LabelImage,
    depth_mm: &Image<u16>,
    renderer: &mut Renderer,
) -> Vec<ObjectMasks> {
    let instances = assets.geometry(truth).instances;
    let (large, (ox, oy)) = large_camera(camera);
    let (w, h) = (labels.width(), labels.height());
    entries
        .iter()
        .map(|entry| {
            let alone: Vec<Instance> = instances
                .iter()
                .filter(|i| entry.owns(i.label))
                .cloned()
                .collect();
            let (_, big) = renderer.render_depth_labels(&large, &alone);
            let big_w = big.width();
            let big = big.as_slice();
            let full_large = |x: usize, y: usize| big.get((y + oy) * big_w + x + ox) != Some(&0);
            let mut full = Image::new(w, h, false);
            let mut valid = 0u64;
            for y in 0..h {
                for x in 0..w {
                    if full_large(x, y) {
                        full.as_mut_slice()[y * w + x] = true;
                        valid +=
                            u64::from(depth_mm.as_slice().get(y * w + x).is_some_and(|&d| d > 0));
                    }
                }
            }
            let visible = labels.map(|&l| entry.owns(l));
            let px_count_all = big.iter().filter(|&&l| l != 0).count() as u64;
            let px_count_visib = visible.as_slice().iter().filter(|&&v| v).count() as u64;
            let large_pixels = big
                .iter()
                .enumerate()
                .filter(|(_, l)| **l != 0)
                .map(|(i, _)| (i % big_w.max(1), i / big_w.max(1)));
            let info = GtInfo {
                bbox_obj: if px_count_visib > 0 {
                    bbox(large_pixels, (ox as i64, oy as i64))
                } else {
                    [-1; 4]
                },
                bbox_visib: bbox(set_pixels(&visible), (0, 0)),
                px_count_all,
                px_count_valid: valid,
                px_count_visib,
            };
            ObjectMasks {
                full,
                visible,
                info,
            }
        })
        .collect()
}

/// A triangle mesh in an object's model frame, millimetres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelMesh {
    /// Vertices (mm).
    pub points: Vec<Point3<f64>>,
    /// Triangles (indices into `points`).
    pub triangles: Vec<[u32; 3]>,
}

/// The model of `entry`: its instances at frame `truth`, expressed in its model frame (the
/// body's is its shape at that frame, in the root link's frame).
pub fn model_mesh(assets: &SceneAssets, entry: &BopEntry, truth: &FrameTruth) -> ModelMesh {
    let mut mesh = ModelMesh::default();
    let Some(world_from_model) = entry.world_from_model(truth) else {
        return mesh;
    };
    let model_from_world = world_from_model.inverse();
    for instance in assets
        .geometry(truth)
        .instances
        .iter()
        .filter(|i| entry.owns(i.label))
    {
        let model_from_mesh = model_from_world * instance.world_from_mesh;
        let base = mesh.points.len() as u32;
        mesh.points.extend(instance.mesh.positions.iter().map(|p| {
            let v = Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            Point3::from((model_from_mesh * v).coords * 1e3)
        }));
        mesh.triangles.extend(
            instance
                .mesh
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    mesh
}

/// An ASCII PLY file of `mesh` (what the toolkit's `inout.load_ply` reads).
pub fn ply_text(mesh: &ModelMesh) -> String {
    let mut out = format!(
        "ply\nformat ascii 1.0\ncomment artrack model, millimetres\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.points.len(),
        mesh.triangles.len()
    );
    for p in &mesh.points {
        out.push_str(&format!("{:.4} {:.4} {:.4}\n", p.x, p.y, p.z));
    }
    for t in &mesh.triangles {
        out.push_str(&format!("3 {} {} {}\n", t[0], t[1], t[2]));
    }
    out
}

/// The largest distance between two points (mm), as the toolkit's `calc_pts_diameter`.
pub fn diameter(points: &[Point3<f64>]) -> f64 {
    let mut best = 0.0f64;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            best = best.max((a - b).norm_squared());
        }
    }
    best.sqrt()
}

/// Symmetries of one shape in its own frame: discrete ones as 3x3 rotations (translation 0),
/// continuous ones as axes through the origin.
fn shape_symmetries(kind: &ShapeKind) -> (Vec<Matrix3<f64>>, Vec<Vector3<f64>>) {
    let flip_x = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    match kind {
        ShapeKind::Box { half_extents } => (box_symmetries(half_extents), Vec::new()),
        ShapeKind::Cylinder { .. } | ShapeKind::Capsule { .. } => {
            (vec![flip_x], vec![Vector3::z()])
        }
        ShapeKind::Hemisphere { .. } | ShapeKind::CappedCylinder { .. } => {
            (Vec::new(), vec![Vector3::z()])
        }
        ShapeKind::Sphere { .. } => (Vec::new(), vec![Vector3::z(), Vector3::x()]),
        ShapeKind::Mesh(_) => (Vec::new(), Vec::new()),
    }
}

/// The proper rotations (signed permutations, det +1, not the identity) that map a box with
/// these half extents onto itself.
fn box_symmetries(half: &Vector3<f64>) -> Vec<Matrix3<f64>> {
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut out = Vec::new();
    for perm in PERMS {
        for signs in 0..8u8 {
            let mut m = Matrix3::zeros();
            for (row, &col) in perm.iter().enumerate() {
                m[(row, col)] = if signs & (1 << row) == 0 { 1.0 } else { -1.0 };
            }
            let same = (0..3).all(|r| (half[r] - half[perm[r]]).abs() <= 1e-9 * half.norm());
            if same && m.determinant() > 0.0 && m != Matrix3::identity() {
                out.push(m);
            }
        }
    }
    out
}

/// `symmetries_discrete` / `symmetries_continuous` of an object whose one shape sits at
/// `model_from_shape` (mm for translations), as models_info.json writes them.
fn symmetries_json(kind: &ShapeKind, model_from_shape: &Pose) -> serde_json::Map<String, Value> {
    let (discrete, continuous) = shape_symmetries(kind);
    let r = *model_from_shape.rotation.matrix();
    let t = model_from_shape.translation.vector * 1e3;
    let mut out = serde_json::Map::new();
    if !discrete.is_empty() {
        let list: Vec<Value> = discrete
            .iter()
            .map(|s| {
                // the symmetry conjugated into the model frame: R S R^T, t - R S R^T t
                let rs = r * s * r.transpose();
                let ts = t - rs * t;
                let mut m = Vec::with_capacity(16);
                for row in 0..3 {
                    m.extend((0..3).map(|c| clean(rs[(row, c)])));
                    m.push(clean(ts[row]));
                }
                m.extend([0.0, 0.0, 0.0, 1.0]);
                json!(m)
            })
            .collect();
        out.insert("symmetries_discrete".into(), Value::Array(list));
    }
    if !continuous.is_empty() {
        let list: Vec<Value> = continuous
            .iter()
            .map(|a| {
                let axis = r * a;
                json!({"axis": [clean(axis.x), clean(axis.y), clean(axis.z)], "offset": [clean(t.x), clean(t.y), clean(t.z)]})
            })
            .collect();
        out.insert("symmetries_continuous".into(), Value::Array(list));
    }
    out
}

/// Rounds away floating-point dust (1e-12) so that symmetries print as 0, 1, -1.
fn clean(v: f64) -> f64 {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

/// The one shape of an entry and its placement in the model frame, when it has exactly one.
fn single_shape<'s>(scenario: &'s Scenario, entry: &BopEntry) -> Option<(&'s ShapeKind, Pose)> {
    match entry.kind {
        BopKind::Body => None,
        BopKind::Object(k) => scenario
            .objects()
            .get(k)
            .map(|o| (&o.shape, Pose::identity())),
        BopKind::Link(i) => match scenario
            .model()
            .links()
            .get(i)
            .map(|l| l.visuals.as_slice())
        {
            Some([one]) => Some((&one.kind, one.link_from_shape)),
            _ => None,
        },
    }
}

/// The models_info.json entry of one model.
pub fn model_info(scenario: &Scenario, entry: &BopEntry, mesh: &ModelMesh) -> Value {
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for p in &mesh.points {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    if mesh.points.is_empty() {
        (lo, hi) = (Vector3::zeros(), Vector3::zeros());
    }
    let size = hi - lo;
    let mut info = serde_json::Map::new();
    for (key, v) in [
        ("diameter", diameter(&mesh.points)),
        ("min_x", lo.x),
        ("min_y", lo.y),
        ("min_z", lo.z),
        ("size_x", size.x),
        ("size_y", size.y),
        ("size_z", size.z),
    ] {
        info.insert(key.into(), json!(v));
    }
    if let Some((kind, model_from_shape)) = single_shape(scenario, entry) {
        info.extend(symmetries_json(kind, &model_from_shape));
    }
    Value::Object(info)
}

/// `camera.json` of the dataset (camera 0, as the toolkit's `load_cam_params` reads it).
pub fn camera_params_json(camera: &Camera) -> Value {
    let k = camera.intrinsics();
    json!({"cx": k.cx, "cy": k.cy, "fx": k.fx, "fy": k.fy, "width": k.width, "height": k.height, "depth_scale": 1.0})
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_boxes_with_two_equal_sides_and_cubes_have_3_7_and_23_symmetries() {
        let count = |x, y, z| box_symmetries(&Vector3::new(x, y, z)).len();
        assert_eq!(count(1.0, 2.0, 3.0), 3);
        assert_eq!(count(1.0, 1.0, 3.0), 7);
        assert_eq!(count(1.0, 1.0, 1.0), 23);
        for s in box_symmetries(&Vector3::new(1.0, 1.0, 1.0)) {
            assert!((s.determinant() - 1.0).abs() < 1e-12);
            assert!((s * s.transpose() - Matrix3::identity()).norm() < 1e-12);
        }
    }

    #[test]
    fn a_bbox_spans_the_extreme_pixels_as_the_toolkit_computes_it() {
        let px = [(3usize, 4usize), (7, 5), (5, 9)];
        assert_eq!(bbox(px.into_iter(), (0, 0)), [3, 4, 4, 5]);
        assert_eq!(bbox(px.into_iter(), (2, 2)), [1, 2, 4, 5]);
        assert_eq!(bbox(std::iter::empty(), (0, 0)), [-1; 4]);
    }

    #[test]
    fn the_diameter_is_the_largest_pairwise_distance() {
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(3.0, 0.0, 0.0),
            Point3::new(0.0, 4.0, 0.0),
        ];
        assert!((diameter(&pts) - 5.0).abs() < 1e-12);
        assert_eq!(diameter(&[]), 0.0);
    }

    #[test]
    fn a_shifted_cylinder_turns_about_its_own_axis() {
        let kind = ShapeKind::Cylinder {
            radius: 0.01,
            length: 0.05,
        };
        let at = Pose::translation(0.0, 0.0, 0.02);
        let s = symmetries_json(&kind, &at);
        assert_eq!(
            s["symmetries_continuous"][0]["offset"],
            json!([0.0, 0.0, 20.0])
        );
        // the flip about x through (0, 0, 20 mm) maps z = 20 + d to 20 - d: t_z = 40 mm
        let m = &s["symmetries_discrete"][0];
        assert_eq!(m[11], json!(40.0));
    }
}
