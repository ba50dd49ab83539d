#!/usr/bin/env python3
"""graspbench's box grasp trial in MuJoCo, gripper only, N times in one process (the MuJoCo
side of scripts/mujoco-trial-cost).

The trial of `graspbench trial --object box:40x60x100` (theta = phi = 0: from above, the
fingers closing across the box's 60 mm width), phase for phase and second for second: the box
settles for the scene's settle_s with the gripper open above it, then the transit (the palm
carried down to the stand-off in the scene's move_s, one target per step, as graspbench's arm
carries its gripper), the guarded approach (stand-off to the grasp at the approach speed,
stopped when the palm or a finger is pushed harder than guards.approach_contact_n), the
guarded close, 0.1 s of grip, the trapezoidal lift and the hold, then graspbench's check
(both fingers press the box harder than guards.check_n) and its outcome names. Once both
fingers hold (the grip, the lift, the hold) the time step is `--held-dt` (default the
scene's integration.held_dt_s, else its dt_s), as graspbench steps; `--dt` (default the
scene's dt_s) before. The model and the controls are gripper.py's (physics_check.py's):
the same dt, box, friction, grip and servo, read from the scene file; the support under the
box is fixed (graspbench's is a sprung foam pad).

The model is built once; every trial starts from mj_resetData, so the trials are identical
and the marginal cost of one more trial is one trial's stepping and control.

Prints a JSON: the engine, the trial count, the first trial's outcome and measurements, how
many trials had that outcome, the steps per trial by phase, and the wall time of the trial
loop in this process (on a shared machine a rough figure).

Usage: trial_cost.py [--trials N] [--scene scenes/lab.toml] [--dt S] [--held-dt S]
"""

import argparse
import json
import sys
import time

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

import mujoco
import numpy as np

from gripper import BOX_MM, BoxGrasp, external_forces, steps_for

# graspbench's close wait before the lift (src/trial/phases.rs: `self.wait(0.1)`).
GRIP_WAIT_S = 0.1
# graspbench's outcome rule: a lift below this is a drop (src/trial/phases.rs).
DROPPED_LIFT_M = 0.01
# How far above the stand-off the transit starts, m (graspbench's arm starts 0.3 m above the
# pad, its stand-off 0.06 m above the grasp).
TRANSIT_RISE_M = 0.2


def build(scene):
    """The box and the gripper with the palm at the stand-off above the grasp (finger tips at
    the box's centroid plus the scene's grasp depth)."""
    t = scene["trial"]
    grasp_z = BOX_MM[0] / 2000 - t["grasp_depth_m"]
    return BoxGrasp(scene, scene["object"]["mass_kg"], palm_z=grasp_z + t["standoff_m"] + TRANSIT_RISE_M), grasp_z


def transit(grasp, grasp_z):
    """The palm carried straight down to the stand-off in the scene's move_s, fingers open,
    one target per step (graspbench's transit takes move_s too)."""
    standoff = grasp_z + grasp.scene["trial"]["standoff_m"]
    start = np.array([0.0, 0.0, standoff + TRANSIT_RISE_M])
    end = np.array([0.0, 0.0, standoff])
    n = steps_for(grasp.scene["trial"]["move_s"], grasp.dt)
    for k in range(1, n + 1):
        grasp.place(start + (end - start) * (k / n))
        grasp.open_step()


def approach(grasp, grasp_z):
    """The guarded approach straight down from the stand-off to `grasp_z`, one target per
    step (graspbench's `line_to`); True if the guard stopped it."""
    scene = grasp.scene
    t = scene["trial"]
    limit = scene["guards"]["approach_contact_n"]
    start = np.array([0.0, 0.0, grasp_z + t["standoff_m"]])
    end = np.array([0.0, 0.0, grasp_z])
    n = steps_for(t["standoff_m"] / t["approach_speed_m_s"], grasp.dt)
    geoms = [grasp.gid[name] for name in ("palm", "left", "right")]
    for k in range(1, n + 1):
        grasp.place(start + (end - start) * (k / n))
        grasp.open_step()
        if max(external_forces(grasp.m, grasp.d, geoms)) > limit:
            return True
    return False


def outcome(scene, forces, stopped, touched, lift_m):
    """graspbench's outcome of a trial (TrialOutcome), from its check and its measurements."""
    if all(f > scene["guards"]["check_n"] for f in forces):
        return "Success"
    if stopped:
        return "ApproachCollision"
    if not any(touched):
        return "EmptyClose"
    return "Dropped" if lift_m < DROPPED_LIFT_M else "Slipped"


def trial(grasp, grasp_z, dt, held_dt):
    """One trial from the model's initial state: settle, transit, guarded approach, guarded
    close (steps of `dt`), grip, lift, hold (steps of `held_dt`), check. Returns its outcome,
    measurements, steps by phase and simulated time."""
    scene = grasp.scene
    grasp.reset()
    grasp.set_dt(dt)
    marks = {}
    sim = {"t": 0.0, "steps": 0}

    def mark(phase):
        marks[phase] = grasp.steps - sum(marks.values())
        sim["t"] += (grasp.steps - sim["steps"]) * grasp.dt
        sim["steps"] = grasp.steps

    grasp.settle()
    mark("settle")
    rest_z = grasp.box_z()
    transit(grasp, grasp_z)
    mark("transit")
    stopped = approach(grasp, grasp_z)
    mark("approach")
    tripped = grasp.close()
    mark("close")
    grasp.set_dt(held_dt)
    grasp.wait(GRIP_WAIT_S)
    mark("grip")
    touched = [tripped[i] or grasp.finger_force(i) > 0.0 for i in range(2)]
    held_at = grasp.in_palm().copy()
    grasp.lift(np.array([0.0, 0.0, grasp_z]))
    mark("lift")
    grasp.wait(scene["trial"]["hold_s"])
    mark("hold")
    forces = [grasp.finger_force(i) for i in range(2)]
    lift_m = grasp.box_z() - rest_z
    return {
        "outcome": outcome(scene, forces, stopped, touched, lift_m),
        "finger_forces_n": forces,
        "lift_m": lift_m,
        "slip_m": float(np.linalg.norm(grasp.in_palm() - held_at)),
        "approach_stopped_early": stopped,
        "touched": touched,
        "steps": grasp.steps,
        "phase_steps": marks,
        "sim_s": sim["t"],
        "dt_s": dt,
        "held_dt_s": held_dt,
    }


def run_trials(grasp, grasp_z, count, dt, held_dt):
    """`count` trials one after the other; the list of their results."""
    return [trial(grasp, grasp_z, dt, held_dt) for _ in range(count)]


def summary(results, loop_s, build_s):
    """The JSON the script prints: the first trial's result, how many trials agreed with its
    outcome, and the wall times."""
    first = results[0]
    same = sum(r["outcome"] == first["outcome"] for r in results)
    return {
        "engine": f"mujoco {mujoco.__version__}",
        "trials": len(results),
        "same_outcome": same,
        **first,
        "build_s": build_s,
        "trial_loop_s": loop_s,
        "wall_ms_per_trial": loop_s / len(results) * 1e3,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="scenes/lab.toml")
    ap.add_argument("--trials", type=int, default=1)
    ap.add_argument("--dt", type=float, help="the time step until both fingers hold, s (default the scene's dt_s)")
    ap.add_argument("--held-dt", type=float, help="the time step once they hold, s (default the scene's held_dt_s, else dt_s)")
    args = ap.parse_args()
    if args.trials < 1:
        print(f"trial_cost.py: --trials must be at least 1 (got {args.trials})", file=sys.stderr)
        return 2
    with open(args.scene, "rb") as f:
        scene = tomllib.load(f)
    integ = scene["integration"]
    dt = args.dt or integ["dt_s"]
    held_dt = args.held_dt or integ.get("held_dt_s", dt)
    if not (0 < dt <= 0.05 and 0 < held_dt <= 0.05):
        print(f"trial_cost.py: time steps must be more than 0 and at most 0.05 s (got {dt}, {held_dt})", file=sys.stderr)
        return 2
    started = time.perf_counter()
    grasp, grasp_z = build(scene)
    built = time.perf_counter()
    results = run_trials(grasp, grasp_z, args.trials, dt, held_dt)
    done = time.perf_counter()
    print(json.dumps(summary(results, done - built, built - started), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
