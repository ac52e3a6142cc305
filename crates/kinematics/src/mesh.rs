//! Mesh files referenced by models and scenes, read into triangle meshes in metres: Collada
//! (.dae, with its unit and up axis), STL (binary or ASCII) and Wavefront OBJ through the
//! `mesh-loader` crate, glTF 2.0 (.gltf / .glb, every triangle primitive of every mesh in the
//! default scene with node transforms applied) through the `gltf` crate.
//!
//! This room reads files it is handed; where a reference points (and which folders it may not
//! leave) is decided in [`crate::options`].

use crate::limits::{MAX_MESH_BYTES, MAX_MESH_TRIANGLES};
use crate::shape::TriMesh;
use nalgebra::{Matrix4, Point3};
use std::path::{Path, PathBuf};

/// Why a mesh could not be used; the caller adds the model file to the message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The reference leaves the allowed folder or uses an unsupported scheme.
    #[error("{0}")]
    Path(String),
    /// The file is unreadable or malformed.
    #[error("{file}: {message}")]
    File {
        /// The mesh file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Resolves `reference` (as written in a model) against `base_dir`, refusing absolute paths,
/// `package://` and other URL schemes, and any `..` that would leave `base_dir`. URDF files
/// resolve through [`crate::options::MeshResolver`], which also knows `package://`.
pub fn resolve_mesh_path(base_dir: &Path, reference: &str) -> Result<PathBuf, MeshError> {
    crate::options::resolve_relative(base_dir, reference)
}

/// Loads a mesh by extension (.dae, .stl, .obj, .gltf, .glb), scaled by `scale` per axis.
///
/// Every scale factor must be finite and non-zero. A mirroring scale (an odd number of
/// negative factors) reverses the triangles' winding so that their outward normals stay
/// outward.
pub fn load_mesh(file: &Path, scale: [f64; 3]) -> Result<TriMesh, MeshError> {
    let err = |message: String| MeshError::File {
        file: file.to_path_buf(),
        message,
    };
    check_scale(scale).map_err(err)?;
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (vertices, triangles) = match ext.as_deref() {
        Some("stl" | "obj" | "dae") => return mesh_from_bytes(file, &read(file)?, scale),
        Some("gltf" | "glb") => load_gltf(file).map_err(err)?,
        _ => {
            return Err(err(
                "unknown mesh format; use .dae, .stl, .obj, .gltf or .glb".into(),
            ));
        }
    };
    finish_mesh(file, vertices, triangles, scale)
}

/// An STL, OBJ or Collada mesh from its bytes (`file` names it and gives its format); the
/// checks and scaling of [`load_mesh`] except the file-size budget.
pub fn mesh_from_bytes(file: &Path, bytes: &[u8], scale: [f64; 3]) -> Result<TriMesh, MeshError> {
    let err = |message: String| MeshError::File {
        file: file.to_path_buf(),
        message,
    };
    check_scale(scale).map_err(err)?;
    let is_stl = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    if let Some(declared) = binary_stl_triangles(bytes).filter(|_| is_stl) {
        triangles_within_budget(declared).map_err(err)?;
    }
    let (vertices, triangles) = load_with_mesh_loader(file, bytes).map_err(err)?;
    finish_mesh(file, vertices, triangles, scale)
}

fn check_scale(scale: [f64; 3]) -> Result<(), String> {
    if scale.iter().all(|s| s.is_finite() && *s != 0.0) {
        return Ok(());
    }
    Err(format!(
        "mesh scale {scale:?} is invalid; every factor must be finite and non-zero \
         (e.g. \"0.001 0.001 0.001\" for a mesh in millimetres)"
    ))
}

/// Index, finiteness and count checks, scaling and winding of a parsed mesh.
fn finish_mesh(
    file: &Path,
    mut vertices: Vec<Point3<f64>>,
    mut triangles: Vec<[u32; 3]>,
    scale: [f64; 3],
) -> Result<TriMesh, MeshError> {
    let err = |message: String| MeshError::File {
        file: file.to_path_buf(),
        message,
    };
    if triangles.is_empty() {
        return Err(err("the mesh has no triangles".into()));
    }
    if let Some(bad) = triangles
        .iter()
        .flatten()
        .find(|&&i| i as usize >= vertices.len())
    {
        return Err(err(format!(
            "a face uses vertex {bad} but there are only {}",
            vertices.len()
        )));
    }
    for v in &mut vertices {
        for k in 0..3 {
            v[k] *= scale[k];
        }
    }
    if !vertices.iter().all(|v| v.iter().all(|c| c.is_finite())) {
        return Err(err(
            "a vertex coordinate is not a finite number (after scaling)".into(),
        ));
    }
    if scale.iter().product::<f64>() < 0.0 {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    Ok(TriMesh {
        vertices,
        triangles,
        source: file.to_path_buf(),
    })
}

/// Reads a mesh file within [`MAX_MESH_BYTES`] (a binary STL's declared triangle count is
/// checked against [`MAX_MESH_TRIANGLES`] in [`mesh_from_bytes`], before the parser allocates).
fn read(file: &Path) -> Result<Vec<u8>, MeshError> {
    let err = |message: String| MeshError::File {
        file: file.to_path_buf(),
        message,
    };
    within_mesh_budget(file)?;
    std::fs::read(file).map_err(|e| err(format!("cannot read: {e}")))
}

/// `Err` for a file beyond [`MAX_MESH_BYTES`] (read from its metadata only).
fn within_mesh_budget(file: &Path) -> Result<(), MeshError> {
    let err = |message: String| MeshError::File {
        file: file.to_path_buf(),
        message,
    };
    let size = std::fs::metadata(file)
        .map_err(|e| err(format!("cannot read: {e}")))?
        .len();
    if size > MAX_MESH_BYTES {
        return Err(err(format!(
            "{size} bytes is beyond the mesh reader's limit of {MAX_MESH_BYTES} bytes; decimate the mesh (a collision or visual mesh rarely needs a million triangles)"
        )));
    }
    Ok(())
}

fn triangles_within_budget(declared: u64) -> Result<(), String> {
    if declared > MAX_MESH_TRIANGLES {
        return Err(format!(
            "declares {declared} triangles, beyond the mesh reader's limit of {MAX_MESH_TRIANGLES}; decimate the mesh"
        ));
    }
    Ok(())
}

/// The triangle count a binary STL header declares (`None` for ASCII STL and other files).
fn binary_stl_triangles(bytes: &[u8]) -> Option<u64> {
    let ascii = bytes.starts_with(b"solid")
        && !bytes.get(80..84).is_some_and(|c| {
            let n = u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64;
            bytes.len() as u64 == 84 + 50 * n
        });
    let count = bytes.get(80..84)?;
    (!ascii).then(|| u32::from_le_bytes([count[0], count[1], count[2], count[3]]) as u64)
}

type Geometry = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// STL (ASCII or binary), Wavefront OBJ and Collada through mesh-loader: every mesh of the
/// file, merged. Collada's `<unit meter>` is applied by mesh-loader and its `<up_axis>` here
/// (Y_UP and X_UP files are turned so that their up axis becomes z, as ROS tools show them).
/// OBJ material libraries are not read.
fn load_with_mesh_loader(file: &Path, bytes: &[u8]) -> Result<Geometry, String> {
    let loader = mesh_loader::Loader::default();
    let is_dae = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("dae"));
    let is_obj = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    // mesh-loader may panic on some malformed files; report that as a malformed file.
    let scene = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if is_obj {
            loader.load_obj_from_slice_with_reader(bytes, file, |_| {
                Err(std::io::Error::other("material libraries are not read"))
            })
        } else {
            loader.load_from_slice(bytes, file)
        }
    }))
    .map_err(|_| "malformed mesh file (the parser gave up)".to_string())?
    .map_err(|e| format!("malformed mesh file: {e}"))?;
    let up = if is_dae { collada_up_axis(bytes) } else { 2 };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for mesh in &scene.meshes {
        let base = u32::try_from(vertices.len()).map_err(|_| "too many vertices".to_string())?;
        let count = mesh.vertices.len() as u64;
        for v in &mesh.vertices {
            let [x, y, z] = v.map(f64::from);
            vertices.push(match up {
                // Y_UP: (right, up, in) = (x, y, z) becomes (x, -z, y).
                1 => Point3::new(x, -z, y),
                // X_UP: up x, right -y, in z become z, x, -y.
                0 => Point3::new(-y, -z, x),
                _ => Point3::new(x, y, z),
            });
        }
        for f in &mesh.faces {
            if f.iter().any(|&i| u64::from(i) >= count) {
                return Err(format!(
                    "mesh \"{}\" has a face using vertex {} of {count}",
                    mesh.name,
                    f.iter().max().copied().unwrap_or(0)
                ));
            }
            triangles.push(f.map(|i| base + i));
        }
    }
    Ok((vertices, triangles))
}

/// The up axis a Collada file declares in its `<asset>` (0 = x, 1 = y, 2 = z; z when absent).
fn collada_up_axis(bytes: &[u8]) -> usize {
    let head = &bytes[..bytes.len().min(1 << 16)];
    let text = String::from_utf8_lossy(head);
    let Some(start) = text.find("<up_axis>") else {
        return 2;
    };
    let rest = &text[start + "<up_axis>".len()..];
    match rest.split('<').next().map(str::trim) {
        Some("Y_UP") => 1,
        Some("X_UP") => 0,
        _ => 2,
    }
}

/// glTF: the file and the buffers it declares must fit [`MAX_MESH_BYTES`] and its index
/// and position accessors [`MAX_MESH_TRIANGLES`], checked on the JSON before any buffer is read.
fn load_gltf(file: &Path) -> Result<Geometry, String> {
    within_mesh_budget(file).map_err(|e| e.to_string())?;
    let header = gltf::Gltf::open(file).map_err(|e| format!("malformed glTF: {e}"))?;
    let buffer_bytes: u64 = header.buffers().map(|b| b.length() as u64).sum();
    if buffer_bytes > MAX_MESH_BYTES {
        return Err(format!(
            "declares {buffer_bytes} bytes of buffers, beyond the mesh reader's limit of {MAX_MESH_BYTES} bytes; decimate the mesh"
        ));
    }
    let elements: u64 = header.accessors().map(|a| a.count() as u64).sum();
    triangles_within_budget(elements / 3)?;
    let (doc, buffers, _) = gltf::import(file).map_err(|e| format!("malformed glTF: {e}"))?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| "the glTF file has no scene".to_string())?;
    let mut out: Geometry = (Vec::new(), Vec::new());
    for node in scene.nodes() {
        collect_node(&node, Matrix4::identity(), &buffers, &mut out)?;
    }
    Ok(out)
}

fn collect_node(
    node: &gltf::Node,
    parent: Matrix4<f64>,
    buffers: &[gltf::buffer::Data],
    out: &mut Geometry,
) -> Result<(), String> {
    let local = Matrix4::from_fn(|r, c| node.transform().matrix()[c][r] as f64);
    let world = parent * local;
    if let Some(mesh) = node.mesh() {
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let positions = reader.read_positions().ok_or_else(|| {
                format!(
                    "mesh \"{}\" has a primitive without positions",
                    mesh.name().unwrap_or("?")
                )
            })?;
            let base = out.0.len() as u32;
            for p in positions {
                let v = world * nalgebra::Vector4::new(p[0] as f64, p[1] as f64, p[2] as f64, 1.0);
                out.0.push(Point3::new(v.x, v.y, v.z));
            }
            let count = out.0.len() as u32 - base;
            match reader.read_indices() {
                Some(indices) => {
                    let idx: Vec<u32> = indices.into_u32().collect();
                    for t in idx.chunks_exact(3) {
                        out.1.push([base + t[0], base + t[1], base + t[2]]);
                    }
                }
                None => {
                    for t in 0..count / 3 {
                        out.1
                            .push([base + 3 * t, base + 3 * t + 1, base + 3 * t + 2]);
                    }
                }
            }
        }
    }
    for child in node.children() {
        collect_node(&child, world, buffers, out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_may_not_escape() {
        let base = Path::new("/models/robot");
        assert_eq!(
            resolve_mesh_path(base, "meshes/a.stl"),
            Ok(base.join("meshes/a.stl"))
        );
        assert!(resolve_mesh_path(base, "meshes/../a.stl").is_ok());
        assert!(resolve_mesh_path(base, "../other/a.stl").is_err());
        assert!(resolve_mesh_path(base, "meshes/../../a.stl").is_err());
        assert!(resolve_mesh_path(base, "/etc/passwd").is_err());
        assert!(resolve_mesh_path(base, "package://robot/a.stl").is_err());
    }

    fn temp_file(name: &str, bytes: &[u8]) -> PathBuf {
        let d = std::env::temp_dir().join(format!("artrack-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("temp dir");
        let f = d.join(name);
        std::fs::write(&f, bytes).expect("write");
        f
    }

    #[test]
    fn obj_faces_are_fanned_and_indices_resolved() {
        let f = temp_file(
            "quad.obj",
            b"mtllib ../../etc/none.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4/1/1 -3 -2\n",
        );
        let m = load_mesh(&f, [1.0; 3]).expect("valid obj");
        assert_eq!(m.triangles.len(), 3);
        let area: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.vertices[i as usize]);
                (b - a).cross(&(c - a)).norm() / 2.0
            })
            .sum();
        assert!((area - 1.5).abs() < 1e-12, "{area}");
        let bad = temp_file("bad.obj", b"v 0 0 0\nf 1 x 2\n");
        assert!(load_mesh(&bad, [1.0; 3]).is_err());
    }

    #[test]
    fn ascii_and_binary_stl() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let m = load_mesh(&temp_file("a.stl", ascii.as_bytes()), [1.0; 3]).expect("ascii stl");
        assert_eq!((m.vertices.len(), m.triangles.len()), (3, 1));
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&1u32.to_le_bytes());
        bin.extend_from_slice(&[0u8; 12]);
        for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            bin.extend_from_slice(&c.to_le_bytes());
        }
        bin.extend_from_slice(&[0u8; 2]);
        let m = load_mesh(&temp_file("b.stl", &bin), [2.0; 3]).expect("binary stl");
        assert_eq!(m.triangles.len(), 1);
        assert!(m.vertices.contains(&Point3::new(2.0, 0.0, 0.0)));
        let e = load_mesh(&temp_file("garbage.stl", b"garbage"), [1.0; 3]).expect_err("not an STL");
        assert!(e.to_string().contains("garbage.stl"), "{e}");
    }

    /// A one-triangle Collada file in centimetres with the given up axis.
    fn collada(up: &str) -> String {
        format!(
            r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>{up}</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 100 0 0 0 100 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>"##
        )
    }

    #[test]
    fn collada_units_and_up_axis_are_respected() {
        let z =
            load_mesh(&temp_file("z.dae", collada("Z_UP").as_bytes()), [1.0; 3]).expect("collada");
        assert_eq!(z.triangles.len(), 1);
        let far = |m: &TriMesh| {
            m.vertices
                .iter()
                .map(|v| v.coords)
                .fold(nalgebra::Vector3::zeros(), |a, v| a + v)
        };
        // 100 cm along x and y: one metre each.
        assert!((far(&z) - nalgebra::Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-6);
        // Y_UP: the file's y (up) becomes z.
        let y =
            load_mesh(&temp_file("y.dae", collada("Y_UP").as_bytes()), [1.0; 3]).expect("collada");
        assert!((far(&y) - nalgebra::Vector3::new(1.0, 0.0, 1.0)).norm() < 1e-6);
    }
}
