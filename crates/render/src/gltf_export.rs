//! Binary glTF 2.0 (.glb) export of a [`SceneGeometry`] with its cameras and lights, so that a
//! scene opens in any glTF viewer.
//!
//! Layout of the file: one root node `artrack_world` that turns artrack's z-up world into
//! glTF's y-up convention; under it one node per instance (named `label <id>`, with its world
//! pose as the node matrix and a metallic-free material whose base colour is the instance's
//! linear albedo), one node per camera (glTF cameras look down their -Z axis with +Y up, so the
//! OpenCV camera frame is turned by half a turn about x), and one node per directional light
//! (`KHR_lights_punctual`). Meshes shared by several instances are stored once. Textures are
//! not exported (only the albedo).

use crate::mesh::RenderMesh;
use crate::scene::{Lighting, SceneGeometry};
use gltf::json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use kinematics::{Camera, Pose, Projection};
use nalgebra::{Matrix3, Matrix4, Vector3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why a scene could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The output file could not be written.
    #[error(
        "cannot write glTF file {path}: {source}; check that the folder exists and is writable"
    )]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The document could not be serialised.
    #[error("cannot serialise the glTF document: {0}")]
    Serialise(String),
    /// The geometry is too large for a glTF buffer (4 GiB).
    #[error("the scene's geometry ({bytes} bytes) exceeds the 4 GiB limit of a .glb buffer")]
    TooLarge {
        /// Size of the binary chunk.
        bytes: usize,
    },
}

/// Writes `scene`, `cameras` and `lighting` as a .glb file.
pub fn write_glb(
    path: impl AsRef<Path>,
    scene: &SceneGeometry,
    cameras: &[Camera],
    lighting: Option<&Lighting>,
) -> Result<(), ExportError> {
    let bytes = to_glb(scene, cameras, lighting)?;
    std::fs::write(path.as_ref(), bytes).map_err(|source| ExportError::Write {
        path: path.as_ref().to_path_buf(),
        source,
    })
}

/// The .glb bytes of `scene`, `cameras` and `lighting`.
pub fn to_glb(
    scene: &SceneGeometry,
    cameras: &[Camera],
    lighting: Option<&Lighting>,
) -> Result<Vec<u8>, ExportError> {
    let mut doc = Document::default();
    let mut children = Vec::new();
    let mut mesh_accessors: BTreeMap<*const RenderMesh, MeshAccessors> = BTreeMap::new();
    for inst in &scene.instances {
        if inst.mesh.triangles.is_empty() {
            continue;
        }
        let key = std::sync::Arc::as_ptr(&inst.mesh);
        let accessors = match mesh_accessors.get(&key) {
            Some(a) => *a,
            None => {
                let a = doc.add_mesh_data(&inst.mesh);
                mesh_accessors.insert(key, a);
                a
            }
        };
        let material = doc.add_material(inst.surface.albedo, inst.label);
        let mesh = doc.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(format!("label {}", inst.label)),
            primitives: vec![accessors.primitive(material)],
            weights: None,
        });
        children.push(doc.root.push(json::Node {
            mesh: Some(mesh),
            matrix: Some(column_major(&inst.world_from_mesh.to_homogeneous())),
            name: Some(format!("label {}", inst.label)),
            ..Default::default()
        }));
    }
    for camera in cameras {
        children.push(doc.add_camera(camera));
    }
    if let Some(lighting) = lighting {
        children.extend(doc.add_lights(lighting));
    }
    // z-up world to glTF's y-up: x stays, z becomes y, y becomes -z.
    let y_up_from_z_up = Matrix4::new(
        1.0, 0.0, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0, //
        0.0, -1.0, 0.0, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    );
    let world = doc.root.push(json::Node {
        children: Some(children),
        matrix: Some(column_major(&y_up_from_z_up)),
        name: Some("artrack_world".into()),
        ..Default::default()
    });
    let scene_index = doc.root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some("artrack".into()),
        nodes: vec![world],
    });
    doc.root.scene = Some(scene_index);
    doc.finish()
}

#[derive(Default)]
struct Document {
    root: json::Root,
    bin: Vec<u8>,
}

#[derive(Clone, Copy)]
struct MeshAccessors {
    positions: json::Index<json::Accessor>,
    normals: json::Index<json::Accessor>,
    indices: json::Index<json::Accessor>,
}

impl MeshAccessors {
    fn primitive(&self, material: json::Index<json::Material>) -> json::mesh::Primitive {
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), self.positions);
        attributes.insert(Valid(json::mesh::Semantic::Normals), self.normals);
        json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(self.indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }
    }
}

impl Document {
    /// Appends bytes to the binary chunk (4-byte aligned) and returns their buffer view.
    fn add_view(
        &mut self,
        bytes: &[u8],
        target: json::buffer::Target,
    ) -> json::Index<json::buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: None,
            extras: Default::default(),
        })
    }

    fn add_accessor(
        &mut self,
        view: json::Index<json::buffer::View>,
        count: usize,
        component: json::accessor::ComponentType,
        type_: json::accessor::Type,
        bounds: Option<([f32; 3], [f32; 3])>,
    ) -> json::Index<json::Accessor> {
        let (min, max) = match bounds {
            Some((lo, hi)) => (
                Some(json::Value::from(lo.to_vec())),
                Some(json::Value::from(hi.to_vec())),
            ),
            None => (None, None),
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn add_mesh_data(&mut self, mesh: &RenderMesh) -> MeshAccessors {
        use json::accessor::{ComponentType, Type};
        use json::buffer::Target;
        let floats = |v: &[[f32; 3]]| -> Vec<u8> {
            v.iter().flatten().flat_map(|c| c.to_le_bytes()).collect()
        };
        let lo = mesh.positions.iter().fold([f32::INFINITY; 3], |a, p| {
            std::array::from_fn(|k| a[k].min(p[k]))
        });
        let hi = mesh.positions.iter().fold([f32::NEG_INFINITY; 3], |a, p| {
            std::array::from_fn(|k| a[k].max(p[k]))
        });
        let view = self.add_view(&floats(&mesh.positions), Target::ArrayBuffer);
        let positions = self.add_accessor(
            view,
            mesh.positions.len(),
            ComponentType::F32,
            Type::Vec3,
            Some((lo, hi)),
        );
        let view = self.add_view(&floats(&mesh.normals), Target::ArrayBuffer);
        let normals = self.add_accessor(
            view,
            mesh.normals.len(),
            ComponentType::F32,
            Type::Vec3,
            None,
        );
        let index_bytes: Vec<u8> = mesh
            .triangles
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let view = self.add_view(&index_bytes, Target::ElementArrayBuffer);
        let indices = self.add_accessor(
            view,
            mesh.triangles.len() * 3,
            ComponentType::U32,
            Type::Scalar,
            None,
        );
        MeshAccessors {
            positions,
            normals,
            indices,
        }
    }

    fn add_material(&mut self, albedo: [f32; 3], label: u16) -> json::Index<json::Material> {
        let [r, g, b] = albedo.map(|c| c.clamp(0.0, 1.0));
        self.root.push(json::Material {
            name: Some(format!("label {label}")),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([r, g, b, 1.0]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(1.0),
                ..Default::default()
            },
            ..Default::default()
        })
    }

    fn add_camera(&mut self, camera: &Camera) -> json::Index<json::Node> {
        let k = camera.intrinsics();
        let (w, h) = (k.width as f64, k.height as f64);
        let (type_, perspective, orthographic) = match camera.projection() {
            Projection::Pinhole => (
                json::camera::Type::Perspective,
                Some(json::camera::Perspective {
                    aspect_ratio: Some(((w / k.fx) / (h / k.fy)) as f32),
                    yfov: (2.0 * (h / 2.0 / k.fy).atan()) as f32,
                    zfar: None,
                    znear: crate::raster::NEAR_M,
                    extensions: None,
                    extras: Default::default(),
                }),
                None,
            ),
            Projection::Orthographic => (
                json::camera::Type::Orthographic,
                None,
                Some(json::camera::Orthographic {
                    xmag: (w / 2.0 / k.fx) as f32,
                    ymag: (h / 2.0 / k.fy) as f32,
                    zfar: 100.0,
                    znear: 0.0,
                    extensions: None,
                    extras: Default::default(),
                }),
            ),
        };
        let index = self.root.push(json::Camera {
            name: Some(camera.name().to_string()),
            orthographic,
            perspective,
            type_: Valid(type_),
            extensions: None,
            extras: Default::default(),
        });
        // glTF camera frame (x right, y up, looking down -z) = OpenCV frame turned about x.
        let opencv_from_gltf = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
        let world_from_gltf =
            camera.world_from_camera().to_homogeneous() * opencv_from_gltf.to_homogeneous();
        self.root.push(json::Node {
            camera: Some(index),
            matrix: Some(column_major(&world_from_gltf)),
            name: Some(camera.name().to_string()),
            ..Default::default()
        })
    }

    fn add_lights(&mut self, lighting: &Lighting) -> Vec<json::Index<json::Node>> {
        use json::extensions::scene::khr_lights_punctual as khr;
        let mut lights = Vec::new();
        let mut nodes = Vec::new();
        for (i, light) in lighting.lights.iter().enumerate() {
            let travel = light.direction_world;
            if !(travel.norm().is_finite() && travel.norm() > 0.0) {
                continue;
            }
            // A directional light shines down its node's -z axis.
            let z = -travel.normalize();
            let rotation = kinematics::pose::rotation_with_z_axis(&z);
            let pose = Pose::from_parts(nalgebra::Translation3::identity(), rotation);
            lights.push(khr::Light {
                color: light.colour,
                extensions: None,
                extras: Default::default(),
                intensity: light.intensity,
                name: Some(format!("light {i}")),
                range: None,
                spot: None,
                type_: Valid(khr::Type::Directional),
            });
            nodes.push(self.root.push(json::Node {
                extensions: Some(json::extensions::scene::Node {
                    khr_lights_punctual: Some(khr::KhrLightsPunctual {
                        light: json::Index::new(lights.len() as u32 - 1),
                    }),
                }),
                matrix: Some(column_major(&pose.to_homogeneous())),
                name: Some(format!("light {i}")),
                ..Default::default()
            }));
        }
        if !lights.is_empty() {
            self.root.extensions = Some(json::extensions::root::Root {
                khr_lights_punctual: Some(json::extensions::root::KhrLightsPunctual { lights }),
            });
            self.root
                .extensions_used
                .push("KHR_lights_punctual".to_string());
        }
        nodes
    }

    fn finish(mut self) -> Result<Vec<u8>, ExportError> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        if u32::try_from(self.bin.len()).is_err() {
            return Err(ExportError::TooLarge {
                bytes: self.bin.len(),
            });
        }
        if !self.bin.is_empty() {
            self.root.push(json::Buffer {
                byte_length: USize64::from(self.bin.len()),
                name: None,
                uri: None,
                extensions: None,
                extras: Default::default(),
            });
        }
        let text = json::serialize::to_vec(&self.root)
            .map_err(|e| ExportError::Serialise(e.to_string()))?;
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length: 0,
            },
            json: std::borrow::Cow::Owned(text),
            bin: (!self.bin.is_empty()).then_some(std::borrow::Cow::Owned(self.bin)),
        };
        glb.to_vec()
            .map_err(|e| ExportError::Serialise(e.to_string()))
    }
}

fn column_major(m: &Matrix4<f64>) -> [f32; 16] {
    std::array::from_fn(|i| m[(i % 4, i / 4)] as f32)
}
