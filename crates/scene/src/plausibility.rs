//! Physical plausibility of the ground truth, checked with parry3d when a scenario loads.
//!
//! At every frame:
//! - every state parameter lies within its limits;
//! - no two links of the body inter-penetrate (fingers with fingers, fingers with the palm,
//!   arm links with each other), except pairs *directly connected* by a joint. Links without
//!   collision shapes (DH dummy links between the two axes of a 2-DOF joint) are transparent
//!   here: a finger's first phalanx and the palm, joined through a dummy, count as directly
//!   connected. Pairs listed in `plausibility.allowed_contacts` are skipped;
//! - no object (occluder or distractor) penetrates a link;
//! - no link penetrates the table or the floor.
//!
//! Contacts up to `plausibility.tolerance_mm` deep are accepted (touching is fine; the
//! primitive link shapes are approximations of real fingers). A violation is refused with
//! the frame, the two shapes and the penetration depth.

use crate::collision::{floor_slab, parry_shape, to_glam};
use crate::error::{Collider, Penetration, ScenarioError};
use crate::scenario::Scenario;
use crate::truth::SceneSequence;
use kinematics::{LinkId, Model, Pose};
use parry3d::shape::SharedShape;

/// What the check looked at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlausibilityReport {
    /// Frames checked.
    pub frames: usize,
    /// Link-link pairs checked per frame (after removing connected and allowed pairs).
    pub link_pairs: usize,
    /// Shape-shape contact queries run in total (after bounding-sphere culling).
    pub contact_queries: usize,
}

/// One convex piece of something that must not be penetrated.
struct Piece {
    /// Who owns it (for messages and pair filtering).
    owner: Collider,
    /// Link index, for link pieces.
    link: Option<usize>,
    shape: SharedShape,
    /// owner_from_parry (link frame, object frame, or world for the environment).
    owner_from_parry: Pose,
    /// Bounding radius about the parry shape's origin (infinite for the floor).
    radius: f64,
}

/// Checks `sequence` (simulated from `scenario`); the first violation is an error.
pub fn check_plausibility(
    scenario: &Scenario,
    sequence: &SceneSequence,
) -> Result<PlausibilityReport, ScenarioError> {
    let model = &scenario.model;
    let tolerance = scenario.plausibility.tolerance_m;
    let links = link_pieces(model, scenario)?;
    let objects = object_pieces(scenario)?;
    let environment = environment_pieces(scenario);
    let allowed = |a: &Collider, b: &Collider| {
        let (na, nb) = (owner_name(a), owner_name(b));
        scenario
            .plausibility
            .allowed_contacts
            .iter()
            .any(|[x, y]| (x == na && y == nb) || (x == nb && y == na))
    };
    let parents = effective_parents(model);
    let link_pairs: Vec<(usize, usize)> = (0..links.len())
        .flat_map(|i| (i + 1..links.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| {
            let (a, b) = (links[i].link, links[j].link);
            match (a, b) {
                (Some(a), Some(b)) => {
                    a != b
                        && parents[a] != Some(b)
                        && parents[b] != Some(a)
                        && !allowed(&links[i].owner, &links[j].owner)
                }
                _ => false,
            }
        })
        .collect();
    let mut queries = 0;
    for truth in &sequence.frames {
        let fail = |first: &Piece, second: &Piece, depth_m: f64| {
            ScenarioError::Penetration(Box::new(Penetration {
                file: scenario.path.clone(),
                frame: truth.frame,
                time_s: truth.time_s,
                first: first.owner.clone(),
                second: second.owner.clone(),
                depth_mm: depth_m * 1e3,
                tolerance_mm: tolerance * 1e3,
            }))
        };
        if let Some(v) = model.layout().violations(&truth.state, 1e-9).first() {
            return Err(ScenarioError::JointLimit {
                file: scenario.path.clone(),
                frame: truth.frame,
                time_s: truth.time_s,
                param: v.name.clone(),
                value: v.value,
                lower: v.lower,
                upper: v.upper,
            });
        }
        let link_world: Vec<Pose> = links
            .iter()
            .map(|p| truth.world_from_link[p.link.unwrap_or(0)] * p.owner_from_parry)
            .collect();
        for &(i, j) in &link_pairs {
            if let Some(depth) = penetration(
                &links[i],
                &link_world[i],
                &links[j],
                &link_world[j],
                &mut queries,
            ) && depth > tolerance
            {
                return Err(fail(&links[i], &links[j], depth));
            }
        }
        let object_world: Vec<Pose> = objects
            .iter()
            .map(|(k, p)| truth.world_from_object[*k] * p.owner_from_parry)
            .collect();
        let others = objects
            .iter()
            .map(|(_, p)| p)
            .zip(&object_world)
            .chain(environment.iter().map(|p| (p, &p.owner_from_parry)));
        for (other, other_world) in others {
            for (piece, world) in links.iter().zip(&link_world) {
                if allowed(&piece.owner, &other.owner) {
                    continue;
                }
                if let Some(depth) = penetration(piece, world, other, other_world, &mut queries)
                    && depth > tolerance
                {
                    return Err(fail(piece, other, depth));
                }
            }
        }
    }
    Ok(PlausibilityReport {
        frames: sequence.frames.len(),
        link_pairs: link_pairs.len(),
        contact_queries: queries,
    })
}

/// Used by [`Scenario::load`].
pub(crate) fn check(scenario: &Scenario, sequence: &SceneSequence) -> Result<(), ScenarioError> {
    check_plausibility(scenario, sequence).map(|_| ())
}

/// Penetration depth (m, positive) of two pieces placed in the world, `None` when they are
/// apart (by bounding spheres or by the exact query).
fn penetration(a: &Piece, wa: &Pose, b: &Piece, wb: &Pose, queries: &mut usize) -> Option<f64> {
    let gap = (wa.translation.vector - wb.translation.vector).norm() - a.radius - b.radius;
    if gap > 1e-4 {
        return None;
    }
    *queries += 1;
    let contact = parry3d::query::contact(
        &to_glam(wa),
        a.shape.as_ref(),
        &to_glam(wb),
        b.shape.as_ref(),
        0.0,
    )
    .ok()
    .flatten()?;
    (contact.dist < 0.0).then(|| -f64::from(contact.dist))
}

fn owner_name(c: &Collider) -> &str {
    match c {
        Collider::Link { link, .. } => link,
        Collider::Object { name } => name,
        Collider::Table => "table",
        Collider::Floor => "floor",
    }
}

/// Each link's nearest ancestor link that has collision shapes (shape-less links are
/// transparent).
fn effective_parents(model: &Model) -> Vec<Option<usize>> {
    let has_shapes = |l: usize| !model.links()[l].collisions.is_empty();
    (0..model.links().len())
        .map(|l| {
            let mut cur = l;
            loop {
                let joint = model.link(LinkId(cur)).parent_joint?;
                let parent = model.joint(joint).parent.0;
                if has_shapes(parent) {
                    return Some(parent);
                }
                cur = parent;
            }
        })
        .collect()
}

fn no_hull(scenario: &Scenario, owner: &Collider) -> ScenarioError {
    ScenarioError::Physics {
        file: scenario.path.clone(),
        message: format!("{owner}: its mesh has no volume (no convex hull); use a closed mesh"),
    }
}

fn link_pieces(model: &Model, scenario: &Scenario) -> Result<Vec<Piece>, ScenarioError> {
    let mut out = Vec::new();
    for (l, link) in model.links().iter().enumerate() {
        for (s, shape) in link.collisions.iter().enumerate() {
            let owner = Collider::Link {
                link: link.name.clone(),
                shape: s,
                kind: shape.kind.type_name(),
            };
            let (parry, shape_from_parry) =
                parry_shape(&shape.kind).ok_or_else(|| no_hull(scenario, &owner))?;
            out.push(Piece {
                owner,
                link: Some(l),
                radius: bounding_radius(&parry),
                shape: parry,
                owner_from_parry: shape.link_from_shape * shape_from_parry,
            });
        }
    }
    Ok(out)
}

fn object_pieces(scenario: &Scenario) -> Result<Vec<(usize, Piece)>, ScenarioError> {
    scenario
        .objects
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let owner = Collider::Object {
                name: o.name.clone(),
            };
            let (parry, object_from_parry) =
                parry_shape(&o.shape).ok_or_else(|| no_hull(scenario, &owner))?;
            Ok((
                k,
                Piece {
                    owner,
                    link: None,
                    radius: bounding_radius(&parry),
                    shape: parry,
                    owner_from_parry: object_from_parry,
                },
            ))
        })
        .collect()
}

fn environment_pieces(scenario: &Scenario) -> Vec<Piece> {
    let mut out = Vec::new();
    if let Some(table) = &scenario.table {
        let (world_from_box, half) = table.world_from_box();
        let shape = SharedShape::cuboid(half.x as f32, half.y as f32, half.z as f32);
        out.push(Piece {
            owner: Collider::Table,
            link: None,
            radius: half.norm(),
            shape,
            owner_from_parry: world_from_box,
        });
    }
    if let Some(floor) = &scenario.floor {
        let (shape, world_from_slab) = floor_slab(floor.z);
        out.push(Piece {
            owner: Collider::Floor,
            link: None,
            radius: f64::INFINITY,
            shape,
            owner_from_parry: world_from_slab,
        });
    }
    out
}

/// Radius of a ball about the parry shape's origin that contains it.
fn bounding_radius(shape: &SharedShape) -> f64 {
    let aabb = shape.compute_local_aabb();
    let corner = aabb.mins.abs().max(aabb.maxs.abs());
    f64::from(corner.length())
}
