//! Validation of objects (shapes, motions, physics parameters), surfaces and textures, the
//! table, the floor, the background and the lights.

use super::{Validator, root};
use crate::error::ScenarioError;
use crate::scenario::*;
use crate::schema::*;
use crate::spans::FieldPath;
use crate::trajectory::{Interpolation, RotationTrack, ScalarTrack};
use kinematics::ShapeKind;
use kinematics::mesh::{load_mesh, resolve_mesh_path};
use nalgebra::Vector3;
use std::sync::Arc;

impl Validator<'_, '_> {
    pub(super) fn object(
        &self,
        p: &FieldPath,
        o: &ObjectFile,
    ) -> Result<ObjectSpec, ScenarioError> {
        let name = self.name(&p.key("name"), &o.name, "object")?;
        let shape = self.shape(&p.key("shape"), &o.shape)?;
        let surface = self.surface(p, o.colour_srgb, o.texture.as_ref(), [0.5, 0.5, 0.5])?;
        let dropped = o.motion == ObjectMotionKind::Dropped;
        for (field, given) in [
            ("density_kg_m3", o.density_kg_m3.is_some()),
            ("friction", o.friction.is_some()),
            ("restitution", o.restitution.is_some()),
        ] {
            if given && !dropped {
                return Err(self.invalid(
                    &p.key(field),
                    "(given)",
                    "only dropped objects are simulated: set motion = \"dropped\" or remove it",
                ));
            }
        }
        if o.motion != ObjectMotionKind::Path && !o.waypoints.is_empty() {
            return Err(self.invalid(
                &p.key("waypoint"),
                "(given)",
                "waypoints need motion = \"path\"",
            ));
        }
        let motion = match o.motion {
            ObjectMotionKind::Static | ObjectMotionKind::Dropped => {
                let pose = o.pose.as_ref().ok_or_else(|| {
                    self.invalid(
                        &p.key("pose"),
                        "(missing)",
                        "give pose = { xyz = [x, y, z] } (m), with an optional rotation",
                    )
                })?;
                let pose = self.pose(&p.key("pose"), pose)?;
                if dropped {
                    ObjectMotion::Dropped {
                        initial: pose,
                        density_kg_m3: o
                            .density_kg_m3
                            .map(|d| self.positive(&p.key("density_kg_m3"), d, "kg/m^3"))
                            .transpose()?
                            .unwrap_or(500.0),
                        friction: o
                            .friction
                            .map(|f| {
                                self.in_range(
                                    &p.key("friction"),
                                    f,
                                    0.0,
                                    10.0,
                                    "a friction coefficient",
                                )
                            })
                            .transpose()?
                            .unwrap_or(0.6),
                        restitution: o
                            .restitution
                            .map(|r| {
                                self.in_range(&p.key("restitution"), r, 0.0, 1.0, "a restitution")
                            })
                            .transpose()?
                            .unwrap_or(0.1),
                    }
                } else {
                    ObjectMotion::Static(pose)
                }
            }
            ObjectMotionKind::Path => {
                self.unused(
                    &p.key("pose"),
                    &o.pose,
                    "a path object is placed by its waypoints",
                )?;
                ObjectMotion::Path(Box::new(self.waypoints(&p.key("waypoint"), &o.waypoints)?))
            }
        };
        Ok(ObjectSpec {
            name,
            role: o.role,
            shape,
            surface,
            casts_shadows: o.casts_shadows.unwrap_or(true),
            motion,
        })
    }

    fn waypoints(&self, p: &FieldPath, w: &[WaypointFile]) -> Result<PoseTrack, ScenarioError> {
        if w.len() < 2 {
            return Err(self.invalid(
                p,
                format!("{} waypoint(s)", w.len()),
                "a path needs at least two [[object.waypoint]] entries",
            ));
        }
        let mut times = Vec::with_capacity(w.len());
        let mut xyz: [Vec<f64>; 3] = Default::default();
        let mut rotations = Vec::with_capacity(w.len());
        for (k, wp) in w.iter().enumerate() {
            let wp_path = p.index(k);
            let t = self.in_range(&wp_path.key("t_s"), wp.t_s, 0.0, 1e6, "a time (s)")?;
            if times.last().is_some_and(|&last| t <= last) {
                return Err(self.invalid(
                    &wp_path.key("t_s"),
                    t,
                    "waypoint times must increase strictly",
                ));
            }
            times.push(t);
            let v = self.vector(&wp_path.key("xyz"), wp.xyz)?;
            for c in 0..3 {
                xyz[c].push(v[c]);
            }
            rotations.push(self.rotation(&wp_path, &wp.rotation())?);
        }
        let interpolation = Interpolation::MinimumJerk;
        let [x, y, z] = xyz;
        let rotation =
            RotationTrack::new(times.clone(), rotations, interpolation).map_err(|_| {
                self.invalid(
                    p,
                    "(rotations)",
                    "waypoint rotations must be less than 175 degrees apart",
                )
            })?;
        Ok(PoseTrack {
            position: [
                ScalarTrack::new(times.clone(), x, interpolation),
                ScalarTrack::new(times.clone(), y, interpolation),
                ScalarTrack::new(times, z, interpolation),
            ],
            rotation,
        })
    }

    fn shape(&self, p: &FieldPath, s: &ShapeFile) -> Result<ShapeKind, ScenarioError> {
        let what = match s.kind {
            ShapeType::Box => "box",
            ShapeType::Cylinder => "cylinder",
            ShapeType::Sphere => "sphere",
            ShapeType::Capsule => "capsule",
            ShapeType::Mesh => "mesh",
        };
        let uses = |field: &str| -> bool {
            matches!(
                (s.kind, field),
                (ShapeType::Box, "size")
                    | (
                        ShapeType::Cylinder | ShapeType::Capsule,
                        "radius" | "length"
                    )
                    | (ShapeType::Sphere, "radius")
                    | (ShapeType::Mesh, "path" | "scale")
            )
        };
        for (field, given) in [
            ("size", s.size.is_some()),
            ("radius", s.radius.is_some()),
            ("length", s.length.is_some()),
            ("path", s.path.is_some()),
            ("scale", s.scale.is_some()),
        ] {
            if given && !uses(field) {
                return Err(self.invalid(
                    &p.key(field),
                    "(given)",
                    format!("a {what} does not use {field}"),
                ));
            }
        }
        let need = |field: &str, v: Option<f64>| -> Result<f64, ScenarioError> {
            let v = v.ok_or_else(|| {
                self.invalid(
                    &p.key(field),
                    "(missing)",
                    format!("a {what} needs {field} (m)"),
                )
            })?;
            self.positive(&p.key(field), v, "m")
        };
        Ok(match s.kind {
            ShapeType::Box => {
                let size = s.size.ok_or_else(|| {
                    self.invalid(
                        &p.key("size"),
                        "(missing)",
                        "a box needs size = [x, y, z] (m)",
                    )
                })?;
                for (k, v) in size.iter().enumerate() {
                    self.positive(&p.key("size").index(k), *v, "m")?;
                }
                ShapeKind::Box {
                    half_extents: Vector3::from(size) / 2.0,
                }
            }
            ShapeType::Cylinder => ShapeKind::Cylinder {
                radius: need("radius", s.radius)?,
                length: need("length", s.length)?,
            },
            ShapeType::Capsule => ShapeKind::Capsule {
                radius: need("radius", s.radius)?,
                length: need("length", s.length)?,
            },
            ShapeType::Sphere => ShapeKind::Sphere {
                radius: need("radius", s.radius)?,
            },
            ShapeType::Mesh => {
                let reference = s.path.as_deref().ok_or_else(|| self.invalid(&p.key("path"), "(missing)", "a mesh needs path = \"file.stl\" (STL, OBJ, glTF), relative to the scenario"))?;
                let scale = s.scale.unwrap_or([1.0; 3]);
                for (k, v) in scale.iter().enumerate() {
                    self.positive(&p.key("scale").index(k), *v, "scale factor")?;
                }
                let file = resolve_mesh_path(&self.dir, reference).map_err(|e| {
                    self.invalid(&p.key("path"), format!("\"{reference}\""), e.to_string())
                })?;
                let mesh = load_mesh(&file, scale).map_err(|e| ScenarioError::Mesh {
                    at: self.at(&p.key("path")),
                    field: p.key("path").to_string(),
                    message: e.to_string(),
                })?;
                ShapeKind::Mesh(Arc::new(mesh))
            }
        })
    }

    fn surface(
        &self,
        p: &FieldPath,
        colour: Option<[f64; 3]>,
        texture: Option<&TextureFile>,
        default: [f64; 3],
    ) -> Result<SurfaceSpec, ScenarioError> {
        let colour_default = if texture.is_some() { [1.0; 3] } else { default };
        Ok(SurfaceSpec {
            colour_srgb: self.colour(&p.key("colour_srgb"), colour, colour_default)?,
            texture: texture
                .map(|t| self.texture(&p.key("texture"), t))
                .transpose()?,
        })
    }

    fn texture(&self, p: &FieldPath, t: &TextureFile) -> Result<TextureSpec, ScenarioError> {
        let kind = match t.kind {
            TextureType::Checker => TextureKind::Checker,
            TextureType::Noise => TextureKind::Noise,
            TextureType::Wood => TextureKind::Wood,
        };
        let colours =
            match (kind, t.colours_srgb) {
                (TextureKind::Wood, Some(_)) => {
                    return Err(self.invalid(
                        &p.key("colours_srgb"),
                        "(given)",
                        "wood has fixed colours; remove colours_srgb or use checker/noise",
                    ));
                }
                (TextureKind::Wood, None) => None,
                (_, None) => return Err(self.invalid(
                    &p.key("colours_srgb"),
                    "(missing)",
                    "give the pattern's two colours, colours_srgb = [[r, g, b], [r, g, b]] (0..1)",
                )),
                (_, Some([a, b])) => Some([
                    self.colour(&p.key("colours_srgb").index(0), Some(a), a)?,
                    self.colour(&p.key("colours_srgb").index(1), Some(b), b)?,
                ]),
            };
        Ok(TextureSpec {
            kind,
            colours_srgb: colours,
            cell_m: self.positive(&p.key("cell_m"), t.cell_m, "m")?,
        })
    }

    pub(super) fn table(&self, t: &TableFile) -> Result<TableSpec, ScenarioError> {
        let p = root().key("table");
        let size = [
            self.positive(&p.key("size").index(0), t.size[0], "m")?,
            self.positive(&p.key("size").index(1), t.size[1], "m")?,
        ];
        let centre = t.centre.unwrap_or([0.0; 2]);
        for (k, c) in centre.iter().enumerate() {
            self.finite(&p.key("centre").index(k), *c)?;
        }
        Ok(TableSpec {
            top_z: self.finite(&p.key("top_z"), t.top_z)?,
            size,
            centre,
            thickness: self.positive(&p.key("thickness"), t.thickness.unwrap_or(0.04), "m")?,
            surface: self.surface(&p, t.colour_srgb, t.texture.as_ref(), [0.55, 0.42, 0.30])?,
        })
    }

    pub(super) fn floor(&self, f: &FloorFile) -> Result<FloorSpec, ScenarioError> {
        let p = root().key("floor");
        Ok(FloorSpec {
            z: self.finite(&p.key("z"), f.z)?,
            size: self.positive(&p.key("size"), f.size.unwrap_or(6.0), "m")?,
            surface: self.surface(&p, f.colour_srgb, f.texture.as_ref(), [0.35, 0.35, 0.37])?,
        })
    }

    pub(super) fn background(
        &self,
        b: Option<&BackgroundFile>,
    ) -> Result<BackgroundSpec, ScenarioError> {
        let p = root().key("background");
        let default = [0.08, 0.08, 0.09];
        match b {
            None => Ok(BackgroundSpec {
                surface: SurfaceSpec {
                    colour_srgb: default,
                    texture: None,
                },
            }),
            Some(b) => Ok(BackgroundSpec {
                surface: self.surface(&p, b.colour_srgb, b.texture.as_ref(), default)?,
            }),
        }
    }

    pub(super) fn light(&self, p: &FieldPath, l: &LightFile) -> Result<LightSpec, ScenarioError> {
        let d = self.direction(&p.key("direction"), l.direction)?;
        Ok(LightSpec {
            direction_world: [d.x, d.y, d.z],
            intensity: l
                .intensity
                .map(|i| self.in_range(&p.key("intensity"), i, 0.0, 10.0, "a light intensity"))
                .transpose()?
                .unwrap_or(1.0),
            colour_srgb: self.colour(&p.key("colour_srgb"), l.colour_srgb, [1.0; 3])?,
            shadows: l.shadows.unwrap_or(true),
        })
    }
}
