//! The kinematics bench cases, shared by the criterion bench (`kinematics.rs`) and the
//! Pinocchio peer bench (`peers.rs`) so that both time exactly the same loop bodies.

use kinematics::{FrameJacobian, LinkJacobians, Model, Poses, SpatialJacobian, Wrt, load_model};
use std::hint::black_box;
use std::path::{Path, PathBuf};

/// A shipped model file.
pub fn robot_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots")
        .join(name)
}

/// A shipped model.
pub fn model(name: &str) -> Model {
    load_model(robot_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// How many states every case cycles through (a power of two: the next index is a mask, not
/// a division, like the Pinocchio side's `i % 64`).
pub const STATES: usize = 64;

/// `n` random in-limit states (seeded).
pub fn states(model: &Model, n: usize) -> Vec<Vec<f64>> {
    let mut rng = seeded::Stream::new(7, "bench/states");
    (0..n).map(|_| model.layout().sample(&mut rng)).collect()
}

/// One bench case: its criterion name and one iteration of work.
pub struct Case {
    /// The criterion bench name (`group/case`).
    pub name: &'static str,
    /// Runs one iteration.
    pub run: Box<dyn FnMut()>,
}

/// FK of every link at the next state.
fn fk_case(name: &'static str, file: &str) -> Case {
    let m = model(file);
    let qs = states(&m, STATES);
    let mut poses = Poses::for_model(&m);
    let mut i = 0;
    Case {
        name,
        run: Box::new(move || {
            i = (i + 1) & (STATES - 1);
            m.forward_into(black_box(&qs[i]), &mut poses)
                .expect("valid state");
            black_box(&poses);
        }),
    }
}

/// The cases the peer bench compares with Pinocchio, in its order.
pub fn peer_cases() -> Vec<Case> {
    vec![
        fk_case("fk/lwr4 all links", "kuka_lwr4.dh.toml"),
        fk_case("fk/hand27 all links", "hand27.dh.toml"),
        all_link_jacobians_hand27(),
        spatial_jacobian_hand27(),
        palm_jacobian_lwr4_sdh2(),
    ]
}

/// FK plus the frame Jacobian of the SDH2 palm (tangent columns).
pub fn palm_jacobian_lwr4_sdh2() -> Case {
    let m = model("kuka_lwr4_sdh2.urdf");
    let palm = m.link_id("sdh2_palm_link").expect("palm link");
    let qs = states(&m, STATES);
    let mut poses = Poses::for_model(&m);
    let mut jac = FrameJacobian::zeros(m.layout().columns(Wrt::Tangent));
    let mut i = 0;
    Case {
        name: "fk+palm frame jacobian/lwr4+sdh2",
        run: Box::new(move || {
            i = (i + 1) & (STATES - 1);
            m.forward_into(black_box(&qs[i]), &mut poses)
                .expect("valid state");
            m.frame_jacobian_into(&poses, palm, Wrt::Tangent, &mut jac);
            black_box(&jac);
        }),
    }
}

/// FK plus every link's world frame Jacobian (tangent columns).
pub fn all_link_jacobians_hand27() -> Case {
    let m = model("hand27.dh.toml");
    let qs = states(&m, STATES);
    let mut poses = Poses::for_model(&m);
    let mut all = LinkJacobians::new(&m, Wrt::Tangent);
    let mut i = 0;
    Case {
        name: "fk+all link frame jacobians/hand27",
        run: Box::new(move || {
            i = (i + 1) & (STATES - 1);
            m.forward_into(black_box(&qs[i]), &mut poses)
                .expect("valid state");
            m.update_link_jacobians(&poses, &mut all);
            black_box(&all);
        }),
    }
}

/// FK plus the compact spatial Jacobian (tangent base columns), in one fused pass.
pub fn spatial_jacobian_hand27() -> Case {
    let m = model("hand27.dh.toml");
    let qs = states(&m, STATES);
    let mut poses = Poses::for_model(&m);
    let mut spatial = SpatialJacobian::new(&m, Wrt::Tangent);
    let mut i = 0;
    Case {
        name: "fk+spatial jacobian/hand27",
        run: Box::new(move || {
            i = (i + 1) & (STATES - 1);
            m.forward_spatial_into(black_box(&qs[i]), &mut poses, &mut spatial)
                .expect("valid state");
            black_box(&spatial);
        }),
    }
}
