//! Runs the finite-difference Jacobian check over every shipped model.
fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("robots/")
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
        let m = kinematics::load_model(&p).expect("model");
        let r = kinematics::check_jacobians(&m, 20, 1).expect("check");
        println!(
            "{}: {} entries, worst {:.3e} at {}",
            m.name(),
            r.entries,
            r.worst_error,
            r.worst_at
        );
    }
}
