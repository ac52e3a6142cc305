//! Object motion: static objects, objects on waypoint paths, and objects dropped and
//! simulated with rapier3d until they settle on the table or floor.
//!
//! The simulation runs single-threaded with a fixed step (an integer number of steps per
//! frame, at least `physics.steps_per_second`) from `-physics.pre_roll_s` to the last frame,
//! and rapier3d is built with `enhanced-determinism`: the same scenario gives the same
//! trajectories bit for bit, on any thread count and platform. Path objects are kinematic
//! bodies (they push dropped objects, nothing pushes them); static objects, the table (a
//! box) and the floor (a slab) are fixed. The body itself does not take part: a
//! dropped object that would land on it is refused by the plausibility check.

use crate::collision::{floor_slab, from_glam, parry_shape, to_glam, vec3};
use crate::error::ScenarioError;
use crate::scenario::{ObjectMotion, ObjectSpec, Scenario};
use kinematics::{Pose, ShapeKind};
use nalgebra::Vector3;
use rapier3d::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle};

/// Objects farther than this from the origin have fallen out of the scene (m).
const WORLD_RADIUS_M: f64 = 50.0;

/// world_from_object of every object at every frame: `[frame][object]`.
pub(crate) fn object_poses(scenario: &Scenario) -> Result<Vec<Vec<Pose>>, ScenarioError> {
    let frames = scenario.frames;
    let times: Vec<f64> = (0..frames).map(|k| scenario.time_of(k)).collect();
    let needs_physics = scenario
        .objects
        .iter()
        .any(|o| matches!(o.motion, ObjectMotion::Dropped { .. }));
    if !needs_physics {
        return Ok(times
            .iter()
            .map(|&t| {
                scenario
                    .objects
                    .iter()
                    .map(|o| kinematic_pose(o, t))
                    .collect()
            })
            .collect());
    }
    simulate_drops(scenario, &times)
}

/// The pose of a static or path object at `t` (a dropped object's release pose).
fn kinematic_pose(object: &ObjectSpec, t: f64) -> Pose {
    match &object.motion {
        ObjectMotion::Static(p) => *p,
        ObjectMotion::Path(track) => track.pose_at(t),
        ObjectMotion::Dropped { initial, .. } => *initial,
    }
}

enum Handle {
    Fixed,
    Path(RigidBodyHandle),
    Dynamic(RigidBodyHandle),
}

fn simulate_drops(scenario: &Scenario, times: &[f64]) -> Result<Vec<Vec<Pose>>, ScenarioError> {
    let spec = &scenario.physics;
    let steps_per_frame = (spec.steps_per_second / scenario.frame_rate_hz)
        .ceil()
        .max(1.0);
    let dt = 1.0 / (scenario.frame_rate_hz * steps_per_frame);
    let pre_roll_steps = (spec.pre_roll_s / dt).round() as u64;
    let start_t = -(pre_roll_steps as f64) * dt;

    let mut world = PhysicsWorld::new();
    world.gravity = vec3(&Vector3::from(spec.gravity));
    world.integration_parameters.dt = dt as f32;
    add_environment(&mut world, scenario);
    let mut handles = Vec::with_capacity(scenario.objects.len());
    for object in &scenario.objects {
        handles.push(add_object(&mut world, object, start_t, scenario)?);
    }

    let mut out = Vec::with_capacity(times.len());
    let mut step: u64 = 0;
    let frame_steps = steps_per_frame as u64;
    for (frame, &time_s) in times.iter().enumerate() {
        // Step until the simulated time reaches this frame's time.
        let target_step = pre_roll_steps + frame as u64 * frame_steps;
        while step < target_step {
            let t_next = start_t + (step + 1) as f64 * dt;
            for (object, handle) in scenario.objects.iter().zip(&handles) {
                if let (Handle::Path(h), ObjectMotion::Path(track)) = (handle, &object.motion)
                    && let Some(body) = world.bodies.get_mut(*h)
                {
                    body.set_next_kinematic_position(to_glam(&track.pose_at(t_next)));
                }
            }
            world.step();
            step += 1;
        }
        let mut poses = Vec::with_capacity(handles.len());
        for (object, handle) in scenario.objects.iter().zip(&handles) {
            let pose = match handle {
                Handle::Fixed => kinematic_pose(object, time_s),
                Handle::Path(h) | Handle::Dynamic(h) => {
                    let body = world.bodies.get(*h).ok_or_else(|| ScenarioError::Physics {
                        file: scenario.path.clone(),
                        message: format!("object \"{}\" lost its rigid body", object.name),
                    })?;
                    from_glam(body.position())
                }
            };
            check_in_world(scenario, object, frame, &pose)?;
            poses.push(pose);
        }
        out.push(poses);
    }
    Ok(out)
}

fn check_in_world(
    scenario: &Scenario,
    object: &ObjectSpec,
    frame: usize,
    pose: &Pose,
) -> Result<(), ScenarioError> {
    let p = pose.translation.vector;
    if !(p.iter().all(|c| c.is_finite()) && p.norm() < WORLD_RADIUS_M) {
        return Err(ScenarioError::Physics {
            file: scenario.path.clone(),
            message: format!(
                "object \"{}\" left the scene by frame {frame} (at {:?} m); put a table or floor under it and check physics.gravity",
                object.name,
                p.as_slice()
            ),
        });
    }
    Ok(())
}

fn add_environment(world: &mut PhysicsWorld, scenario: &Scenario) {
    if let Some(table) = &scenario.table {
        let (world_from_box, half) = table.world_from_box();
        let collider = ColliderBuilder::cuboid(half.x as f32, half.y as f32, half.z as f32)
            .position(to_glam(&world_from_box))
            .friction(0.7);
        world.insert_collider(collider, None);
    }
    if let Some(floor) = &scenario.floor {
        let (slab, world_from_slab) = floor_slab(floor.z);
        let collider = ColliderBuilder::new(slab)
            .position(to_glam(&world_from_slab))
            .friction(0.7);
        world.insert_collider(collider, None);
    }
}

fn add_object(
    world: &mut PhysicsWorld,
    object: &ObjectSpec,
    start_t: f64,
    scenario: &Scenario,
) -> Result<Handle, ScenarioError> {
    let (shape, shape_from_parry) = parry_shape(&object.shape).ok_or_else(|| ScenarioError::Physics {
        file: scenario.path.clone(),
        message: format!(
            "object \"{}\": its mesh has no volume (a convex hull cannot be built); use a closed mesh",
            object.name
        ),
    })?;
    let collider = ColliderBuilder::new(shape).position(to_glam(&shape_from_parry));
    Ok(match &object.motion {
        ObjectMotion::Static(pose) => {
            world.insert(RigidBodyBuilder::fixed().pose(to_glam(pose)), collider);
            Handle::Fixed
        }
        ObjectMotion::Path(track) => {
            let (h, _) = world.insert(
                RigidBodyBuilder::kinematic_position_based().pose(to_glam(&track.pose_at(start_t))),
                collider,
            );
            Handle::Path(h)
        }
        ObjectMotion::Dropped {
            initial,
            density_kg_m3,
            friction,
            restitution,
        } => {
            let collider = collider
                .density(*density_kg_m3 as f32)
                .friction(*friction as f32)
                .restitution(*restitution as f32);
            let (h, _) = world.insert(
                RigidBodyBuilder::dynamic()
                    .pose(to_glam(initial))
                    .ccd_enabled(is_small(&object.shape)),
                collider,
            );
            Handle::Dynamic(h)
        }
    })
}

/// Small objects get continuous collision detection so that they cannot tunnel through a
/// thin table in one step.
fn is_small(shape: &ShapeKind) -> bool {
    shape.bounding_radius() < 0.05
}
