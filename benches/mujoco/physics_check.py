#!/usr/bin/env python3
"""MuJoCo on graspbench's physics check (`graspbench physics-check --mujoco FILE`).

The same tests as src/experiment/physics_check.rs, with the same box (40 x 60 x 100 mm,
h x w x l), the same grip (a force-limited position servo closing each finger, then a
constant grip force), the same friction (pads 0.9, box 0.8, combined by the maximum, which
is MuJoCo's rule too) and the same trapezoidal lift profile, in MuJoCo with elliptic
friction cones (impratio 10). The scene values are read from the scene file (TOML) so both
engines run one configuration. The pad under the box is a fixed table here (rapier's is a
sprung foam pad); the gripper is a mocap palm carrying two slide-jointed fingers.

Torsional friction: MuJoCo's condim 4 limits the torque about the contact normal by
friction[1] * N (friction[1] a length); it is set to mu times the mean lever arm of the
pad's patch under uniform pressure (the continuum model), so the rotation test's
prediction is that model's.

Writes a JSON of the fields of graspbench's `EngineResults`.

Usage: physics_check.py [--scene scenes/lab.toml] [--out mujoco.json] [--quick]
"""

import argparse
import json
import math
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

import mujoco
import numpy as np

G = 9.81
BOX_MM = (40.0, 60.0, 100.0)
TURN_LIMIT_DEG = 5.0
# A scene without trial.lift_accel_m_s2 lifts with a velocity step (graspbench's STEP_ACCEL_M_S2).
STEP_ACCEL = 1e5


class Lift:
    """The trapezoidal lift of graspbench's trial (src/trial/lift.rs)."""

    def __init__(self, height, speed, accel):
        self.h, self.a = height, accel
        self.v = min(speed, math.sqrt(height * accel))
        self.ramp = self.v / accel
        self.total = 2 * self.ramp + max(height - self.v * self.v / accel, 0.0) / self.v

    def at(self, t):
        t = min(max(t, 0.0), self.total)
        if t <= self.ramp:
            return 0.5 * self.a * t * t
        if t <= self.total - self.ramp:
            return 0.5 * self.a * self.ramp ** 2 + self.v * (t - self.ramp)
        left = self.total - t
        return self.h - 0.5 * self.a * left * left


def model_xml(scene, mass, mu_box, mu_pad, torsion, gripper=True, support_mu=None, box_z=None):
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
    fingers = ""
    if gripper:
        travel = (g["max_opening_mm"] - g["min_opening_mm"]) / 2000
        # Palm frame: origin at the finger tips' midpoint (graspbench's gripper frame), z down
        # the approach; here the approach is straight down, so the palm's z points down.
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
    <body name="target" mocap="true" pos="0 0 {box_z}"/>
    <body name="palm" pos="0 0 {box_z}" gravcomp="1">
      <freejoint/>
      <geom type="box" size="0.05 0.015 0.01" pos="0 0 {length + 0.01}" mass="2" contype="0" conaffinity="0"/>{fingers}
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
    total = 0.0
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        if {c.geom1, c.geom2} == {geom_a, geom_b}:
            mujoco.mj_contactForce(m, d, i, f6)
            total += f6[0]
    return total


def quat_angle_deg(q):
    return math.degrees(2 * math.acos(min(1.0, abs(q[0]))))


def box_trial(scene, mass, offset=0.0, grip=None):
    """One grasp of the box from above: settle, close, wait 0.1 s, lift, hold; like graspbench's."""
    g = scene["gripper"]
    t = scene["trial"]
    mu_pad = max(g["pad_friction"], scene["object"]["friction"])
    torsion = mu_pad * continuum_lever(patch(scene))
    grip = g["grip_force_n"] if grip is None else grip
    m = mujoco.MjModel.from_xml_string(model_xml(scene, mass, scene["object"]["friction"], g["pad_friction"], torsion))
    d = mujoco.MjData(m)
    dt = m.opt.timestep
    h = BOX_MM[0] / 1000
    gid = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("left", "right", "box")}
    jid = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in ("left", "right")]
    vid = [m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in ("left", "right")]
    box_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "box")
    # The grasp aims `offset` along the box's length (y) at its centroid height.
    palm0 = np.array([0.0, offset, h / 2 + t["grasp_depth_m"] * 0 + 0.0])
    d.mocap_pos[0] = palm0
    d.mocap_quat[0] = [1, 0, 0, 0]
    kp, kv = 4000.0, 40.0  # graspbench's finger servo (src/scene/gripper.rs)
    travel_max = (g["max_opening_mm"] - g["min_opening_mm"]) / 2000
    target = [0.0, 0.0]
    holding = [False, False]

    def servo(i, goal, limit):
        q, v = d.qpos[jid[i]], d.qvel[vid[i]]
        d.ctrl[i] = float(np.clip(kp * (goal - q) - kv * v, -limit, limit))

    def step():
        mujoco.mj_step(m, d)

    for _ in range(int(math.ceil(t["settle_s"] / dt))):
        for i in range(2):
            servo(i, 0.0, g["motor_force_limit_n"])
        step()
    for _ in range(int(math.ceil(t["max_close_s"] / dt))):
        for i in range(2):
            if not holding[i] and contact_force(m, d, gid[("left", "right")[i]], gid["box"]) > scene["guards"]["close_contact_n"]:
                holding[i] = True
            if holding[i]:
                servo(i, travel_max, grip)
            else:
                target[i] = min(target[i] + g["close_speed_m_s"] * dt, travel_max)
                servo(i, target[i], g["motor_force_limit_n"])
        if all(holding):
            break
        step()
    for _ in range(int(math.ceil(0.1 / dt))):
        for i in range(2):
            servo(i, travel_max, grip)
        step()

    palm_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "palm")

    def in_palm():
        return d.xpos[box_body] - d.xpos[palm_body]

    held_at = in_palm().copy()
    held_quat = d.xquat[box_body].copy()
    rest_z = d.xpos[box_body][2]
    lift = Lift(t["lift_height_m"], t["lift_speed_m_s"], t.get("lift_accel_m_s2", STEP_ACCEL))
    n = max(1, int(math.ceil(lift.total / dt)))
    for k in range(1, n + 1):
        d.mocap_pos[0] = palm0 + [0, 0, lift.h if k == n else lift.at(k * dt)]
        for i in range(2):
            servo(i, travel_max, grip)
        step()
    lift_slip = float(np.linalg.norm(in_palm() - held_at))
    for _ in range(int(math.ceil(t["hold_s"] / dt))):
        for i in range(2):
            servo(i, travel_max, grip)
        step()
    forces = [contact_force(m, d, gid[f], gid["box"]) for f in ("left", "right")]
    rel = np.zeros(4)
    neg = np.zeros(4)
    mujoco.mju_negQuat(neg, held_quat)
    mujoco.mju_mulQuat(rel, neg, d.xquat[box_body])
    # (the palm does not turn: the weld holds it)
    lifted = d.xpos[box_body][2] - rest_z
    success = all(f > scene["guards"]["check_n"] for f in forces)
    return {
        "success": success,
        # graspbench's HOLD_SLIP_M: a box over the limit slips while the lift accelerates.
        "held": success and lifted > 0.5 * t["lift_height_m"] and float(np.linalg.norm(in_palm() - held_at)) < 0.005,
        "forces": forces,
        "lift_slip_m": lift_slip,
        "slip_m": float(np.linalg.norm(in_palm() - held_at)),
        "turned_deg": quat_angle_deg(rel),
    }


def bisect(lo, hi, steps, ok):
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return [lo, hi]


def patch(scene):
    g = scene["gripper"]
    return (g["finger_width_mm"] / 1000, min(BOX_MM[0] / 2000 + scene["trial"]["grasp_depth_m"], g["finger_length_mm"] / 1000))


def continuum_lever(p, n=200):
    a, b = p
    xs = ((np.arange(n) + 0.5) / n - 0.5) * a
    ys = ((np.arange(n) + 0.5) / n - 0.5) * b
    return float(np.hypot(xs[:, None], ys[None, :]).mean())


def load_test(scene, steps, fractions):
    g = scene["gripper"]
    mu = max(g["pad_friction"], scene["object"]["friction"])
    a = scene["trial"].get("lift_accel_m_s2", STEP_ACCEL)
    coulomb = mu * 2 * g["grip_force_n"] / (G + a)
    bracket = bisect(0.5 * coulomb, 2.0 * coulomb, steps, lambda mass: box_trial(scene, mass)["held"])
    slips = []
    for f in fractions:
        r = box_trial(scene, f * coulomb)
        slips.append({
            "fraction": f, "mass_kg": f * coulomb, "outcome": "Success" if r["success"] else "Failure",
            "lift_slip_mm": r["lift_slip_m"] * 1e3, "total_slip_mm": r["slip_m"] * 1e3,
        })
    return {
        "mu": mu, "grip_n": g["grip_force_n"], "lift_accel_m_s2": a, "coulomb_kg": coulomb,
        "coulomb_rest_kg": mu * 2 * g["grip_force_n"] / G, "threshold_kg": bracket[0], "bracket_kg": bracket, "slips": slips,
    }


def incline_creep(scene, mu, tilt_deg, rate=20.0, hold=1.0):
    torsion = mu * continuum_lever(patch(scene))
    h = BOX_MM[0] / 1000
    m = mujoco.MjModel.from_xml_string(model_xml(scene, scene["object"]["mass_kg"], mu, mu, torsion, gripper=False, support_mu=mu, box_z=h / 2 + 0.0002))
    d = mujoco.MjData(m)
    dt = m.opt.timestep
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "box")

    def gravity(deg):
        s, c = math.sin(math.radians(deg)), math.cos(math.radians(deg))
        m.opt.gravity[:] = [0, -G * s, -G * c]

    gravity(0)
    for _ in range(int(0.2 / dt)):
        mujoco.mj_step(m, d)
    start = d.xpos[body].copy()
    ramp = max(1, int(math.ceil(tilt_deg / rate / dt)))
    for k in range(1, ramp + 1):
        gravity(tilt_deg * k / ramp)
        mujoco.mj_step(m, d)
    for _ in range(int(hold / dt)):
        mujoco.mj_step(m, d)
    return float(np.linalg.norm(d.xpos[body] - start))


def incline_test(scene, mu, steps):
    pred = math.degrees(math.atan(mu))
    bracket = bisect(max(pred - 10, 0), pred + 10, steps + 3, lambda deg: incline_creep(scene, mu, deg) < 0.001)
    return {"mu": mu, "predicted_deg": pred, "slide_deg": bracket[1], "bracket_deg": bracket,
            "creep_mm": incline_creep(scene, mu, bracket[0]) * 1e3}


def grip_test(scene, forces):
    rows = []
    for f in forces:
        r = box_trial(scene, scene["object"]["mass_kg"], grip=f)
        rows.append({"commanded_n": f, "readout_n": r["forces"], "outcome": "Success" if r["success"] else "Failure"})
    return rows


def rotation_test(scene, steps, offset):
    g = scene["gripper"]
    mu = max(g["pad_friction"], scene["object"]["friction"])
    a = scene["trial"].get("lift_accel_m_s2", STEP_ACCEL)
    p = patch(scene)
    r_cont = continuum_lever(p)
    r_twist = 0.5 * math.hypot(*p)
    cont = mu * 2 * g["grip_force_n"] * r_cont / ((G + a) * offset)

    def ok(mass):
        r = box_trial(scene, mass, offset=offset)
        return r["held"] and r["turned_deg"] < TURN_LIMIT_DEG

    bracket = bisect(0.25 * cont, 2.0 * cont, steps, ok)
    return {"offset_m": offset, "twist_lever_m": r_twist, "continuum_lever_m": r_cont,
            "predicted_kg": mu * 2 * g["grip_force_n"] * r_twist / ((G + a) * offset), "continuum_kg": cont,
            "threshold_kg": bracket[0], "bracket_kg": bracket}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="scenes/lab.toml")
    ap.add_argument("--out", default="mujoco_physics_check.json")
    ap.add_argument("--quick", action="store_true", help="the reduced size of graspbench's tests")
    args = ap.parse_args()
    with open(args.scene, "rb") as f:
        scene = tomllib.load(f)
    if args.quick:
        steps, fractions, forces = 5, [0.5], [5.0, 20.0]
    else:
        steps, fractions, forces = 8, [0.1, 0.25, 0.5, 0.75, 0.9], [2.0, 5.0, 10.0, 15.0, 20.0, 30.0]
    out = {
        "engine": f"mujoco {mujoco.__version__}",
        "load": load_test(scene, steps, fractions),
        "incline": [incline_test(scene, mu, steps) for mu in (0.3, 0.6, 0.9)],
        "grip": grip_test(scene, forces),
        "rotation": rotation_test(scene, steps, 0.03),
    }
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps({"load": {k: out["load"][k] for k in ("coulomb_kg", "threshold_kg")},
                      "slips": out["load"]["slips"], "incline": out["incline"], "rotation": out["rotation"]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
