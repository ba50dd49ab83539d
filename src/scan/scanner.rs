//! The scanner head, its sweep and the ray casts.

use super::range::RangeImage;
use crate::error::{Error, Result};
use crate::math::{to_vector, Iso};
use crate::robot::Puma560;
use crate::scene::spec::{ArmSpec, ScannerSpec};
use crate::scene::HIDDEN_FROM_SCANNER;
use crate::seed::ExpRng;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::prelude::*;

/// A range image and where the scanner was.
#[derive(Debug, Clone)]
pub struct ScanResult {
    /// The raw range image (heights on the sweep grid, world frame).
    pub image: RangeImage,
    /// The scanner head's pose at the first stripe (scanner → world), from the arm's FK.
    pub head_to_world_first: Iso,
    /// Rays cast (laser and camera).
    pub rays: usize,
    /// Samples the camera could not see (triangulation shadows).
    pub shadowed: usize,
}

/// The scanner head pose over world point (x, y) at `height` above the table: looking down,
/// stripe along world x, sweep along world y.
fn head_pose(x: f64, y: f64, height: f64) -> Iso {
    Iso::from_parts(Translation3::new(x, y, height), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
}

/// Sweeps the scanner carried by the arm of `arm_spec` over the scene in `world` (which must
/// have been stepped or had its collision detection refreshed since its last change, e.g. by
/// [`crate::scene::Scene::settle`]), with the colliders in `hidden` ignored (the gripper).
/// Noise comes from `rng`.
///
/// **What it sees:** every collider in the world (sensors included) except those in `hidden`
/// and those whose `user_data` has the [`HIDDEN_FROM_SCANNER`] bit. In a [`crate::scene::Scene`]
/// that is the table, the pad and the object's true surface: a primitive's own collider, or a
/// mesh object's triangle mesh ([`crate::scene::Scene::object_visual`]) rather than its convex
/// hulls, which fill concavities such as the spool's between its end caps.
pub fn scan(
    world: &PhysicsWorld,
    arm_spec: &ArmSpec,
    spec: &ScannerSpec,
    hidden: &[ColliderHandle],
    rng: &mut ExpRng,
) -> Result<ScanResult> {
    let arm = Puma560::new().base(Iso::from_parts(
        Translation3::new(arm_spec.base_xyz_m[0], arm_spec.base_xyz_m[1], arm_spec.base_xyz_m[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), arm_spec.base_yaw_deg.to_radians()),
    ));
    let n_x = (2.0 * spec.half_window_m[0] / spec.resolution_m).round() as usize + 1;
    let n_y = (2.0 * spec.half_window_m[1] / spec.resolution_m).round() as usize + 1;
    let mut image = RangeImage::new(n_x, n_y, spec.resolution_m, [-spec.half_window_m[0], -spec.half_window_m[1]]);
    let query = Visible::of(world, hidden);
    let mut q = arm_spec.home_deg.map(f64::to_radians);
    let (mut rays, mut shadowed) = (0usize, 0usize);
    let mut first = None;
    for iy in 0..n_y {
        let y = -spec.half_window_m[1] + iy as f64 * spec.resolution_m;
        let head = head_pose(0.0, y, spec.height_m);
        // The perceptual arm carries the head: its pose comes from the arm's kinematics.
        q = arm.nearest_solution(&arm.to_base(&head), &q).ok_or_else(|| Error::InvalidParam {
            name: "scanner sweep".into(),
            value: format!("head at y = {y:.3} m, {:.3} m above the table", spec.height_m),
            expected: "a pose the perceptual arm can reach (move its base or lower the sweep)".into(),
        })?;
        let head = arm.world_pose(&q);
        first.get_or_insert(head);
        let laser = head.translation.vector;
        let camera = head * Point3::new(0.0, spec.baseline_m, 0.0);
        let fan = query.fan(&laser, y);
        for ix in 0..n_x {
            let x = -spec.half_window_m[0] + ix as f64 * spec.resolution_m;
            let target = Vector3::new(x, y, 0.0);
            let dir = (target - laser).normalize();
            rays += 1;
            let Some(toi) = query.cast_laser(&Ray::new(to_vector(&laser), to_vector(&dir)), &fan, x) else { continue };
            let hit = laser + dir * f64::from(toi);
            // The camera must see the lit point: nothing between it and the point.
            let to_hit = hit - camera.coords;
            let dist = to_hit.norm();
            rays += 1;
            let seen = !query.blocked(&Ray::new(to_vector(&camera.coords), to_vector(&(to_hit / dist))), (dist - 1e-4) as f32);
            if !seen {
                shadowed += 1;
                continue;
            }
            if rng.random::<f64>() < spec.dropout {
                continue;
            }
            let point = if rng.random::<f64>() < spec.outliers {
                // A spurious return is a wrong range along the laser ray, as triangulation
                // measures it: the point where the ray passes the drawn height.
                let z: f64 = rng.random_range(0.0..spec.outlier_max_height_m);
                laser + dir * ((z - laser.z) / dir.z)
            } else {
                let z = hit.z + spec.range_noise_m * rng.sample::<f64, _>(StandardNormal);
                Point3::new(hit.x, hit.y, z).coords
            };
            image.set(ix, iy, Point3::from(point));
        }
    }
    Ok(ScanResult { image, head_to_world_first: first.unwrap_or_else(Iso::identity), rays, shadowed })
}

/// What the scanner sees: every enabled collider of the world but the `hidden` ones and those
/// marked [`HIDDEN_FROM_SCANNER`] (sensors included), each with its world bounding box.
///
/// A scene on the pad has three or four such colliders (the table, the pad, the object's
/// surface), so a ray is cast on each shape directly rather than through rapier's query
/// pipeline and its tree, and only where it can change the answer: the same hits, at a
/// fraction of the cost. The boxes are visited from the highest top down. A downward ray
/// cannot enter a box before it has come down to the box's top, so once a hit is nearer than
/// that, no lower box can hold a nearer one: a laser ray over the pad is cast on the pad
/// alone (the table lies beyond its hit), and on the object only inside the object box's
/// shadow from the laser ([`Visible::fan`]). A camera ray, which only asks whether anything lies before the lit point,
/// is tested only on the boxes whose top lies above the point where it stops (the object's,
/// and the pad's for a table point beside the pad), and cast only where it enters one.
struct Visible<'a> {
    /// Each visible collider with its slackened world box, the highest top first.
    colliders: Vec<(&'a Collider, Aabb)>,
}

/// Slack on the boxes, m: far above the rounding of a time of impact or a height in f32 at
/// scanner distances (below a micrometre), below the scanner's geometry (the camera ray stops
/// 0.1 mm before the lit point, so it does not reach the top of the box it ends on). The
/// boxes only save work: a ray that grazes one is cast on its shape.
const BOX_SLACK_M: f32 = 1e-5;

impl<'a> Visible<'a> {
    fn of(world: &'a PhysicsWorld, hidden: &[ColliderHandle]) -> Self {
        let mut colliders: Vec<_> = world
            .colliders
            .iter()
            .filter(|(h, co)| co.is_enabled() && co.user_data & HIDDEN_FROM_SCANNER == 0 && !hidden.contains(h))
            .map(|(_, co)| (co, co.compute_aabb().loosened(BOX_SLACK_M)))
            .collect();
        colliders.sort_by(|a, b| b.1.maxs.z.total_cmp(&a.1.maxs.z));
        Visible { colliders }
    }

    /// For one stripe's laser at `laser`, whose rays aim at the points (x, `y`, 0) of the
    /// table plane: for each visible collider, in order, the interval of x whose rays can
    /// cross its box ([`shadow_on_table`]).
    fn fan(&self, laser: &Vector3<f64>, y: f64) -> Vec<(f64, f64)> {
        self.colliders.iter().map(|(_, aabb)| shadow_on_table(aabb, laser, y)).collect()
    }

    /// The nearest hit of the laser ray `ray` aimed at x of its stripe's `fan`: a solid cast
    /// on the shapes whose box it can cross, the highest first, until no lower box can hold a
    /// nearer hit. The same time of impact as the least of the casts on every shape.
    fn cast_laser(&self, ray: &Ray, fan: &[(f64, f64)], x: f64) -> Option<f32> {
        let mut nearest: Option<f32> = None;
        for ((co, aabb), &(x0, x1)) in self.colliders.iter().zip(fan) {
            // The boxes come highest top first, so the bound only grows: nothing further on
            // can be nearer.
            if nearest.is_some_and(|t| t <= top_reached(ray, aabb)) {
                break;
            }
            if (x0..=x1).contains(&x) {
                if let Some(toi) = co.shape().cast_ray(co.position(), ray, LASER_RANGE_M, true).filter(|&toi| toi < LASER_RANGE_M) {
                    nearest = Some(nearest.map_or(toi, |t| t.min(toi)));
                }
            }
        }
        nearest
    }

    /// Whether a solid cast of `ray` hits any visible shape before `max_toi`.
    fn blocked(&self, ray: &Ray, max_toi: f32) -> bool {
        // A downward ray is lowest where it stops: it misses every box whose top is below that.
        let lowest_z = if ray.dir.z < 0.0 { ray.origin.z + ray.dir.z * max_toi } else { f32::NEG_INFINITY };
        self.colliders.iter().take_while(|(_, aabb)| aabb.maxs.z >= lowest_z).any(|(co, aabb)| {
            aabb.intersects_local_ray(ray, max_toi)
                && co.shape().cast_ray(co.position(), ray, max_toi, true).is_some_and(|toi| toi < max_toi)
        })
    }
}

/// When a ray comes down to the top of `aabb` (0 if it starts below it or does not descend):
/// no earlier than its entry into the box, hence no later than any time of impact inside it.
fn top_reached(ray: &Ray, aabb: &Aabb) -> f32 {
    if ray.dir.z < 0.0 {
        ((ray.origin.z - aabb.maxs.z) / -ray.dir.z).max(0.0)
    } else {
        0.0
    }
}

/// How far a laser ray is followed, m.
const LASER_RANGE_M: f32 = 10.0;

/// The interval of x of the points (x, `y`, 0) whose rays from `laser` cross `aabb`, widened
/// by [`BOX_SLACK_M`] (everything if the box reaches up to the laser). Seen from the laser,
/// the box's shadow on the plane z = 0 (its central projection) is the convex hull of its
/// corners' projections, and a convex hull meets the line at `y` between the least and the
/// greatest x at which the segments between projected corners cross that line.
fn shadow_on_table(aabb: &Aabb, laser: &Vector3<f64>, y: f64) -> (f64, f64) {
    let (lo, hi) = (aabb.mins, aabb.maxs);
    if f64::from(hi.z) >= laser.z {
        return (f64::NEG_INFINITY, f64::INFINITY);
    }
    let corners = (0..8).map(|k| {
        let pick = |bit: usize, a: f32, b: f32| f64::from(if k & bit == 0 { a } else { b });
        let c = Vector3::new(pick(1, lo.x, hi.x), pick(2, lo.y, hi.y), pick(4, lo.z, hi.z));
        let s = laser.z / (laser.z - c.z);
        (laser.x + (c.x - laser.x) * s, laser.y + (c.y - laser.y) * s - y)
    });
    let p: Vec<(f64, f64)> = corners.collect();
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, &(ax, ay)) in p.iter().enumerate() {
        for &(bx, by) in &p[i..] {
            let crossing = if ay == 0.0 {
                Some(ax)
            } else if ay * by < 0.0 {
                Some(ax + (bx - ax) * ay / (ay - by))
            } else {
                None
            };
            if let Some(x) = crossing {
                (x0, x1) = (x0.min(x), x1.max(x));
            }
        }
    }
    let slack = f64::from(BOX_SLACK_M);
    (x0 - slack, x1 + slack)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::spec::EMBEDDED_SCENE;
    use crate::scene::{Placement, Primitive, Scene, SceneSpec};
    use std::path::Path;

    /// The culled casts against casting every ray on every visible shape: the same nearest
    /// laser hit, bit for bit, and the same camera verdict, on a box turned on the pad with
    /// rays over the object, the pad, its edges and the table beside it.
    #[test]
    fn culled_casts_equal_casting_on_every_shape() {
        let spec = SceneSpec::parse(EMBEDDED_SCENE, Path::new("scenes/lab.toml")).unwrap();
        let object = Primitive::parse("box:40x60x100").unwrap();
        let mut scene = Scene::build(&spec, &object, &Placement { xy_m: [0.01, -0.02], yaw_rad: 0.5 });
        scene.settle(20);
        let query = Visible::of(&scene.world, &[]);
        let every = |ray: &Ray, max: f32| {
            query
                .colliders
                .iter()
                .filter_map(|(co, _)| co.shape().cast_ray(co.position(), ray, max, true))
                .filter(|&t| t < max)
                .min_by(f32::total_cmp)
        };
        let (mut hits, mut blocked) = (0, 0);
        for iy in (0..=80).map(|k| -0.16 + 0.004 * f64::from(k)) {
            let laser = Vector3::new(0.0, iy, 0.35);
            let camera = Vector3::new(0.0, iy - 0.08, 0.35);
            let fan = query.fan(&laser, iy);
            for x in (0..=160).map(|k| -0.16 + 0.002 * f64::from(k)) {
                let dir = (Vector3::new(x, iy, 0.0) - laser).normalize();
                let ray = Ray::new(to_vector(&laser), to_vector(&dir));
                let toi = query.cast_laser(&ray, &fan, x);
                assert_eq!(toi.map(f32::to_bits), every(&ray, LASER_RANGE_M).map(f32::to_bits), "laser at x {x}, y {iy}");
                let Some(toi) = toi else { continue };
                hits += 1;
                let to_hit = laser + dir * f64::from(toi) - camera;
                let dist = to_hit.norm();
                let ray = Ray::new(to_vector(&camera), to_vector(&(to_hit / dist)));
                let max = (dist - 1e-4) as f32;
                assert_eq!(query.blocked(&ray, max), every(&ray, max).is_some(), "camera to x {x}, y {iy}");
                blocked += usize::from(query.blocked(&ray, max));
            }
        }
        assert!(hits > 12_000 && blocked > 50, "{hits} hits, {blocked} in shadow");
    }
}
