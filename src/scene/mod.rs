//! The rapier scene of the grasp trial: table, foam pad, object, gripper (and the arm).
//! World frame: z up, the table top is the plane z = 0, the foam pad is centred on the
//! origin.

pub use arm::{tool_transform, ArmRig};
pub use carrier::{Carrier, CarrierParts, CarrierStop, FreeGripper, Mount, Reach};
pub use contact_force::{pair_normal_impulse, solved_points};
pub use contact_rule::{body_type, interacts};
pub use gripper::{finger_axis, Gripper};
pub use object::{check_name, check_object_arg, ObjectGeometry, Primitive};
pub use pad_hooks::PadHooks;
pub use patch_twist::{rectangle_mean_distance, twist_capacity, PatchTwist};
pub use rest::{at_rest, point_speed};
pub use spec::{PerceptAttributes, SceneSpec, DEFAULT_SCENE, EMBEDDED, EMBEDDED_SCENE};
pub use triangles::{shape_meshes, TriangleMesh};

mod arm;
mod carrier;
mod contact_force;
mod contact_rule;
mod gripper;
mod object;
mod pad_hooks;
mod patch_twist;
mod physics_spec;
mod rest;
mod rolling;
pub mod spec;
mod triangles;

use crate::math::{to_pose, Iso};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// A bit of a collider's `user_data` that the scanner's rays pass through: set by
/// [`Scene::build`] on an object's collision shape (the convex hulls) when the
/// object's true surface ([`Scene::object_visual`]) is in the world beside it, so
/// that every scan of the scene sees the true surface without having to hide anything.
pub const HIDDEN_FROM_SCANNER: u128 = 1 << 127;

/// The table's collision group: everything touches it but the pad, which hangs on its spring.
const TABLE_GROUP: Group = Group::GROUP_1;
/// The collision group of the arm's links. What the arm is built from or carries filters it
/// out: the pedestal (the lower links always touch it, like a joint's housing) and the
/// gripper's fingers (mounted on the flange, one rigid assembly with the wrist).
const ARM_GROUP: Group = Group::GROUP_4;

/// The pose of an object on the pad: its yaw and offset from the pad's centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Offset of the object's centre from the pad centre in x and y, m.
    pub xy_m: [f64; 2],
    /// Rotation about the vertical, rad (the object's w axis from the world x axis).
    pub yaw_rad: f64,
}

/// A built world and the handles the trial needs.
pub struct Scene {
    /// The rapier world.
    pub world: PhysicsWorld,
    /// The table collider.
    pub table: ColliderHandle,
    /// The foam pad body and collider.
    pub foam: (RigidBodyHandle, ColliderHandle),
    /// The object body and collider (the collider that touches: the primitive, or a mesh's
    /// convex decomposition).
    pub object: (RigidBodyHandle, ColliderHandle),
    /// The collider the scanner sees in place of [`Scene::object`]'s, if the object has a
    /// visual shape ([`ObjectGeometry::visual_shape`], a mesh's triangle mesh): on the object
    /// body, a sensor in no collision group and without mass, so it changes nothing in the
    /// dynamics. The object's collider is then marked [`HIDDEN_FROM_SCANNER`].
    /// `None` for primitives, whose scene is exactly as without it.
    pub object_visual: Option<ColliderHandle>,
    /// The object's extents (h, w, l), m.
    pub object_extents: [f64; 3],
    /// Height of the pad's top face at rest, m.
    pub foam_top_z: f64,
}

/// Standard gravity, m/s²: the world is built with it (along −z) and the closed-form answers
/// of the physics check use it, so the two never disagree.
pub const GRAVITY_M_S2: f64 = 9.81;

impl Scene {
    /// Builds table, pad and object (resting on the pad at `placement`), in a fixed order
    /// so that the world is the same whatever thread builds it. The object's mass and friction
    /// are its own ([`ObjectGeometry::mass_kg`], [`ObjectGeometry::friction`]) where it has
    /// them, the scene's `[object]` values otherwise; its visual shape, if any, becomes
    /// [`Scene::object_visual`].
    pub fn build(spec: &SceneSpec, object: &dyn ObjectGeometry, placement: &Placement) -> Scene {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -GRAVITY_M_S2 as f32);
        configure_integration(&mut world.integration_parameters, spec);

        let t = &spec.table;
        let table = world.insert_collider(
            ColliderBuilder::cuboid((t.size_m[0] / 2.0) as f32, (t.size_m[1] / 2.0) as f32, (t.size_m[2] / 2.0) as f32)
                .translation(Vector::new(0.0, 0.0, -(t.size_m[2] / 2.0) as f32))
                .friction(t.friction as f32)
                .collision_groups(InteractionGroups::new(TABLE_GROUP, Group::ALL, InteractionTestMode::And)),
            None,
        );
        let anchor = world.insert_body(RigidBodyBuilder::fixed());
        let f = &spec.foam;
        let foam_centre_z = f.size_m[2] / 2.0;
        let foam_body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, foam_centre_z as f32))
                .additional_solver_iterations(f.extra_substeps),
        );
        // The pad may sleep once nothing rests on it (an object on it never sleeps, so neither
        // does their island): after a lift it is then no longer solved every step, and an
        // object falling back onto it wakes it. It must first be still for longer than an
        // object takes to land from its placement (0.5 mm: 10 ms).
        world.bodies[foam_body].activation_mut().time_until_sleep = PAD_TIME_UNTIL_SLEEP_S;
        let foam_collider = world.insert_collider(
            ColliderBuilder::cuboid((f.size_m[0] / 2.0) as f32, (f.size_m[1] / 2.0) as f32, (f.size_m[2] / 2.0) as f32)
                .mass(f.mass_kg as f32)
                .friction(f.friction as f32)
                // The pad rests on its spring and its joint limit, not on a contact with the
                // table: a second, stiff support under the spring made the two ring together.
                .collision_groups(InteractionGroups::new(Group::GROUP_2, Group::ALL.difference(TABLE_GROUP), InteractionTestMode::And)),
            Some(foam_body),
        );
        // The pad's compliance: a vertical spring-damper to the table (a force-based
        // position motor is exactly k·x + c·v), limited to its compressible depth.
        let spring = PrismaticJointBuilder::new(Vector::Z)
            .local_anchor1(Vector::new(0.0, 0.0, foam_centre_z as f32))
            .local_anchor2(Vector::ZERO)
            .limits([-(f.max_compression_m as f32), 0.002])
            .motor_model(MotorModel::ForceBased)
            .motor_position(0.0, f.stiffness_n_per_m as f32, f.damping_n_s_per_m as f32)
            .contacts_enabled(false);
        world.impulse_joints.insert(anchor, foam_body, spring, true);

        let extents = object.extents();
        let foam_top_z = f.size_m[2];
        let centre = Vector3::new(placement.xy_m[0], placement.xy_m[1], foam_top_z + extents[0] / 2.0 + 0.0005);
        let pose = Iso::from_parts(Translation3::from(centre), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), placement.yaw_rad));
        // The scene's rolling resistance (rapier's angular damping; 0 without one, rapier's
        // default), until the trial's close removes it.
        let object_body = world.insert_body(
            RigidBodyBuilder::dynamic().pose(to_pose(&pose)).can_sleep(false).angular_damping(spec.physics.rolling_damping_per_s as f32),
        );
        let mass = object.mass_kg().unwrap_or(spec.object.mass_kg);
        let friction = object.friction().unwrap_or(spec.object.friction);
        let visual = object.visual_shape();
        let mut collider = object.collider().mass(mass as f32).friction(friction as f32);
        if visual.is_some() {
            collider = collider.user_data(HIDDEN_FROM_SCANNER);
        }
        let object_collider = world.insert_collider(collider, Some(object_body));
        // Seen by ray casts only: no pairs in the broad or narrow phase, and zero mass
        // properties, which rapier skips when it sums the body's.
        let object_visual = visual.map(|shape| {
            world.insert_collider(
                ColliderBuilder::new(shape)
                    .sensor(true)
                    .collision_groups(InteractionGroups::none())
                    .solver_groups(InteractionGroups::none())
                    .active_collision_types(ActiveCollisionTypes::empty())
                    .mass_properties(MassProperties::default()),
                Some(object_body),
            )
        });
        Scene {
            world,
            table,
            foam: (foam_body, foam_collider),
            object: (object_body, object_collider),
            object_visual,
            object_extents: extents,
            foam_top_z,
        }
    }

    /// Steps the world `steps` times with nothing driven, so that the object and the pad come
    /// to rest (and collision detection is current) before a scan: the scene is built with the
    /// object half a millimetre above the pad.
    pub fn settle(&mut self, steps: usize) {
        for _ in 0..steps {
            self.world.step();
        }
    }

    /// The object's current pose (world).
    pub fn object_pose(&self) -> Iso {
        crate::math::from_pose(self.world.bodies[self.object.0].position())
    }
}

/// How long the pad must stay still before it sleeps, s (rapier's default is 0.5 s).
const PAD_TIME_UNTIL_SLEEP_S: f32 = 0.05;

/// rapier's integration parameters from the scene file (for any world that must step as the
/// trial's does, such as the physics check's incline).
pub fn configure_integration(p: &mut IntegrationParameters, spec: &SceneSpec) {
    let i = &spec.integration;
    p.dt = i.dt_s as f32;
    p.num_solver_iterations = i.substeps;
    p.contact_softness = SpringCoefficients::new(i.contact_frequency_hz as f32, i.contact_damping_ratio as f32);
    p.length_unit = i.length_unit_m as f32;
    // Stale recycled contacts pushed fingers sliding past a box (RAPIER.md §11).
    p.contact_recycling = false;
}
