#!/usr/bin/env python3
"""MuJoCo on graspbench's physics check (`graspbench physics-check --mujoco FILE`).

The same tests as src/experiment/physics_check.rs, with the same box (40 x 60 x 100 mm,
h x w x l), the same grip (a force-limited position servo closing each finger, then a
constant grip force), the same friction (pads 0.9, box 0.8, combined by the maximum, which
is MuJoCo's rule too) and the same trapezoidal lift profile, in MuJoCo with elliptic
friction cones (impratio 10). The scene values are read from the scene file (TOML) so both
engines run one configuration. The pad under the box is a fixed table here (rapier's is a
sprung foam pad); the gripper is a mocap palm carrying two slide-jointed fingers. The model
and the grasp's controls are gripper.py's (shared with trial_cost.py).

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

from gripper import BOX_MM, G, STEP_ACCEL, BoxGrasp, continuum_lever, model_xml, patch

TURN_LIMIT_DEG = 5.0


def quat_angle_deg(q):
    return math.degrees(2 * math.acos(min(1.0, abs(q[0]))))


def box_trial(scene, mass, offset=0.0, grip=None):
    """One grasp of the box from above: settle, close, wait 0.1 s, lift, hold; like graspbench's."""
    t = scene["trial"]
    grasp = BoxGrasp(scene, mass, grip=grip)
    h = BOX_MM[0] / 1000
    # The grasp aims `offset` along the box's length (y) at its centroid height.
    palm0 = np.array([0.0, offset, h / 2])
    grasp.place(palm0)
    grasp.settle()
    grasp.close()
    grasp.wait(0.1)
    held_at = grasp.in_palm().copy()
    held_quat = grasp.box_quat()
    rest_z = grasp.box_z()
    grasp.lift(palm0)
    lift_slip = float(np.linalg.norm(grasp.in_palm() - held_at))
    grasp.wait(t["hold_s"])
    forces = [grasp.finger_force(i) for i in range(2)]
    rel = np.zeros(4)
    neg = np.zeros(4)
    mujoco.mju_negQuat(neg, held_quat)
    mujoco.mju_mulQuat(rel, neg, grasp.box_quat())
    lifted = grasp.box_z() - rest_z
    slip = float(np.linalg.norm(grasp.in_palm() - held_at))
    success = all(f > scene["guards"]["check_n"] for f in forces)
    return {
        "success": success,
        # graspbench's HOLD_SLIP_M: a box over the limit slips while the lift accelerates.
        "held": success and lifted > 0.5 * t["lift_height_m"] and slip < 0.005,
        "forces": forces,
        "lift_slip_m": lift_slip,
        "slip_m": slip,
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
