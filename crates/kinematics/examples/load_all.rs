//! Loads every shipped model and prints a one-line summary of each.
fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .expect("robots/")
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
        match kinematics::load_model(&p) {
            Ok(m) => println!(
                "{}: {} links, {} joints, nq {} nv {}, {} keypoints",
                m.name(),
                m.links().len(),
                m.joints().len(),
                m.layout().len(),
                m.layout().tangent_len(),
                m.keypoints().len()
            ),
            Err(e) => println!("ERROR {e}"),
        }
    }
}
