//! What a trial's replay records, as plain data for any viewer: every drawn body's triangle
//! meshes once (the object's visual mesh and its convex hulls, the gripper, the arm's links,
//! the pad, the table and the pedestal), then every few steps each body's pose, the phase,
//! the finger forces, opening, lift and slip, and every contact of the object or the
//! gripper with its point, normal and normal force. `graspbench trial --replay` writes it as
//! JSON; `python/graspbench/recording.py` turns that into a Rerun recording.

use crate::math::from_pose;
use crate::scene::spec::ForceReadout;
use crate::scene::{shape_meshes, solved_points, CarrierParts, Gripper, Scene, TriangleMesh};
use rapier3d::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// The replay of one trial.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Replay {
    /// Every drawn collider as triangle meshes, recorded once when the gripper is built.
    pub meshes: Vec<ReplayMesh>,
    /// The trial's state every few steps, from the first step of the transit on.
    pub frames: Vec<ReplayFrame>,
    /// Wall time spent recording (the meshes and every frame), s: the replay's own share of
    /// the trial's wall time. Not written: it differs from run to run.
    #[serde(skip)]
    pub record_s: f64,
}

/// What a mesh shows of its body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshRole {
    /// The true surface, where the body collides through an approximation of it (a mesh
    /// object's triangle mesh, seen by the scanner).
    Visual,
    /// A collision shape: for a mesh object one convex hull of its decomposition.
    Collision,
}

/// One collider's triangle mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayMesh {
    /// The body it belongs to (a name in [`ReplayFrame::bodies`]), or the fixed collider's
    /// own name (`table`, `pedestal`).
    pub body: String,
    /// What it shows.
    pub role: MeshRole,
    /// `true`: a fixed collider, its vertices in the world frame; `false`: in its body's frame.
    pub fixed: bool,
    /// The mesh.
    #[serde(flatten)]
    pub mesh: TriangleMesh,
}

/// One frame of a replay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayFrame {
    /// Simulated time, s.
    pub t_s: f64,
    /// Body name → pose `[x, y, z, qw, qx, qy, qz]` (m, world frame).
    pub bodies: Vec<(String, [f64; 7])>,
    /// The phase of the grasp: `transit`, `approach`, `close`, `lift` or `hold`.
    pub phase: &'static str,
    /// Normal force of each finger on the object over the last step, N.
    pub finger_forces_n: [f64; 2],
    /// Distance between the finger pads, m.
    pub opening_m: f64,
    /// Rise of the object's centre from its settled height, m.
    pub lift_m: f64,
    /// Motion of the object relative to the gripper since the end of the close, m (0 before).
    pub slip_m: f64,
    /// Contacts of the object, the palm and the fingers that pushed over the last step.
    pub contacts: Vec<ReplayContact>,
}

/// One contact point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayContact {
    /// The two things in contact (body or fixed collider names).
    pub between: [String; 2],
    /// Where, on the first one's surface, m (world).
    pub point_m: [f64; 3],
    /// The contact normal, from the first towards the second (world, unit).
    pub normal: [f64; 3],
    /// The normal force over the last step, N.
    pub force_n: f64,
}

/// The measurements of a frame that only the trial knows.
#[derive(Debug, Clone, Copy)]
pub(super) struct FrameState {
    pub(super) phase: &'static str,
    pub(super) finger_forces_n: [f64; 2],
    pub(super) opening_m: f64,
    pub(super) lift_m: f64,
    pub(super) slip_m: f64,
}

/// Records a trial into a [`Replay`].
pub(super) struct Recorder<'a> {
    out: &'a mut Replay,
    bodies: Vec<(String, RigidBodyHandle)>,
    /// Every named collider, for naming contacts.
    names: Vec<(ColliderHandle, String)>,
    /// Colliders whose contacts are recorded: the object's, the palm's, the fingers'.
    watched: Vec<ColliderHandle>,
    /// Which points of a manifold are recorded (the gripper's readout: with
    /// [`ForceReadout::SolvedContacts`] the solved points alone).
    readout: ForceReadout,
}

impl<'a> Recorder<'a> {
    /// Starts recording into `out` (emptied first): names the bodies and records their meshes.
    pub(super) fn new(out: &'a mut Replay, world: &PhysicsWorld, scene: &Scene, gripper: &Gripper, parts: CarrierParts) -> Self {
        let started = Instant::now();
        *out = Replay::default();
        let mut bodies: Vec<(String, RigidBodyHandle)> = [
            ("object", scene.object.0),
            ("foam", scene.foam.0),
            ("palm", gripper.palm),
            ("finger_left", gripper.fingers[0]),
            ("finger_right", gripper.fingers[1]),
        ]
        .into_iter()
        .map(|(n, h)| (n.to_string(), h))
        .collect();
        bodies.extend(parts.bodies);
        let mut fixed = vec![("table".to_string(), scene.table)];
        fixed.extend(parts.fixed);
        let mut names = Vec::new();
        for (name, h) in &bodies {
            for &c in world.bodies[*h].colliders() {
                let role = if Some(c) == scene.object_visual { MeshRole::Visual } else { MeshRole::Collision };
                push_meshes(out, world, c, name, role, false);
                names.push((c, name.clone()));
            }
        }
        for (name, c) in &fixed {
            push_meshes(out, world, *c, name, MeshRole::Collision, true);
            names.push((*c, name.clone()));
        }
        let watched = vec![scene.object.1, gripper.palm_collider, gripper.finger_colliders[0], gripper.finger_colliders[1]];
        out.record_s += started.elapsed().as_secs_f64();
        Recorder { out, bodies, names, watched, readout: gripper.readout() }
    }

    /// Records the world's current state at simulated time `t_s`.
    pub(super) fn frame(&mut self, world: &PhysicsWorld, t_s: f64, state: FrameState) {
        let started = Instant::now();
        let bodies = self.bodies.iter().map(|(n, h)| (n.clone(), pose7(world.bodies[*h].position()))).collect();
        let contacts = self.contacts(world);
        let FrameState { phase, finger_forces_n, opening_m, lift_m, slip_m } = state;
        self.out.frames.push(ReplayFrame { t_s, bodies, phase, finger_forces_n, opening_m, lift_m, slip_m, contacts });
        self.out.record_s += started.elapsed().as_secs_f64();
    }

    fn name(&self, c: ColliderHandle) -> String {
        self.names.iter().find(|(h, _)| *h == c).map_or_else(|| "other".to_string(), |(_, n)| n.clone())
    }

    /// Every contact point of a watched collider that pushed over the last step, each pair
    /// once (in the order of `watched`, then of rapier's pairs).
    fn contacts(&self, world: &PhysicsWorld) -> Vec<ReplayContact> {
        let dt = f64::from(world.integration_parameters.dt);
        let mut out = Vec::new();
        for (k, &c) in self.watched.iter().enumerate() {
            for pair in world.narrow_phase.contact_pairs_with(c) {
                let other = if pair.collider1 == c { pair.collider2 } else { pair.collider1 };
                if self.watched[..k].contains(&other) {
                    continue;
                }
                let (Some(c1), Some(_)) = (world.colliders.get(pair.collider1), world.colliders.get(pair.collider2)) else { continue };
                let between = [self.name(pair.collider1), self.name(pair.collider2)];
                for m in pair.solver_manifolds() {
                    let frame1 = m.subshape_pos1().map_or(*c1.position(), |p| *c1.position() * *p);
                    let n = m.data.normal;
                    let points: Vec<_> = match self.readout {
                        ForceReadout::AllPoints => m.points.iter().collect(),
                        ForceReadout::SolvedContacts => solved_points(m).collect(),
                    };
                    for p in points.into_iter().filter(|p| p.data.impulse > 0.0) {
                        let w = frame1.transform_point(p.local_p1);
                        out.push(ReplayContact {
                            between: between.clone(),
                            point_m: [w.x, w.y, w.z].map(f64::from),
                            normal: [n.x, n.y, n.z].map(f64::from),
                            force_n: f64::from(p.data.impulse) / dt,
                        });
                    }
                }
            }
        }
        out
    }
}

/// Appends collider `c`'s meshes: in its body's frame, or in the world's for a fixed one.
fn push_meshes(out: &mut Replay, world: &PhysicsWorld, c: ColliderHandle, body: &str, role: MeshRole, fixed: bool) {
    let Some(collider) = world.colliders.get(c) else { return };
    let pose = if fixed { *collider.position() } else { collider.position_wrt_parent().copied().unwrap_or(Pose::IDENTITY) };
    for mesh in shape_meshes(collider.shape(), &pose) {
        out.meshes.push(ReplayMesh { body: body.to_string(), role, fixed, mesh });
    }
}

/// A pose as `[x, y, z, qw, qx, qy, qz]`.
fn pose7(p: &Pose) -> [f64; 7] {
    let p = from_pose(p);
    let (t, q) = (p.translation.vector, p.rotation.quaternion());
    [t.x, t.y, t.z, q.w, q.i, q.j, q.k]
}
