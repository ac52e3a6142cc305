//! Mesh files referenced by models and scenes: STL (binary or ASCII), Wavefront OBJ
//! (positions and faces; polygons are fanned into triangles) and glTF 2.0 (.gltf / .glb, every
//! triangle primitive of every mesh in the default scene with node transforms applied).
//!
//! Paths are resolved against a base folder and may not escape it: a model can only read files
//! beside it or below it.

use crate::shape::TriMesh;
use nalgebra::{Matrix4, Point3};
use std::path::{Component, Path, PathBuf};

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
/// `package://` and other URL schemes, and any `..` that would leave `base_dir`.
pub fn resolve_mesh_path(base_dir: &Path, reference: &str) -> Result<PathBuf, MeshError> {
    let stripped = reference.strip_prefix("file://").unwrap_or(reference);
    if stripped.contains("://") {
        return Err(MeshError::Path(format!(
            "the scheme of \"{reference}\" is not supported; give a path relative to the model's folder"
        )));
    }
    let rel = Path::new(stripped);
    let mut depth: i64 = 0;
    for c in rel.components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => depth -= 1,
            Component::RootDir | Component::Prefix(_) => {
                return Err(MeshError::Path(format!(
                    "\"{reference}\" is an absolute path; give a path relative to the model's folder"
                )));
            }
        }
        if depth < 0 {
            return Err(MeshError::Path(format!(
                "\"{reference}\" leaves the model's folder; meshes must lie in or below {}",
                base_dir.display()
            )));
        }
    }
    Ok(base_dir.join(rel))
}

/// Loads a mesh by extension (.stl, .obj, .gltf, .glb), scaled by `scale` per axis.
///
/// Every scale factor must be finite and non-zero. A mirroring scale (an odd number of
/// negative factors) reverses the triangles' winding so that their outward normals stay
/// outward.
pub fn load_mesh(file: &Path, scale: [f64; 3]) -> Result<TriMesh, MeshError> {
    let err = |message: String| MeshError::File {
        file: file.to_path_buf(),
        message,
    };
    if !scale.iter().all(|s| s.is_finite() && *s != 0.0) {
        return Err(err(format!(
            "mesh scale {scale:?} is invalid; every factor must be finite and non-zero \
             (e.g. \"0.001 0.001 0.001\" for a mesh in millimetres)"
        )));
    }
    let ext = file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (mut vertices, mut triangles) = match ext.as_deref() {
        Some("stl") => parse_stl(&read(file)?).map_err(err)?,
        Some("obj") => parse_obj(&String::from_utf8_lossy(&read(file)?)).map_err(err)?,
        Some("gltf" | "glb") => load_gltf(file).map_err(err)?,
        _ => {
            return Err(err(
                "unknown mesh format; use .stl, .obj, .gltf or .glb".into()
            ));
        }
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

fn read(file: &Path) -> Result<Vec<u8>, MeshError> {
    std::fs::read(file).map_err(|e| MeshError::File {
        file: file.to_path_buf(),
        message: format!("cannot read: {e}"),
    })
}

type Geometry = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// Parses binary or ASCII STL, merging no vertices (three per facet).
pub fn parse_stl(bytes: &[u8]) -> Result<Geometry, String> {
    let is_binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        84 + n * 50 == bytes.len()
    };
    if is_binary {
        let n = (bytes.len() - 84) / 50;
        let mut vertices = Vec::with_capacity(n * 3);
        for f in 0..n {
            let facet = &bytes[84 + f * 50..84 + f * 50 + 50];
            for v in 0..3 {
                let at = |k: usize| {
                    let o = 12 + v * 12 + k * 4;
                    f32::from_le_bytes([facet[o], facet[o + 1], facet[o + 2], facet[o + 3]]) as f64
                };
                vertices.push(Point3::new(at(0), at(1), at(2)));
            }
        }
        let triangles = (0..n as u32)
            .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
            .collect();
        return Ok((vertices, triangles));
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        "not a binary STL (size does not match its facet count) nor ASCII text".to_string()
    })?;
    if !text.trim_start().starts_with("solid") {
        return Err(
            "not an STL file: ASCII STL starts with `solid`, binary STL needs 84 + 50 n bytes"
                .into(),
        );
    }
    let mut vertices = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() == Some("vertex") {
            let coords: Result<Vec<f64>, _> = words.map(str::parse).collect();
            match coords.as_deref() {
                Ok([x, y, z]) => vertices.push(Point3::new(*x, *y, *z)),
                _ => {
                    return Err(format!(
                        "line {}: a vertex needs three numbers",
                        line_no + 1
                    ));
                }
            }
        }
    }
    if vertices.len() % 3 != 0 {
        return Err(format!(
            "{} vertices do not make whole triangles",
            vertices.len()
        ));
    }
    let triangles = (0..(vertices.len() / 3) as u32)
        .map(|f| [3 * f, 3 * f + 1, 3 * f + 2])
        .collect();
    Ok((vertices, triangles))
}

/// Parses the positions (`v`) and faces (`f`, 1-based or negative indices, `v/vt/vn` forms) of
/// a Wavefront OBJ file; polygons are fanned.
pub fn parse_obj(text: &str) -> Result<Geometry, String> {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let c: Result<Vec<f64>, _> = words.take(3).map(str::parse).collect();
                match c.as_deref() {
                    Ok([x, y, z]) => vertices.push(Point3::new(*x, *y, *z)),
                    _ => return Err(format!("line {}: `v` needs three numbers", line_no + 1)),
                }
            }
            Some("f") => {
                let idx: Result<Vec<u32>, String> = words
                    .map(|w| {
                        let first = w.split('/').next().unwrap_or("");
                        let i: i64 = first
                            .parse()
                            .map_err(|_| format!("line {}: bad face index \"{w}\"", line_no + 1))?;
                        let resolved = if i < 0 {
                            vertices.len() as i64 + i
                        } else {
                            i - 1
                        };
                        u32::try_from(resolved).map_err(|_| {
                            format!("line {}: face index {i} is out of range", line_no + 1)
                        })
                    })
                    .collect();
                let idx = idx?;
                if idx.len() < 3 {
                    return Err(format!(
                        "line {}: a face needs at least three vertices",
                        line_no + 1
                    ));
                }
                for k in 1..idx.len() - 1 {
                    triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((vertices, triangles))
}

fn load_gltf(file: &Path) -> Result<Geometry, String> {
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

    #[test]
    fn obj_faces_are_fanned_and_indices_resolved() {
        let (v, t) = parse_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4/1/1 -3 -2\n")
            .expect("valid obj");
        assert_eq!(v.len(), 4);
        assert_eq!(t, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert!(parse_obj("v 0 0\n").is_err());
        assert!(parse_obj("v 0 0 0\nf 1 x 2\n").is_err());
    }

    #[test]
    fn ascii_and_binary_stl() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let (v, t) = parse_stl(ascii.as_bytes()).expect("ascii stl");
        assert_eq!((v.len(), t.len()), (3, 1));
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&1u32.to_le_bytes());
        bin.extend_from_slice(&[0u8; 12]);
        for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            bin.extend_from_slice(&c.to_le_bytes());
        }
        bin.extend_from_slice(&[0u8; 2]);
        let (v, t) = parse_stl(&bin).expect("binary stl");
        assert_eq!((v.len(), t.len()), (3, 1));
        assert_eq!(v[1], Point3::new(1.0, 0.0, 0.0));
        assert!(parse_stl(b"garbage").is_err());
    }
}
