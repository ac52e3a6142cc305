//! A digest of the bits of forward kinematics and every Jacobian form, per model, over seeded
//! random states: speed work on FK must leave it unchanged (compare the output of two builds).
//! Usage: fk_digest [STATES] (default 2000); models: robots/ and the ROS fixtures that load
//! (without meshes).
use kinematics::{
    FrameJacobian, LinkId, LinkJacobians, LoadOptions, MeshPolicy, Model, Poses, SpatialJacobian,
    Wrt, load_model_with,
};

/// FNV-1a over the bits of every value fed to it.
struct Digest(u64);

impl Digest {
    fn feed(&mut self, values: impl IntoIterator<Item = f64>) {
        for v in values {
            for byte in v.to_bits().to_le_bytes() {
                self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
}

fn digest(m: &Model, states: usize) -> u64 {
    let mut rng = seeded::Stream::new(3, "fk_digest");
    let mut d = Digest(0xcbf2_9ce4_8422_2325);
    let mut poses = Poses::for_model(m);
    for _ in 0..states {
        let q = m.layout().sample(&mut rng);
        m.forward_into(&q, &mut poses)
            .unwrap_or_else(|e| panic!("{e}"));
        for p in poses.all() {
            d.feed(p.rotation.matrix().iter().copied());
            d.feed(p.translation.vector.iter().copied());
        }
        for k in 0..m.joints().len() {
            let f = poses.joint_frame(kinematics::JointId(k));
            d.feed(f.axis.iter().chain(f.origin.iter()).copied());
        }
        for wrt in [Wrt::Raw, Wrt::Tangent] {
            let mut spatial = SpatialJacobian::new(m, wrt);
            let mut fused = poses.clone();
            m.forward_spatial_into(&q, &mut fused, &mut spatial)
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(fused, poses, "fused FK differs from FK");
            d.feed(spatial.twists().iter().copied());
            let mut all = LinkJacobians::new(m, wrt);
            m.update_link_jacobians(&poses, &mut all);
            let mut one = FrameJacobian::zeros(m.layout().columns(wrt));
            for (l, j) in all.all().iter().enumerate() {
                d.feed(j.iter().copied());
                m.frame_jacobian_into(&poses, LinkId(l), wrt, &mut one);
                d.feed(one.iter().copied());
            }
        }
    }
    d.0
}

fn main() {
    let states = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["../../robots", "tests/fixtures/ros"] {
        let entries = std::fs::read_dir(root.join(dir)).unwrap_or_else(|e| panic!("{dir}: {e}"));
        files.extend(entries.flatten().map(|e| e.path()).filter(|p| {
            let name = p.to_string_lossy();
            name.ends_with(".urdf") || name.ends_with(".toml")
        }));
    }
    files.sort();
    let options = LoadOptions {
        meshes: MeshPolicy::Skip,
        ..LoadOptions::default()
    };
    for path in files {
        let name = path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into());
        match load_model_with(&path, &options) {
            Ok(loaded) => println!("{:016x} {name}", digest(&loaded.model, states)),
            Err(e) => println!("not loaded {name}: {e}"),
        }
    }
}
