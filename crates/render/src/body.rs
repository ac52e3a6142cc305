//! The render meshes of an articulated body and its per-frame instances.
//!
//! [`BodyMeshes::new`] tessellates every visual shape of a model once; the meshes are shared
//! (`Arc`) by every instance list built from them, so a tracker can render thousands of
//! hypotheses without re-tessellating. Link i is labelled `LINK_LABEL_BASE + i`.

use crate::mesh::{RenderMesh, Tessellation, tessellate};
use crate::scene::{Instance, Surface, link_label};
use kinematics::{Model, Pose, Poses};
use std::sync::Arc;

/// Albedo of shapes whose material index is missing from the model's table.
const FALLBACK_ALBEDO: [f32; 3] = [0.5, 0.5, 0.5];

/// One tessellated visual shape of a link.
#[derive(Clone, Debug)]
pub struct LinkShapeMesh {
    /// Index of the link in the model.
    pub link: usize,
    /// The tessellated shape, in its shape frame.
    pub mesh: Arc<RenderMesh>,
    /// Placement of the shape frame on the link.
    pub link_from_mesh: Pose,
    /// Linear albedo from the shape's material.
    pub albedo: [f32; 3],
}

/// Tessellated visual shapes of every link of a model.
#[derive(Clone, Debug)]
pub struct BodyMeshes {
    shapes: Vec<LinkShapeMesh>,
    link_count: usize,
}

impl BodyMeshes {
    /// Tessellates every visual shape of `model` with `quality`.
    pub fn new(model: &Model, quality: &Tessellation) -> Self {
        let materials = model.materials();
        let shapes = model
            .links()
            .iter()
            .enumerate()
            .flat_map(|(link, l)| {
                l.visuals.iter().map(move |shape| LinkShapeMesh {
                    link,
                    mesh: Arc::new(tessellate(&shape.kind, quality)),
                    link_from_mesh: shape.link_from_shape,
                    albedo: materials
                        .get(usize::from(shape.material.0))
                        .map_or(FALLBACK_ALBEDO, |m| m.albedo),
                })
            })
            .collect();
        Self {
            shapes,
            link_count: model.links().len(),
        }
    }

    /// The tessellated shapes, link by link.
    pub fn shapes(&self) -> &[LinkShapeMesh] {
        &self.shapes
    }

    /// Total number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.shapes.iter().map(|s| s.mesh.triangle_count()).sum()
    }

    /// Appends one instance per visual shape, placed by the per-link world poses `poses`
    /// (from `model.forward`). `model` must be the model these meshes were built from; links
    /// beyond its link count are skipped.
    pub fn instances(&self, model: &Model, poses: &Poses, out: &mut Vec<Instance>) {
        let links = model.links().len().min(self.link_count);
        let world_from_link = poses.all();
        out.extend(
            self.shapes
                .iter()
                .filter(|s| s.link < links && s.link < world_from_link.len())
                .map(|s| Instance {
                    label: link_label(s.link),
                    mesh: Arc::clone(&s.mesh),
                    world_from_mesh: world_from_link[s.link] * s.link_from_mesh,
                    surface: Surface::plain(s.albedo),
                    casts_shadows: true,
                }),
        );
    }
}
