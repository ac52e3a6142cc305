//! Every shipped scenario loads (which validates, simulates and checks it) and the default
//! suite lists them all; sweep families are consistent.

use crate::common::{scenarios_dir, toml_files};
use scene::Scenario;

fn shipped() -> Vec<std::path::PathBuf> {
    toml_files(&scenarios_dir())
        .into_iter()
        .filter(|p| {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            // suite files, and study files (suites with comparisons), are not scenarios
            !name.starts_with('.')
                && !name.ends_with("-suite.toml")
                && !name.ends_with("-study.toml")
        })
        .collect()
}

#[test]
fn every_shipped_scenario_loads_and_passes_the_plausibility_check() {
    let files = shipped();
    assert!(files.len() >= 16, "{} scenarios", files.len());
    let mut names = std::collections::BTreeSet::new();
    for path in &files {
        let s = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            names.insert(s.name().to_string()),
            "duplicate name {}",
            s.name()
        );
        let file_stem = path.file_stem().and_then(|n| n.to_str()).unwrap_or("");
        assert_eq!(s.name(), file_stem, "a scenario's name is its file name");
        scene::check_plausibility(&s, s.sequence()).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn the_default_suite_lists_every_shipped_scenario() {
    let text =
        std::fs::read_to_string(scenarios_dir().join("default-suite.toml")).expect("suite file");
    let suite: toml::Table = toml::from_str(&text).expect("valid TOML");
    let listed: Vec<String> = suite["scenario"]
        .as_array()
        .expect("[[scenario]] list")
        .iter()
        .filter_map(|e| e.get("path").and_then(|p| p.as_str()).map(str::to_string))
        .collect();
    for path in shipped() {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string();
        assert!(listed.contains(&name), "{name} is not in the default suite");
    }
    for p in &listed {
        assert!(scenarios_dir().join(p).is_file(), "{p} does not exist");
    }
}

#[test]
fn sweep_members_share_a_family_and_grow() {
    let mut members: Vec<(String, String, f64)> = shipped()
        .iter()
        .filter_map(|p| Scenario::load(p).ok())
        .filter_map(|s| {
            s.sweep()
                .map(|w| (w.name.clone(), w.parameter.clone(), w.value))
        })
        .collect();
    assert!(members.len() >= 5, "{members:?}");
    members.sort_by(|a, b| a.2.total_cmp(&b.2));
    assert!(
        members
            .iter()
            .all(|m| m.0 == members[0].0 && m.1 == members[0].1)
    );
    assert!(members.windows(2).all(|w| w[0].2 < w[1].2));
}

#[test]
fn a_resolution_copy_keeps_pose_and_field_of_view_and_scales_the_image() {
    let path = scenarios_dir().join("mouse_hand_3d_mouse.toml");
    let full = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let small = full
        .with_resolution(160, 120)
        .unwrap_or_else(|e| panic!("{e}"))
        .with_name("mouse_small");
    assert_eq!(small.name(), "mouse_small");
    assert_eq!(small.sequence().scenario, "mouse_small");
    assert_eq!(small.sequence().frames, full.sequence().frames);
    for (a, b) in full.cameras().iter().zip(small.cameras()) {
        let (ia, ib) = (a.camera.intrinsics(), b.camera.intrinsics());
        assert_eq!((ib.width, ib.height), (160, 120));
        let fov = |i: &kinematics::Intrinsics| 2.0 * (f64::from(i.width) / (2.0 * i.fx)).atan();
        assert!((fov(ia) - fov(ib)).abs() < 1e-12, "{ia:?} {ib:?}");
        let scale = 160.0 / f64::from(ia.width);
        assert!((ib.cx - ia.cx * scale).abs() < 1e-12 && (ib.cy - ia.cy * scale).abs() < 1e-9);
        assert_eq!(a.camera.world_from_camera(), b.camera.world_from_camera());
        // a world point lands on the same relative image position
        let p = nalgebra::Point3::new(0.0, 0.0, 0.35);
        if let (Some(pa), Some(pb)) = (a.camera.project(&p), b.camera.project(&p)) {
            assert!((pb.x - pa.x * scale).abs() < 1e-9, "{pa} {pb}");
        }
    }
    let refused = full.with_resolution(0, 120).err().map(|e| e.to_string());
    assert!(
        refused
            .as_deref()
            .is_some_and(|m| m.contains("resolution") && m.contains("1 to 16384")),
        "{refused:?}"
    );
}
