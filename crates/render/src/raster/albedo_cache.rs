//! Per-pixel albedo of textured instances that do not move relative to the camera.
//!
//! Procedural textures cost more per pixel than the rest of shading. In generated datasets the
//! camera, the table and the background objects usually stay still while the body moves, so
//! the textured albedo a static instance shows at a pixel is the same every frame: the same
//! triangle wins the pixel whenever the instance does, at the same depth. The renderer keeps
//! the albedo of each pixel of up to [`MAX_ENTRIES`] textured instances, keyed by the mesh,
//! the texture, the albedo and the exact bits of the mesh-to-camera transform and intrinsics,
//! and fills it lazily as pixels are shaded. A cached value is bit-identical to a recomputed
//! one, so caching never changes the output.

use super::view::{Affine, View};
use crate::mesh::RenderMesh;
use crate::scene::{Instance, Texture};
use std::sync::{Arc, Weak};

/// Textured instances whose albedo is cached at most.
pub const MAX_ENTRIES: usize = 8;

struct Entry {
    mesh: Weak<RenderMesh>,
    texture: Weak<Texture>,
    /// Bits of the mesh_from_camera matrix, the albedo, the intrinsics and the image size.
    key: Vec<u32>,
    values: Vec<[f32; 3]>,
    filled: Vec<bool>,
    last_used: u64,
}

/// The cache (kept by the renderer across frames).
#[derive(Default)]
pub struct AlbedoCache {
    entries: Vec<Entry>,
    frame: u64,
}

/// The rows of one tile of one cache entry.
pub struct CacheRows<'a> {
    pub values: &'a mut [[f32; 3]],
    pub filled: &'a mut [bool],
}

impl AlbedoCache {
    /// The cache entry of every instance (`None` for untextured ones and beyond
    /// [`MAX_ENTRIES`]), creating or resetting entries as needed. `mesh_from_camera[k]` is
    /// instance k's camera-to-mesh transform.
    pub fn assign(
        &mut self,
        view: &View,
        instances: &[Instance],
        mesh_from_camera: &[Affine],
    ) -> Vec<Option<usize>> {
        self.frame += 1;
        let pixels = view.width * view.height;
        let mut slots = Vec::with_capacity(instances.len());
        for (inst, transform) in instances.iter().zip(mesh_from_camera) {
            let Some(texture) = &inst.surface.texture else {
                slots.push(None);
                continue;
            };
            let key = entry_key(view, inst, transform);
            let found = self.entries.iter().position(|e| {
                e.key == key
                    && e.mesh
                        .upgrade()
                        .is_some_and(|m| Arc::ptr_eq(&m, &inst.mesh))
                    && e.texture
                        .upgrade()
                        .is_some_and(|t| Arc::ptr_eq(&t, texture))
            });
            let slot = match found {
                Some(i) if self.entries[i].last_used != self.frame => Some(i),
                // The same instance twice in one scene shares nothing (rare; keep it simple).
                Some(_) => None,
                None => self.replace_stale(inst, texture, key, pixels),
            };
            if let Some(i) = slot {
                self.entries[i].last_used = self.frame;
            }
            slots.push(slot);
        }
        slots
    }

    /// A fresh entry in a new slot or in the least recently used one not used this frame.
    fn replace_stale(
        &mut self,
        inst: &Instance,
        texture: &Arc<Texture>,
        key: Vec<u32>,
        pixels: usize,
    ) -> Option<usize> {
        let index = if self.entries.len() < MAX_ENTRIES {
            self.entries.push(Entry {
                mesh: Weak::new(),
                texture: Weak::new(),
                key: Vec::new(),
                values: Vec::new(),
                filled: Vec::new(),
                last_used: 0,
            });
            self.entries.len() - 1
        } else {
            let (i, e) = self
                .entries
                .iter()
                .enumerate()
                .min_by_key(|(_, e)| e.last_used)?;
            if e.last_used == self.frame {
                return None;
            }
            i
        };
        let e = &mut self.entries[index];
        e.mesh = Arc::downgrade(&inst.mesh);
        e.texture = Arc::downgrade(texture);
        e.key = key;
        e.values.clear();
        e.values.resize(pixels, [0.0; 3]);
        e.filled.clear();
        e.filled.resize(pixels, false);
        Some(index)
    }

    /// Per tile (of `band` pixels), the rows of every entry, in entry order (empty rows for
    /// entries not used in the current frame, which may have another image size).
    pub fn tiles(&mut self, band: usize, tiles: usize) -> Vec<Vec<CacheRows<'_>>> {
        let mut per_tile: Vec<Vec<CacheRows>> = (0..tiles).map(|_| Vec::new()).collect();
        for e in &mut self.entries {
            let current = e.last_used == self.frame;
            let mut chunks = e.values.chunks_mut(band).zip(e.filled.chunks_mut(band));
            for rows in &mut per_tile {
                let (values, filled) = match chunks.next() {
                    Some(chunk) if current => chunk,
                    _ => (&mut [][..], &mut [][..]),
                };
                rows.push(CacheRows { values, filled });
            }
        }
        per_tile
    }
}

fn entry_key(view: &View, inst: &Instance, mesh_from_camera: &Affine) -> Vec<u32> {
    mesh_from_camera
        .m
        .iter()
        .flatten()
        .chain(&inst.surface.albedo)
        .chain(&[view.fx, view.fy, view.cx, view.cy])
        .map(|v| v.to_bits())
        .chain([
            view.width as u32,
            view.height as u32,
            u32::from(view.orthographic),
        ])
        .collect()
}
