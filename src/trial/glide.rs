//! Free-space motion without the physics: while the gripper and its carrier stay farther than
//! a clearance from everything they could touch, a tick of the transit or the approach moves
//! them kinematically (poses set, no physics step), because a step there computes nothing
//! but the motion itself. The first tick that would come within the clearance is stepped,
//! and every tick after it, from the bodies placed where the glide left them (with the
//! gripper's velocity), so every contact, guard and collision is simulated as before.
//!
//! "Could touch" is rapier's own rule: a pair counts if rapier would compute contacts for it
//! (collision groups and active collision types), the carrier's own fixed parts (the
//! pedestal) aside, and never two parts of the gripper. The clearance is measured with
//! parry's exact distance after a cheap bounding-box cull.

use crate::math::{to_pose, Iso};
use crate::scene::{body_type, interacts};
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::parry::query;
use rapier3d::prelude::*;

/// A collider that stays where it is during a glide.
struct Obstacle {
    collider: ColliderHandle,
    body_type: RigidBodyType,
    aabb: Aabb,
}

/// The colliders a glide must keep clear of, with their boxes, for one segment of motion.
pub(super) struct FreeSpace {
    obstacles: Vec<Obstacle>,
    clearance: f32,
    /// The farthest any point of a moving body may travel in one glided tick, m: the clearance
    /// less rapier's contact prediction distance, so that the tick after the last glided one
    /// cannot begin inside a contact's reach unseen. `None`: not enforced (v1).
    max_travel: Option<f32>,
    /// Where each moving body was at the last glided tick (the world's pose before the first).
    last: Vec<(RigidBodyHandle, Pose)>,
}

/// A body that glides and the pose it would have (world).
pub(super) struct Mover {
    pub(super) body: RigidBodyHandle,
    pub(super) pose: Iso,
    /// The part of the machine it belongs to: pairs within one group never count (the
    /// gripper's fingers and palm), pairs across groups do (an arm link and a finger).
    pub(super) group: u8,
}

impl FreeSpace {
    /// Every collider in `world` except those on the `moving` bodies, the sensors and
    /// `excluded` (the carrier's own fixed parts), to be kept `clearance_m` away.
    /// With `bound_travel`, a tick whose bodies would travel farther than the clearance less
    /// the prediction distance is not clear ([`FreeSpace::moves_within_bound`]).
    pub(super) fn new(
        world: &PhysicsWorld,
        moving: &[RigidBodyHandle],
        excluded: &[ColliderHandle],
        clearance_m: f64,
        bound_travel: bool,
    ) -> Self {
        let obstacles = world
            .colliders
            .iter()
            .filter(|(h, c)| !c.is_sensor() && !excluded.contains(h) && c.parent().is_none_or(|b| !moving.contains(&b)))
            .map(|(h, c)| Obstacle { collider: h, body_type: body_type(world, c), aabb: c.compute_aabb() })
            .collect();
        let clearance = clearance_m as f32;
        let max_travel = bound_travel.then(|| clearance - world.integration_parameters.prediction_distance());
        let last = moving.iter().map(|&b| (b, *world.bodies[b].position())).collect();
        FreeSpace { obstacles, clearance, max_travel, last }
    }

    /// Whether no point of a mover travels farther than the bound from its pose at the last
    /// glided tick (always, without a bound); the poses are then kept for the next tick.
    /// A body's point `x` moves by `(t₁ − t₀) + (R₁ − R₀)·x`, at most `|t₁ − t₀| + θ·|x|`.
    pub(super) fn moves_within_bound(&mut self, world: &PhysicsWorld, movers: &[Mover]) -> bool {
        let Some(bound) = self.max_travel else { return true };
        let within = movers.iter().all(|m| {
            let Some((_, before)) = self.last.iter().find(|(b, _)| *b == m.body) else { return true };
            let now = to_pose(&m.pose);
            let turn = now.rotation.angle_between(before.rotation);
            (now.translation - before.translation).length() + turn * body_radius(world, m.body) < bound
        });
        if within {
            for m in movers {
                if let Some(entry) = self.last.iter_mut().find(|(b, _)| *b == m.body) {
                    entry.1 = to_pose(&m.pose);
                }
            }
        }
        within
    }

    /// Whether the `movers`, posed as given, keep the clearance from every obstacle and from
    /// each other's groups, for every pair rapier would compute contacts for.
    pub(super) fn clear(&self, world: &PhysicsWorld, movers: &[Mover]) -> bool {
        let posed: Vec<(&Collider, Pose, Aabb, u8, RigidBodyType)> = movers
            .iter()
            .flat_map(|m| {
                let body = &world.bodies[m.body];
                let pose = to_pose(&m.pose);
                body.colliders().iter().map(move |&c| (c, pose, m.group, body.body_type()))
            })
            .filter_map(|(c, body_pose, group, ty)| {
                let co = world.colliders.get(c).filter(|co| !co.is_sensor())?;
                let pose = co.position_wrt_parent().map_or(body_pose, |rel| body_pose * *rel);
                Some((co, pose, co.shape().compute_aabb(&pose).loosened(self.clearance), group, ty))
            })
            .collect();
        let against_obstacles = posed.iter().all(|(co, pose, aabb, _, ty)| {
            self.obstacles.iter().all(|o| {
                let other = &world.colliders[o.collider];
                !aabb.intersects(&o.aabb) || !interacts(co, *ty, other, o.body_type) || self.apart(co, pose, other, other.position())
            })
        });
        against_obstacles
            && posed.iter().enumerate().all(|(i, (a, pa, ba, ga, ta))| {
                posed[i + 1..]
                    .iter()
                    .all(|(b, pb, bb, gb, tb)| ga == gb || !ba.intersects(bb) || !interacts(a, *ta, b, *tb) || self.apart(a, pa, b, pb))
            })
    }

    /// Whether two posed colliders are at least the clearance apart (an unsupported pair of
    /// shapes counts as near: it is then stepped).
    fn apart(&self, a: &Collider, pa: &Pose, b: &Collider, pb: &Pose) -> bool {
        query::distance(pa, a.shape(), pb, b.shape()).is_ok_and(|d| d.distance >= self.clearance)
    }
}

/// The largest distance of a point of body `handle`'s colliders from the body's origin, m
/// (bounding boxes in the body's frame).
fn body_radius(world: &PhysicsWorld, handle: RigidBodyHandle) -> f32 {
    world.bodies[handle]
        .colliders()
        .iter()
        .filter_map(|&c| world.colliders.get(c))
        .map(|co| {
            let local = co.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY);
            let aabb = co.shape().compute_aabb(&local);
            aabb.center().length() + aabb.half_extents().length()
        })
        .fold(0.0, f32::max)
}
