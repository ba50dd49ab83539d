#!/usr/bin/env python3
"""MuJoCo's validated time step: the largest of a list of steps at which MuJoCo passes every
criterion of graspbench's physics check (src/experiment/physics_check.rs, `PhysicsCheck::check`)
with the same bounds, on physics_check.py's tests at full size:

- load: the drop threshold within 10% of Coulomb's (with the lift's acceleration), and at half
  the limit a Success with at most 1.2 mm of slip;
- incline: the sliding angle within 2 degrees of atan mu, for mu = 0.3, 0.6, 0.9;
- grip: every finger's readout within 5% of the commanded force;
- rotation: the torsional threshold within 25% of the four-corner twist model (graspbench's
  bound, against the same prediction).

graspbench's rest test (a resting contact force of m g) has no MuJoCo counterpart here. One
step throughout (MuJoCo's trial then runs at it before and after the grip holds).

Prints a JSON: every step tried with its criteria, and `validated_dt_s`: the largest step that
passes with every smaller step tried passing too (None if the smallest fails); a larger step
that passes after one that failed is luck, not a validation.
Used by compare_cost.py (`--mujoco-dt search`).

Usage: validated_step.py [--scene scenes/lab.toml] [--steps 0.002,0.004,...]
"""

import argparse
import copy
import json
import math
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

import physics_check as pc

STEPS = (0.002, 0.003, 0.004, 0.005, 0.006, 0.008, 0.01)


def criteria(out):
    """graspbench's criteria on one MuJoCo physics check: a list of (name, pass, detail)."""
    rows = []
    load = out["load"]
    err = load["threshold_kg"] / load["coulomb_kg"] - 1
    rows.append(("load: drop threshold", abs(err) <= 0.10, f"{load['threshold_kg']:.3f} kg against {load['coulomb_kg']:.3f} kg ({err:+.1%})"))
    for s in load["slips"]:
        if abs(s["fraction"] - 0.5) < 1e-9:
            rows.append(("load: slip at half the limit", s["outcome"] == "Success" and s["total_slip_mm"] <= 1.2,
                         f"{s['outcome']}, {s['total_slip_mm']:.2f} mm"))
    for r in out["incline"]:
        rows.append((f"incline: mu = {r['mu']}", abs(r["slide_deg"] - r["predicted_deg"]) <= 2.0,
                     f"slides at {r['slide_deg']:.2f} against {r['predicted_deg']:.2f} deg"))
    for r in out["grip"]:
        worst = max(abs(f / r["commanded_n"] - 1) for f in r["readout_n"])
        rows.append((f"grip: {r['commanded_n']} N", worst <= 0.05, f"readout {r['readout_n'][0]:.2f}, {r['readout_n'][1]:.2f} N"))
    rot = out["rotation"]
    ratio = rot["threshold_kg"] / rot["predicted_kg"]
    rows.append(("rotation: torsional threshold", abs(ratio - 1) <= 0.25, f"{rot['threshold_kg']:.3f} kg against {rot['predicted_kg']:.3f} kg"))
    return rows


def check_at(scene, dt):
    """MuJoCo's physics check (full size) with the time step `dt`: its criteria."""
    s = copy.deepcopy(scene)
    s["integration"]["dt_s"] = dt
    out = {
        "load": pc.load_test(s, 8, [0.5]),
        "incline": [pc.incline_test(s, mu, 8) for mu in (0.3, 0.6, 0.9)],
        "grip": pc.grip_test(s, [2.0, 5.0, 10.0, 15.0, 20.0, 30.0]),
        "rotation": pc.rotation_test(s, 8, 0.03),
    }
    return criteria(out)


def search(scene, steps=STEPS):
    """Every step of `steps` with its criteria, and the largest that passes them all."""
    tried = []
    for dt in sorted(steps):
        rows = check_at(scene, dt)
        tried.append({"dt_s": dt, "pass": bool(all(r[1] for r in rows)),
                      "criteria": [{"name": n, "pass": bool(p), "detail": d} for n, p, d in rows]})
    validated = None
    for t in tried:  # the largest step with every smaller one passing too
        if not t["pass"]:
            break
        validated = t["dt_s"]
    return {"engine": f"mujoco {pc.mujoco.__version__}", "tried": tried, "validated_dt_s": validated}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="scenes/lab.toml")
    ap.add_argument("--steps", default=",".join(map(str, STEPS)), help="the steps to try, s, comma-separated")
    args = ap.parse_args()
    try:
        steps = [float(x) for x in args.steps.split(",")]
    except ValueError:
        print(f"validated_step.py: --steps '{args.steps}' is not a list of numbers", file=sys.stderr)
        return 2
    if not steps or any(not (0 < s <= 0.05) or math.isnan(s) for s in steps):
        print("validated_step.py: every step must be more than 0 and at most 0.05 s", file=sys.stderr)
        return 2
    with open(args.scene, "rb") as f:
        scene = tomllib.load(f)
    print(json.dumps(search(scene, steps), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
