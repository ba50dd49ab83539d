"""The box grasp in MuJoCo, shared by physics_check.py and trial_cost.py.

The box of graspbench's physics check (40 x 60 x 100 mm, h x w x l) on a fixed support, and
the gripper alone: a mocap target drags a dynamic palm through a stiff weld, and the palm
carries two slide-jointed fingers, each closed by a force-limited position servo like
graspbench's (src/scene/gripper.rs). Friction is combined by the maximum (MuJoCo's rule and
graspbench's), the cones are elliptic (impratio 10), and every value is read from the scene
file (TOML) so both engines run one configuration. `BoxGrasp` holds a built model and the
grasp's controls (settle, guarded close, grip, lift); the callers compose the phases.
"""

import math

import mujoco
import numpy as np

G = 9.81
BOX_MM = (40.0, 60.0, 100.0)
# A scene without trial.lift_accel_m_s2 lifts with a velocity step (graspbench's STEP_ACCEL_M_S2).
STEP_ACCEL = 1e5
# graspbench's finger servo (src/scene/gripper.rs): stiffness N/m, damping N s/m.
SERVO_KP, SERVO_KV = 4000.0, 40.0
# A finger this close to its full travel has bottomed (graspbench's close, src/trial/phases.rs).
BOTTOMED_M = 5e-4


class Lift:
    """The trapezoidal lift of graspbench's trial (src/trial/lift.rs)."""

    def __init__(self, height, speed, accel):
        self.h, self.a = height, accel
        self.v = min(speed, math.sqrt(height * accel))
        self.ramp = self.v / accel
        self.total = 2 * self.ramp + max(height - self.v * self.v / accel, 0.0) / self.v

    def at(self, t):
        """The height at time `t` after the lift's start, m."""
        t = min(max(t, 0.0), self.total)
        if t <= self.ramp:
            return 0.5 * self.a * t * t
        if t <= self.total - self.ramp:
            return 0.5 * self.a * self.ramp ** 2 + self.v * (t - self.ramp)
        left = self.total - t
        return self.h - 0.5 * self.a * left * left

    def samples(self, dt):
        """One height per step of `dt`, the last exactly the lift height (LiftProfile::samples)."""
        n = max(1, int(math.ceil(self.total / dt)))
        return [self.h if k == n else self.at(k * dt) for k in range(1, n + 1)]


def scene_lift(scene):
    """The scene's lift profile."""
    t = scene["trial"]
    return Lift(t["lift_height_m"], t["lift_speed_m_s"], t.get("lift_accel_m_s2", STEP_ACCEL))


def model_xml(scene, mass, mu_box, mu_pad, torsion, gripper=True, support_mu=None, box_z=None, palm_z=None):
    """The MJCF of the box on its support and, with `gripper`, the palm at height `palm_z`
    (default: its finger tips at the box's centroid) above the box's centre."""
    h, w, l = (v / 1000 for v in BOX_MM)
    g = scene["gripper"]
    integ = scene["integration"]
    thick = g["finger_thickness_mm"] / 1000
    width = g["finger_width_mm"] / 1000
    length = g["finger_length_mm"] / 1000
    half_open = g["max_opening_mm"] / 2000
    fmass = g["finger_mass_kg"]
    support = support_mu if support_mu is not None else scene["foam"]["friction"]
    box_z = box_z if box_z is not None else h / 2
    palm_z = palm_z if palm_z is not None else box_z
    fingers = ""
    if gripper:
        travel = (g["max_opening_mm"] - g["min_opening_mm"]) / 2000
        # Palm frame: origin at the finger tips' midpoint (graspbench's gripper frame); the
        # approach is straight down, so the fingers reach up from the origin to the palm.
        for name, side in (("left", -1), ("right", 1)):
            cx = side * (half_open + thick / 2)
            fingers += f"""
      <body name="{name}" pos="{cx} 0 {length / 2}">
        <joint name="{name}" type="slide" axis="{-side} 0 0" range="-0.001 {travel + 0.001}" damping="0"/>
        <geom name="{name}" type="box" size="{thick / 2} {width / 2} {length / 2}" mass="{fmass}"
              friction="{mu_pad} {torsion} 0.0001" condim="4"/>
      </body>"""
        # A mocap target drags a dynamic palm through a stiff weld: a mocap body moved by hand
        # teleports, and its children's contacts would see no velocity (no friction drag).
        fingers = f"""
    <body name="target" mocap="true" pos="0 0 {palm_z}"/>
    <body name="palm" pos="0 0 {palm_z}" gravcomp="1">
      <freejoint/>
      <geom name="palm" type="box" size="0.05 0.015 0.01" pos="0 0 {length + 0.01}" mass="2" contype="0" conaffinity="0"/>{fingers}
    </body>"""
    return f"""
<mujoco>
  <option timestep="{integ['dt_s']}" cone="elliptic" impratio="10" integrator="implicitfast" gravity="0 0 {-G}"/>
  <worldbody>
    <geom name="table" type="box" size="0.5 0.5 0.025" pos="0 0 -0.025" friction="{support} {torsion} 0.0001" condim="4"/>
    <body name="box" pos="0 0 {box_z}">
      <freejoint/>
      <geom name="box" type="box" size="{w / 2} {l / 2} {h / 2}" mass="{mass}" friction="{mu_box} {torsion} 0.0001" condim="4"/>
    </body>{fingers}
  </worldbody>
  <equality>
    {'<weld body1="palm" body2="target" solref="0.004 1"/>' if gripper else ''}
  </equality>
  <actuator>
    {'<motor name="left" joint="left"/><motor name="right" joint="right"/>' if gripper else ''}
  </actuator>
</mujoco>"""


def contact_force(m, d, geom_a, geom_b):
    """The normal force between two geoms, summed over their contacts, N."""
    total = 0.0
    f6 = np.zeros(6)
    for i, pair in enumerate(d.contact.geom[: d.ncon].tolist()):
        if pair == [geom_a, geom_b] or pair == [geom_b, geom_a]:
            mujoco.mj_contactForce(m, d, i, f6)
            total += f6[0]
    return total


def external_forces(m, d, geoms):
    """The normal force on each of `geoms` from everything it touches, summed over its
    contacts, N (a list in the order of `geoms`)."""
    totals = {g: 0.0 for g in geoms}
    f6 = np.zeros(6)
    for i, pair in enumerate(d.contact.geom[: d.ncon].tolist()):
        touched = [g for g in pair if g in totals]
        if touched:
            mujoco.mj_contactForce(m, d, i, f6)
            for g in touched:
                totals[g] += f6[0]
    return [totals[g] for g in geoms]


def patch(scene):
    """The pad's contact patch on the box (finger width, depth of the finger on the box), m."""
    g = scene["gripper"]
    return (g["finger_width_mm"] / 1000, min(BOX_MM[0] / 2000 + scene["trial"]["grasp_depth_m"], g["finger_length_mm"] / 1000))


def continuum_lever(p, n=200):
    """The mean lever arm of a rectangular patch under uniform pressure, m."""
    a, b = p
    xs = ((np.arange(n) + 0.5) / n - 0.5) * a
    ys = ((np.arange(n) + 0.5) / n - 0.5) * b
    return float(np.hypot(xs[:, None], ys[None, :]).mean())


def steps_for(seconds, dt):
    """Steps of `dt` that cover `seconds`, at least one (graspbench's `steps_for`)."""
    return max(1, int(math.ceil(seconds / dt)))


class BoxGrasp:
    """The box and the gripper built in MuJoCo, with the grasp's controls.

    `mass` is the box's, `grip` each finger's held force (default the scene's), `palm_z`
    where the palm starts (default: finger tips at the box's centroid). The mocap target
    starts there too; callers move it with `place`.
    """

    def __init__(self, scene, mass, grip=None, palm_z=None):
        g = scene["gripper"]
        self.scene = scene
        mu_pad = max(g["pad_friction"], scene["object"]["friction"])
        torsion = mu_pad * continuum_lever(patch(scene))
        self.grip = g["grip_force_n"] if grip is None else grip
        xml = model_xml(scene, mass, scene["object"]["friction"], g["pad_friction"], torsion, palm_z=palm_z)
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.d = mujoco.MjData(self.m)
        self.dt = self.m.opt.timestep
        self.travel_max = (g["max_opening_mm"] - g["min_opening_mm"]) / 2000
        geom = mujoco.mjtObj.mjOBJ_GEOM
        self.gid = {n: mujoco.mj_name2id(self.m, geom, n) for n in ("left", "right", "box", "palm")}
        joints = [mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ("left", "right")]
        self.jid = [self.m.jnt_qposadr[j] for j in joints]
        self.vid = [self.m.jnt_dofadr[j] for j in joints]
        self.box_body = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_BODY, "box")
        self.palm_body = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_BODY, "palm")
        self.steps = 0

    def set_dt(self, dt):
        """The time step of the following steps, s (MuJoCo reads it at every step)."""
        self.m.opt.timestep = dt
        self.dt = dt

    def reset(self):
        """Back to the model's initial state (box, palm and target where the model put them)."""
        mujoco.mj_resetData(self.m, self.d)
        self.steps = 0

    def place(self, pos):
        """Sends the mocap target (and through the weld, the palm) to `pos`; it keeps the
        model's orientation (the palm's z up, the fingers reaching up from the tips)."""
        self.d.mocap_pos[0] = pos

    def servo(self, i, goal, limit):
        """Finger `i`'s position servo towards travel `goal`, its force clipped to `limit`."""
        # Plain floats and min/max: the same numbers as np.clip, without its call overhead.
        q, v = float(self.d.qpos[self.jid[i]]), float(self.d.qvel[self.vid[i]])
        self.d.ctrl[i] = min(max(SERVO_KP * (goal - q) - SERVO_KV * v, -limit), limit)

    def step(self):
        """One physics step."""
        mujoco.mj_step(self.m, self.d)
        self.steps += 1

    def gripping_step(self):
        """One step with both fingers holding the grip force."""
        for i in range(2):
            self.servo(i, self.travel_max, self.grip)
        self.step()

    def open_step(self):
        """One step with both fingers held open."""
        limit = self.scene["gripper"]["motor_force_limit_n"]
        for i in range(2):
            self.servo(i, 0.0, limit)
        self.step()

    def settle(self):
        """The scene's settle time with the fingers held open."""
        for _ in range(steps_for(self.scene["trial"]["settle_s"], self.dt)):
            self.open_step()

    def finger_force(self, i):
        """The normal force of finger `i` on the box, N."""
        return contact_force(self.m, self.d, self.gid[("left", "right")[i]], self.gid["box"])

    def close(self):
        """graspbench's guarded close: each finger closes at the close speed until its contact
        force passes the guard (then it holds the grip force) or it bottoms; at most the
        scene's max_close_s. Returns which fingers tripped the guard."""
        g = self.scene["gripper"]
        guard = self.scene["guards"]["close_contact_n"]
        target = [0.0, 0.0]
        holding = [False, False]
        for _ in range(steps_for(self.scene["trial"]["max_close_s"], self.dt)):
            for i in range(2):
                if not holding[i] and self.finger_force(i) > guard:
                    holding[i] = True
                if holding[i]:
                    self.servo(i, self.travel_max, self.grip)
                else:
                    target[i] = min(target[i] + g["close_speed_m_s"] * self.dt, self.travel_max)
                    self.servo(i, target[i], g["motor_force_limit_n"])
            bottomed = [self.d.qpos[self.jid[i]] >= self.travel_max - BOTTOMED_M for i in range(2)]
            if all(h or b for h, b in zip(holding, bottomed)):
                break
            self.step()
        return holding

    def wait(self, seconds):
        """`seconds` of steps with the grip held and the palm still."""
        for _ in range(steps_for(seconds, self.dt)):
            self.gripping_step()

    def lift(self, base):
        """The scene's lift from the palm position `base`, the grip held."""
        for height in scene_lift(self.scene).samples(self.dt):
            self.place(base + [0, 0, height])
            self.gripping_step()

    def in_palm(self):
        """The box's centre relative to the palm's (the palm does not turn: the weld holds it)."""
        return self.d.xpos[self.box_body] - self.d.xpos[self.palm_body]

    def box_quat(self):
        """The box's orientation (a copy)."""
        return self.d.xquat[self.box_body].copy()

    def box_z(self):
        """The box's centre height, m."""
        return float(self.d.xpos[self.box_body][2])
