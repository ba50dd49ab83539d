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
        for ix in 0..n_x {
            let x = -spec.half_window_m[0] + ix as f64 * spec.resolution_m;
            let target = Vector3::new(x, y, 0.0);
            let dir = (target - laser).normalize();
            rays += 1;
            let Some(toi) = query.cast_ray(&Ray::new(to_vector(&laser), to_vector(&dir)), 10.0) else { continue };
            let hit = laser + dir * f64::from(toi);
            // The camera must see the lit point: nothing between it and the point.
            let to_hit = hit - camera.coords;
            let dist = to_hit.norm();
            rays += 1;
            let seen = query.cast_ray(&Ray::new(to_vector(&camera.coords), to_vector(&(to_hit / dist))), (dist - 1e-4) as f32).is_none();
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
/// marked [`HIDDEN_FROM_SCANNER`] (sensors included), a composite shape with its bounding box.
///
/// A scene on the pad has three or four such colliders (the table, the pad, the object's
/// surface), so a ray is cast on each shape directly rather than through rapier's query
/// pipeline and its tree: the same nearest hit (the pipeline's answer is the least time of
/// impact of the shapes it casts on, its boxes only skip shapes the ray cannot hit), at a
/// fraction of the cost. A composite shape (the object's triangle mesh) is cast on only when
/// the ray crosses its bounding box, which most rays of a sweep, meeting only the flat table
/// and pad, do not.
struct Visible<'a> {
    /// Each visible collider, with its (slackened) box when it is worth testing first.
    colliders: Vec<(&'a Collider, Option<Aabb>)>,
}

/// Slack on the boxes, m: a ray that grazes a box is cast on its shape (the test only saves
/// work, it must never skip a hit).
const BOX_SLACK_M: f32 = 1e-3;

impl<'a> Visible<'a> {
    fn of(world: &'a PhysicsWorld, hidden: &[ColliderHandle]) -> Self {
        let colliders = world
            .colliders
            .iter()
            .filter(|(h, co)| co.is_enabled() && co.user_data & HIDDEN_FROM_SCANNER == 0 && !hidden.contains(h))
            .map(|(_, co)| (co, co.shape().as_composite_shape().map(|_| co.compute_aabb().loosened(BOX_SLACK_M))))
            .collect();
        Visible { colliders }
    }

    /// The least time of impact below `max_toi` of a solid cast of `ray` on the visible shapes.
    fn cast_ray(&self, ray: &Ray, max_toi: f32) -> Option<f32> {
        self.colliders
            .iter()
            .filter(|(_, aabb)| aabb.is_none_or(|b| b.intersects_local_ray(ray, max_toi)))
            .filter_map(|(co, _)| co.shape().cast_ray(co.position(), ray, max_toi, true))
            .filter(|&toi| toi < max_toi)
            .min_by(f32::total_cmp)
    }
}
