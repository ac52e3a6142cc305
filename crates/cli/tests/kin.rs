//! `artrack kin ...`.

use serde_json::Value;

use crate::artrack;

pub(crate) fn ok_json(args: &[&str]) -> Value {
    let out = artrack(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

pub(crate) fn failure(args: &[&str]) -> String {
    let out = artrack(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    err
}

#[test]
fn info_json_lists_state_links_and_joints() {
    let v = ok_json(&["kin", "info", "robots/kuka_lwr4_sdh2.urdf", "--json"]);
    let state = v["state"].as_array().expect("state");
    assert_eq!(
        state.len(),
        14,
        "7 arm + 7 hand values (the mimic knuckle has none)"
    );
    assert_eq!(state[0]["name"], "lwr_a1_joint");
    let lim = state[1]["upper"].as_f64().expect("finite limit");
    assert!((lim - 120f64.to_radians()).abs() < 1e-9);
    assert_eq!(v["links"].as_array().expect("links").len(), 18);
    let joints = v["joints"].as_array().expect("joints");
    assert!(joints.iter().any(|j| j["name"] == "sdh2_finger_21_joint"
        && j["type"] == "revolute"
        && j["parent"] == "sdh2_palm_link"));
    let v = ok_json(&["kin", "info", "robots/hand27.dh.toml", "--json"]);
    let names: Vec<&str> = v["state"]
        .as_array()
        .expect("state")
        .iter()
        .map(|p| p["name"].as_str().expect("name"))
        .collect();
    assert_eq!(
        &names[..7],
        [
            "base_tx", "base_ty", "base_tz", "base_qw", "base_qx", "base_qy", "base_qz"
        ]
    );
    assert!(
        v["state"][0]["upper"].is_null(),
        "an unbounded limit is null"
    );
}

#[test]
fn fk_json_gives_row_major_homogeneous_matrices() {
    let v = ok_json(&[
        "kin",
        "fk",
        "robots/kuka_lwr4.dh.toml",
        "--q",
        "0,0,0,0,0,0,0",
        "--json",
    ]);
    let links = v["links"].as_array().expect("links");
    let flange = links
        .iter()
        .find(|l| l["name"] == "lwr_arm_7_link")
        .expect("flange");
    let m = &flange["world_from_link"];
    assert!((m[2][3].as_f64().expect("tz") - 1.1785).abs() < 1e-12);
    assert_eq!(m[3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
}

#[test]
fn jacobian_json_has_rows_cols_columns_and_data() {
    let v = ok_json(&[
        "kin",
        "jacobian",
        "robots/kuka_lwr4.dh.toml",
        "--q",
        "0,0.5,0,-0.5,0,0.3,0",
        "--link",
        "lwr_arm_7_link",
        "--json",
    ]);
    assert_eq!(v["rows"], 6);
    assert_eq!(v["cols"], 7);
    assert_eq!(v["columns"][0], "lwr_a1_joint");
    assert_eq!(v["data"].as_array().expect("rows").len(), 6);
    // Joint 1 turns about world z: its angular column is (0, 0, 1).
    assert!((v["data"][5][0].as_f64().expect("entry") - 1.0).abs() < 1e-12);
    let v = ok_json(&[
        "kin",
        "jacobian",
        "robots/hand27.dh.toml",
        "--link",
        "index_distal",
        "--point",
        "0.01,0,0",
        "--wrt",
        "tangent",
        "--json",
    ]);
    assert_eq!(v["rows"], 3);
    assert_eq!(v["cols"], 27);
    assert_eq!(v["columns"][3], "base_rx");
}

#[test]
fn check_passes_on_every_shipped_model() {
    let out = artrack(&["kin", "check", "--all", "--samples", "3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let shipped = std::fs::read_dir(crate::repo().join("robots"))
        .map(|d| d.filter_map(Result::ok).count())
        .unwrap_or(0);
    assert!(shipped >= 11, "robots/ lists {shipped} models");
    assert_eq!(
        text.lines().filter(|l| l.starts_with("ok ")).count(),
        shipped,
        "{text}"
    );
}

#[test]
fn bad_input_is_one_clear_message() {
    let e = failure(&["kin", "info", "robots/nope.urdf"]);
    assert!(
        e.contains("robots/nope.urdf") && e.contains("cannot read"),
        "{e}"
    );
    let e = failure(&[
        "kin",
        "fk",
        "robots/kuka_lwr4.dh.toml",
        "--q",
        "0,0,nan,0,0,0,0",
    ]);
    assert!(e.contains("lwr_a3_joint") && e.contains("NaN"), "{e}");
    let e = failure(&["kin", "fk", "robots/kuka_lwr4.dh.toml", "--q", "0,0"]);
    assert!(e.contains("needs 7"), "{e}");
    let e = failure(&[
        "kin",
        "jacobian",
        "robots/kuka_lwr4.dh.toml",
        "--link",
        "elbow",
    ]);
    assert!(
        e.contains("no link \"elbow\"") && e.contains("lwr_arm_4_link"),
        "{e}"
    );
    let e = failure(&["kin", "fk", "robots/kuka_lwr4.dh.toml", "--q", "0,x"]);
    assert!(e.contains("--q"), "{e}");
    let dir_tmp = tempfile::tempdir().expect("temporary directory");
    let dir = dir_tmp.path().to_path_buf();
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("broken.urdf");
    std::fs::write(&bad, "<robot name=\"r\"><link name=\"a\">").expect("write");
    let e = failure(&["kin", "info", bad.to_str().expect("utf-8 path")]);
    assert!(e.contains("broken.urdf") && e.contains("malformed"), "{e}");
    let cyc = dir.join("cycle.dh.toml");
    std::fs::write(&cyc, "name = \"c\"\n[[joint]]\nname = \"a\"\nparent = \"x\"\nchild = \"y\"\nlimits = [0, 1]\n[[joint]]\nname = \"b\"\nparent = \"y\"\nchild = \"x\"\nlimits = [0, 1]\n").expect("write");
    let e = failure(&["kin", "info", cyc.to_str().expect("utf-8 path")]);
    assert!(e.contains("cycle"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

const PANDA: &str = "crates/kinematics/tests/fixtures/ros/panda.urdf";

#[test]
fn ros_descriptions_load_and_missing_meshes_are_warnings() {
    // The fixture ships without its meshes: kin info warns per mesh and goes on.
    let out = artrack(&["kin", "info", PANDA, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning:")
            && err.contains("panda.urdf")
            && err.contains("package://meshes/collision/link0.obj"),
        "{err}"
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert_eq!(v["state"].as_array().expect("state").len(), 8);
    // Kinematics only: no mesh read, no warning.
    let out = artrack(&["kin", "fk", PANDA, "--no-meshes", "--json"]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // export-urdf writes meshes, so it needs them.
    let e = failure(&["kin", "export-urdf", PANDA]);
    assert!(e.contains("link0.obj") && e.contains("--no-meshes"), "{e}");
    // Real xacro content is refused with its line.
    let e = failure(&[
        "kin",
        "info",
        "crates/kinematics/tests/fixtures/ros/husky.urdf",
    ]);
    assert!(e.contains("husky.urdf:97") && e.contains("xacro"), "{e}");
}

#[test]
fn package_paths_resolve_package_meshes() {
    let dir_tmp = tempfile::tempdir().expect("temporary directory");
    let dir = dir_tmp.path().to_path_buf();
    let pkg = dir.join("elsewhere/arm_meshes");
    std::fs::create_dir_all(&pkg).expect("dirs");
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\nendfacet\nendsolid t\n";
    std::fs::write(pkg.join("tri.stl"), stl).expect("write stl");
    let urdf = dir.join("r.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="package://arm_support/tri.stl"/></geometry></visual></link></robot>"#,
    )
    .expect("write urdf");
    let urdf = urdf.to_str().expect("utf-8 path");
    let named = format!("arm_support={}", pkg.display());
    let out = artrack(&["kin", "export-urdf", urdf, "--package-path", &named]);
    assert!(
        out.status.success() && out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("tri.stl"));
    let e = failure(&["kin", "export-urdf", urdf]);
    assert!(
        e.contains("package \"arm_support\" was not found") && e.contains("--package-path"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
