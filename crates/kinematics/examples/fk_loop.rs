//! A fixed amount of forward-kinematics and Jacobian work, for instruction counting with
//! `valgrind --tool=callgrind` when the machine is too busy for wall-clock benchmarks.
//! Usage: fk_loop MODEL ITERATIONS [fk|all-frames|link-jacobians|spatial|palm:LINK]
use kinematics::{FrameJacobian, LinkId, Poses, Wrt, load_model};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(path), Some(n), Some(what)) = (
        args.get(1),
        args.get(2).and_then(|s| s.parse::<usize>().ok()),
        args.get(3),
    ) else {
        eprintln!("usage: fk_loop MODEL ITERATIONS fk|all-frames|link-jacobians|spatial|palm:LINK");
        std::process::exit(2);
    };
    let m = load_model(path).unwrap_or_else(|e| panic!("{e}"));
    let mut rng = seeded::Stream::new(1, "fk_loop");
    let qs: Vec<Vec<f64>> = (0..64).map(|_| m.layout().sample(&mut rng)).collect();
    let mut poses = Poses::for_model(&m);
    let cols = m.layout().columns(Wrt::Tangent);
    let mut jacs: Vec<FrameJacobian> = (0..m.links().len())
        .map(|_| FrameJacobian::zeros(cols))
        .collect();
    let mut all = kinematics::LinkJacobians::new(&m, Wrt::Tangent);
    let mut spatial = kinematics::SpatialJacobian::new(&m, Wrt::Tangent);
    let palm = what
        .strip_prefix("palm:")
        .map(|l| m.link_id(l).unwrap_or_else(|e| panic!("{e}")));
    let mut acc = 0.0;
    for i in 0..n {
        if what == "spatial" {
            m.forward_spatial_into(&qs[i % 64], &mut poses, &mut spatial)
                .unwrap_or_else(|e| panic!("{e}"));
        } else {
            m.forward_into(&qs[i % 64], &mut poses)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        match (what.as_str(), palm) {
            (_, Some(p)) => m.frame_jacobian_into(&poses, p, Wrt::Tangent, &mut jacs[0]),
            ("all-frames", _) => {
                for (l, j) in jacs.iter_mut().enumerate() {
                    m.frame_jacobian_into(&poses, LinkId(l), Wrt::Tangent, j);
                }
            }
            ("link-jacobians", _) => m.update_link_jacobians(&poses, &mut all),
            _ => {}
        }
        acc += poses.all()[1].translation.x
            + jacs[0][(0, 0)]
            + all.all()[1][(0, 0)]
            + spatial.twists()[(0, 0)];
    }
    println!("{acc}");
}
