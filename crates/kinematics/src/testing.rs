//! Proptest strategies for random models and states, shared by every crate's tests
//! (enable the `testing` feature). Generators live here once and are reused.

use crate::model::{
    JointLimits, JointSpec, JointType, KeypointSpec, LinkSpec, MimicSpec, Model, ModelBuilder,
};
use crate::pose::pose_from_xyz_rpy;
use crate::shape::{Shape, ShapeKind};
use crate::state::{BaseKind, StateLayout};
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// The repository's robots/ folder.
pub fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// Every shipped model (`robots/*.urdf`, `robots/*.dh.toml`), sorted by file name.
pub fn shipped_models() -> Vec<Arc<Model>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(robots_dir())
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    paths.retain(|p| {
        let n = p.to_string_lossy();
        n.ends_with(".urdf") || n.ends_with(".dh.toml")
    });
    paths.sort();
    paths
        .iter()
        .map(|p| {
            Arc::new(
                crate::load_model(p)
                    .unwrap_or_else(|e| panic!("shipped model {}: {e}", p.display())),
            )
        })
        .collect()
}

/// One shipped model by file name (`"hand27.dh.toml"`).
pub fn shipped_model(file: &str) -> Arc<Model> {
    let p = robots_dir().join(file);
    Arc::new(crate::load_model(&p).unwrap_or_else(|e| panic!("shipped model {}: {e}", p.display())))
}

/// A random state within `layout`'s limits (see [`StateLayout::sample`] for unbounded values).
pub fn arb_state(layout: &StateLayout) -> impl Strategy<Value = Vec<f64>> + use<> {
    let layout = layout.clone();
    any::<u64>()
        .prop_map(move |seed| layout.sample(&mut seeded::Stream::new(seed, "testing/state")))
}

fn arb_axis() -> impl Strategy<Value = Vector3<f64>> {
    prop_oneof![
        Just(Vector3::x()),
        Just(Vector3::y()),
        Just(-Vector3::z()),
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
            .prop_filter("non-zero axis", |(x, y, z)| x * x + y * y + z * z > 0.05)
            .prop_map(|(x, y, z)| Vector3::new(x, y, z)),
    ]
}

fn arb_pose() -> impl Strategy<Value = crate::Pose> {
    (
        prop::array::uniform3(-0.2..0.2f64),
        prop::array::uniform3(-3.0..3.0f64),
    )
        .prop_map(|(xyz, rpy)| pose_from_xyz_rpy(xyz, rpy))
}

fn arb_joint_type() -> impl Strategy<Value = JointType> {
    prop_oneof![
        4 => Just(JointType::Revolute),
        1 => Just(JointType::Continuous),
        1 => Just(JointType::Prismatic),
        1 => Just(JointType::Fixed),
    ]
}

/// A random kinematic tree: 1 to `max_joints` joints of every type (some mimic, some with DH
/// tails), random origins and axes, any base kind, a sphere and a keypoint on every link.
pub fn arb_model(max_joints: usize) -> impl Strategy<Value = Arc<Model>> {
    let joints = prop::collection::vec(
        (
            any::<prop::sample::Index>(),
            arb_joint_type(),
            arb_pose(),
            arb_pose(),
            arb_axis(),
            any::<bool>(),
            -2.0..2.0f64,
            any::<bool>(),
        ),
        1..=max_joints,
    );
    let base = prop_oneof![
        Just(BaseKind::Fixed),
        Just(BaseKind::Planar),
        Just(BaseKind::Floating)
    ];
    (joints, base, arb_pose()).prop_map(|(joints, base, world_from_base)| {
        let mut b = ModelBuilder::new("random", "");
        b.base = base;
        b.world_from_base = world_from_base;
        let material = b.material("default", None);
        let shape = |r: f64| Shape {
            kind: ShapeKind::Sphere { radius: r },
            link_from_shape: pose_from_xyz_rpy([0.01, 0.0, 0.02], [0.0; 3]),
            material,
        };
        b.links.push(LinkSpec {
            name: "l0".into(),
            visuals: vec![shape(0.02)],
            ..Default::default()
        });
        let mut driven: Vec<(String, JointType)> = Vec::new();
        for (k, (parent, joint_type, pre, tail, axis, with_tail, multiplier, mimic)) in
            joints.into_iter().enumerate()
        {
            let name = format!("l{}", k + 1);
            let parent = format!("l{}", parent.index(k + 1));
            let mimic = (mimic && joint_type != JointType::Fixed)
                .then(|| {
                    driven
                        .iter()
                        .rev()
                        .find(|(_, t)| t.is_rotational() == joint_type.is_rotational())
                })
                .flatten()
                .map(|(j, _)| MimicSpec {
                    joint: j.clone(),
                    multiplier,
                    offset: 0.1,
                });
            let limits = matches!(joint_type, JointType::Revolute | JointType::Prismatic)
                .then_some(JointLimits {
                    lower: -1.5,
                    upper: 1.2,
                });
            let jname = format!("j{}", k + 1);
            if joint_type != JointType::Fixed && mimic.is_none() {
                driven.push((jname.clone(), joint_type));
            }
            b.joints.push(JointSpec {
                name: jname,
                joint_type,
                parent,
                child: name.clone(),
                parent_from_joint: pre,
                joint_from_child: if with_tail {
                    tail
                } else {
                    crate::Pose::identity()
                },
                axis,
                limits,
                mimic,
                line: None,
            });
            b.keypoints.push(KeypointSpec {
                name: format!("k{}", k + 1),
                link: name.clone(),
                point_in_link: Point3::new(0.03, -0.02, 0.05),
                line: None,
            });
            b.links.push(LinkSpec {
                name,
                visuals: vec![shape(0.01)],
                ..Default::default()
            });
        }
        Arc::new(
            b.build()
                .unwrap_or_else(|e| panic!("random model must build: {e}")),
        )
    })
}

/// A random model and a random in-limit state of it.
pub fn arb_model_and_state(max_joints: usize) -> impl Strategy<Value = (Arc<Model>, Vec<f64>)> {
    arb_model(max_joints).prop_flat_map(|m| {
        let layout = m.layout().clone();
        (Just(m), arb_state(&layout))
    })
}
