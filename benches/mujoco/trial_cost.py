#!/usr/bin/env python3
"""graspbench's box grasp trial in MuJoCo, gripper only, N times in one process (the MuJoCo
side of scripts/mujoco-trial-cost).

The trial of `graspbench trial --object box:40x60x100 --mount free` (theta = phi = 0: from
above, the fingers closing across the box's 60 mm width): the box settles for the scene's
settle_s with the gripper open at the stand-off, then the guarded approach (stand-off to the
grasp at the approach speed, stopped when the palm or a finger is pushed harder than
guards.approach_contact_n), the guarded close, 0.1 s of grip, the trapezoidal lift and the
hold, then graspbench's check (both fingers press the box harder than guards.check_n) and
its outcome names. There is no transit: the gripper starts at the stand-off, like
graspbench's free gripper. The model and the controls are gripper.py's (physics_check.py's):
the same dt, box, friction, grip and servo, read from the scene file; the support under the
box is fixed (graspbench's is a sprung foam pad).

The model is built once; every trial starts from mj_resetData, so the trials are identical
and the marginal cost of one more trial is one trial's stepping and control.

Prints a JSON: the engine, the trial count, the first trial's outcome and measurements, how
many trials had that outcome, the steps per trial by phase, and the wall time of the trial
loop in this process (on a shared machine a rough figure).

Usage: trial_cost.py [--trials N] [--scene scenes/lab.toml]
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


def build(scene):
    """The box and the gripper with the palm at the stand-off above the grasp (finger tips at
    the box's centroid plus the scene's grasp depth)."""
    t = scene["trial"]
    grasp_z = BOX_MM[0] / 2000 - t["grasp_depth_m"]
    return BoxGrasp(scene, scene["object"]["mass_kg"], palm_z=grasp_z + t["standoff_m"]), grasp_z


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


def trial(grasp, grasp_z):
    """One trial from the model's initial state: settle, guarded approach, guarded close,
    grip, lift, hold, check. Returns its outcome, measurements and steps by phase."""
    scene = grasp.scene
    grasp.reset()
    marks = {}

    def mark(phase):
        marks[phase] = grasp.steps - sum(marks.values())

    grasp.settle()
    mark("settle")
    rest_z = grasp.box_z()
    stopped = approach(grasp, grasp_z)
    mark("approach")
    tripped = grasp.close()
    mark("close")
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
    }


def run_trials(grasp, grasp_z, count):
    """`count` trials one after the other; the list of their results."""
    return [trial(grasp, grasp_z) for _ in range(count)]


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
    args = ap.parse_args()
    if args.trials < 1:
        print(f"trial_cost.py: --trials must be at least 1 (got {args.trials})", file=sys.stderr)
        return 2
    with open(args.scene, "rb") as f:
        scene = tomllib.load(f)
    started = time.perf_counter()
    grasp, grasp_z = build(scene)
    built = time.perf_counter()
    results = run_trials(grasp, grasp_z, args.trials)
    done = time.perf_counter()
    print(json.dumps(summary(results, done - built, built - started), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
