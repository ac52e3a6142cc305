//! Bad input gets a clear error naming the file, the element and the fix; never a panic.

use kinematics::dh::parse_dh;
use kinematics::urdf::parse_urdf;
use kinematics::{ModelError, StateError, load_model};
use std::path::Path;

fn urdf_error(text: &str) -> String {
    match parse_urdf(
        text,
        Path::new("bad.urdf"),
        Path::new("/tmp/artrack-models"),
    ) {
        Ok(_) => panic!("should be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn dh_error(text: &str) -> String {
    match parse_dh(text, Path::new("bad.dh.toml")) {
        Ok(_) => panic!("should be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const TWO_LINKS: &str = r#"<robot name="r"><link name="a"/><link name="b"/>JOINT</robot>"#;

fn with_joint(joint: &str) -> String {
    TWO_LINKS.replace("JOINT", joint)
}

#[test]
fn urdf_errors_name_the_element_and_the_fix() {
    let e = urdf_error("<robot name=\"r\"><link name=\"a\"></robot>");
    assert!(e.contains("bad.urdf") && e.contains("malformed"), "{e}");
    let e = urdf_error(&with_joint(
        r#"<joint name="j" type="revolute"><parent link="nope"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    ));
    assert!(
        e.contains("joint \"j\"") && e.contains("\"nope\"") && e.contains("line 1"),
        "{e}"
    );
    let e = urdf_error(&with_joint(
        r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>"#,
    ));
    assert!(e.contains("limit") && e.contains("joint \"j\""), "{e}");
    let e = urdf_error(&with_joint(
        r#"<joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>"#,
    ));
    assert!(e.contains("axis"), "{e}");
    let e = urdf_error(&with_joint(
        r#"<joint name="j" type="spherical"><parent link="a"/><child link="b"/></joint>"#,
    ));
    assert!(e.contains("not supported"), "{e}");
    let e = urdf_error(
        r#"<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
<xacro:property name="x" value="1"/></robot>"#,
    );
    assert!(
        e.contains("bad.urdf:2") && e.contains("<xacro:property>") && e.contains("expand it"),
        "{e}"
    );
    let e = urdf_error(&with_joint(
        r#"<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint><joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
    ));
    assert!(e.contains("tree"), "{e}");
    let e = urdf_error(
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="../../etc/x.stl"/></geometry></visual></link></robot>"#,
    );
    assert!(e.contains("leaves the model's folder"), "{e}");
    let e = urdf_error(
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="package://robot/x.stl"/></geometry></visual></link></robot>"#,
    );
    assert!(
        e.contains("package \"robot\" was not found") && e.contains("--package-path"),
        "{e}"
    );
    let e = urdf_error(
        r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="missing.stl"/></geometry></visual></link></robot>"#,
    );
    assert!(
        e.contains("missing.stl") && e.contains("cannot read"),
        "{e}"
    );
    let e = urdf_error(
        r#"<robot name="r"><link name="a"><keypoint name="k" xyz="1 2"/></link></robot>"#,
    );
    assert!(e.contains("xyz") && e.contains("three numbers"), "{e}");
    let e = urdf_error(r#"<robot name="r"><link name="a"/><link name="a"/></robot>"#);
    assert!(e.contains("two links"), "{e}");
}

#[test]
fn dh_errors_name_line_and_field() {
    let e = dh_error(
        "name = \"h\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nalhpa = 1\n",
    );
    assert!(e.contains("bad.dh.toml:") && e.contains("alhpa"), "{e}");
    let e = dh_error("name = \"h\"\nconvention = \"sideways\"\n");
    assert!(e.contains(":2:") && e.contains("sideways"), "{e}");
    let e = dh_error(
        "name = \"h\"\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"q\"\nchild = \"c\"\nlimits = [0, 1]\n",
    );
    assert!(e.contains("\"q\"") && e.contains("line 4"), "{e}");
    let e = dh_error(
        "name = \"h\"\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [1, 0]\n",
    );
    assert!(e.contains("limit") && e.contains("lower <= upper"), "{e}");
    let e = dh_error(
        "name = \"h\"\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [0, 1]\nshape = [{ type = \"cylinder\", radius = -1, length = 1 }]\n",
    );
    assert!(e.contains("radius"), "{e}");
    let e = dh_error(
        "name = \"h\"\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [0, 1]\nshape = [{ type = \"cylinder\", radius = 1 }]\n",
    );
    assert!(e.contains("length"), "{e}");
    let e = dh_error(
        "name = \"h\"\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [0, 1]\nmimic = { joint = \"z\" }\n",
    );
    assert!(e.contains("\"z\""), "{e}");
    let e = dh_error("this is not toml");
    assert!(e.contains("bad.dh.toml:1:"), "{e}");
}

fn planar_hand(base: &str) -> String {
    format!(
        "name = \"h\"\n[base]\nlink = \"p\"\n{base}\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [0, 1]\n"
    )
}

#[test]
fn dh_base_limits_and_placement_are_validated() {
    let e = dh_error(&planar_hand(
        "type = \"planar\"\nlimits = [[-1, 1], [2, 1], [-1, 1]]",
    ));
    assert!(
        e.contains("[base]") && e.contains("limits[1]") && e.contains("lower <= upper"),
        "{e}"
    );
    let e = dh_error(&planar_hand(
        "type = \"floating\"\nlimits = [[-1, 1], [-1, nan]]",
    ));
    assert!(e.contains("limits[1]") && e.contains("NaN"), "{e}");
    let e = dh_error(&planar_hand(
        "type = \"planar\"\nlimits = [[-1, 1], [-1, 1], [-1, 1], [-1, 1]]",
    ));
    assert!(
        e.contains("limits") && e.contains("4 pairs") && e.contains("at most 3"),
        "{e}"
    );
    let e = dh_error(&planar_hand("limits = [[-1, 1]]"));
    assert!(e.contains("limits") && e.contains("at most 0"), "{e}");
    let e = dh_error(&planar_hand("xyz = [0, nan, 0]"));
    assert!(e.contains("[base]") && e.contains("xyz/rpy"), "{e}");
    let e = dh_error(&planar_hand("type = \"floating\"\nrpy = [inf, 0, 0]"));
    assert!(e.contains("[base]") && e.contains("finite"), "{e}");
    // Unbounded pairs stay allowed.
    let ok = planar_hand("type = \"planar\"\nlimits = [[-inf, inf], [-1, 1]]");
    parse_dh(&ok, Path::new("ok.dh.toml")).expect("infinite limits are fine");
}

#[test]
fn files_that_do_not_exist_or_have_no_known_format() {
    let e = load_model("/nonexistent/robot.urdf").expect_err("missing file");
    assert!(
        matches!(e, ModelError::Io { .. }) && e.to_string().contains("/nonexistent/robot.urdf")
    );
    let e = load_model("robot.obj").expect_err("unknown format");
    assert!(e.to_string().contains(".dh.toml"));
}

#[test]
fn bad_states_are_refused() {
    let m = kinematics::testing::shipped_model("hand27.dh.toml");
    let e = m.forward(&[0.0; 3]).expect_err("too short");
    assert!(matches!(
        e,
        StateError::WrongLength {
            expected: 28,
            got: 3,
            ..
        }
    ));
    assert!(e.to_string().contains("base_qw"));
    let mut q = m.layout().neutral();
    q[9] = f64::NAN;
    assert!(matches!(
        m.forward(&q),
        Err(StateError::NotFinite { index: 9, .. })
    ));
    let mut q = m.layout().neutral();
    q[3] = 0.0;
    assert!(matches!(
        m.forward(&q),
        Err(StateError::ZeroQuaternion { .. })
    ));
}

#[test]
fn meshes_beside_the_model_load_and_scale() {
    let dir_tmp = tempfile::tempdir().expect("temporary directory");
    let dir = dir_tmp.path().to_path_buf();
    std::fs::create_dir_all(dir.join("meshes")).expect("temp dir");
    std::fs::write(
        dir.join("meshes/tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .expect("write obj");
    let urdf = r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="meshes/tri.obj" scale="0.1 0.1 0.1"/></geometry></visual></link></robot>"#;
    std::fs::write(dir.join("r.urdf"), urdf).expect("write urdf");
    let m = load_model(dir.join("r.urdf")).expect("mesh loads");
    let kinematics::ShapeKind::Mesh(mesh) = &m.links()[0].visuals[0].kind else {
        panic!("a mesh shape")
    };
    assert_eq!(mesh.triangles.len(), 4);
    let (_, hi) = mesh.bounds().expect("vertices");
    assert!((hi.x - 0.1).abs() < 1e-7, "scale applied");
    std::fs::write(dir.join("meshes/bad.obj"), "v 0 0 0\nf 1 2 3\n").expect("write obj");
    let e = parse_urdf(
        &urdf.replace("tri.obj", "bad.obj"),
        Path::new("r.urdf"),
        &dir,
    )
    .expect_err("bad face index");
    assert!(
        e.to_string().contains("bad.obj") && e.to_string().contains("face index"),
        "{e}"
    );
    for (scale, why) in [
        ("0 1 1", "zero"),
        ("1 nan 1", "NaN"),
        ("1 1 inf", "infinite"),
    ] {
        let e = parse_urdf(
            &urdf.replace("0.1 0.1 0.1", scale),
            Path::new("r.urdf"),
            &dir,
        )
        .expect_err(why)
        .to_string();
        assert!(e.contains("tri.obj"), "{why}: {e}");
        assert!(
            e.contains("scale") || e.contains("after scaling"),
            "{why}: {e}"
        );
    }
    std::fs::write(
        dir.join("meshes/big.obj"),
        "v 0 0 0\nv 1e200 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .expect("write obj");
    let e = parse_urdf(
        &urdf
            .replace("tri.obj", "big.obj")
            .replace("0.1 0.1 0.1", "1e200 1 1"),
        Path::new("r.urdf"),
        &dir,
    )
    .expect_err("a vertex overflows when scaled")
    .to_string();
    assert!(e.contains("big.obj") && e.contains("after scaling"), "{e}");
    let mirrored = parse_urdf(
        &urdf.replace("0.1 0.1 0.1", "-0.1 0.1 0.1"),
        Path::new("r.urdf"),
        &dir,
    )
    .expect("a mirroring scale loads");
    let kinematics::ShapeKind::Mesh(mirrored) = &mirrored.links()[0].visuals[0].kind else {
        panic!("a mesh shape")
    };
    // The file's first face (1 3 2) faces -z; mirrored in x it must still face -z.
    let normal_z = |m: &kinematics::TriMesh| {
        let [a, b, c] = m.triangles[0].map(|i| m.vertices[i as usize]);
        (b - a).cross(&(c - a)).z
    };
    assert!(normal_z(mesh) < 0.0, "winding kept");
    assert!(
        normal_z(mirrored) < 0.0,
        "winding reversed by the mirroring scale"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn colours_outside_zero_one_are_refused() {
    let e = dh_error(
        "name = \"h\"\n[[material]]\nname = \"skin\"\nsrgb = [219, 163, 133]\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [0, 1]\n",
    );
    assert!(
        e.contains("material \"skin\"") && e.contains("srgb") && e.contains("255"),
        "{e}"
    );
    let e = dh_error(
        "name = \"h\"\n[[material]]\nname = \"skin\"\nsrgb = [0.5, nan, 0.5]\n[base]\nlink = \"p\"\n[[joint]]\nname = \"j\"\nparent = \"p\"\nchild = \"c\"\nlimits = [0, 1]\n",
    );
    assert!(e.contains("srgb") && e.contains("NaN"), "{e}");
    let e = urdf_error(
        r#"<robot name="r"><material name="red"><color rgba="255 0 0 1"/></material><link name="a"/></robot>"#,
    );
    assert!(
        e.contains("material \"red\"") && e.contains("rgba") && e.contains("255"),
        "{e}"
    );
    let e = urdf_error(
        r#"<robot name="r"><link name="a"><visual><geometry><sphere radius="1"/></geometry><material name="m"><color rgba="0.5 -0.1 0 1"/></material></visual></link></robot>"#,
    );
    assert!(
        e.contains("link \"a\"") && e.contains("material \"m\"") && e.contains("rgba"),
        "{e}"
    );
}
