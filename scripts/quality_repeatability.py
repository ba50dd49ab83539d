#!/usr/bin/env python3
"""The grasp quality's repeatability and its agreement with success (README, "Grasp quality").

Every grasp (one of the paper's six objects, an approach (θ, φ) of a small grid) is repeated
`--repeats` times, each repeat with the object put down slightly differently: an offset from
the pad's centre drawn from N(0, `--jitter-mm`²) in x and y and a yaw from N(0,
`--jitter-deg`²), from NumPy's generator seeded with `--seed` (so the same command gives the
same trials). Each trial is `graspbench trial --json`. Printed, per scene:

* repeatability: the standard deviation of the quality over a grasp's repeats, pooled over the
  grasps (the square root of the mean within-grasp variance), beside the standard deviation
  of the quality over all trials; and the same pooled over the grasps that succeeded on every
  repeat (the ramp's own noise, without success flipping to failure);
* agreement: over every ordered pair (i, j) of two different repeats of one grasp, the AUC of
  repeat i's quality predicting repeat j's success, beside the AUC of repeat i's success
  (0/1) predicting it, each with a 95% bootstrap interval over grasps (`--boot` resamples);
* cost: the ramp's physics steps (`quality_steps`) against the trial's own steps, over the
  successful trials.

Usage: python3 scripts/quality_repeatability.py [--bin target/debug/graspbench]
       [--scenes scenes/lab.toml scenes/lab-v2.toml] [--repeats 5]
"""

import argparse
import itertools
import json
import subprocess
import sys

import numpy as np

OBJECTS = ["balsa_block", "eraser", "flashlight", "screwdriver", "spool", "stapler"]
THETAS = [0.0, 15.0, 30.0, 45.0]
PHIS = [0.0, 20.0]


def trial(binary, scene, name, theta, phi, xy, yaw):
    command = [binary, "trial", "--scene", scene, "--object", name, "--theta", str(theta), "--phi", str(phi),
               f"--xy={xy[0]:.6f},{xy[1]:.6f}", "--yaw", f"{yaw:.4f}", "--json"]
    out = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    report = json.loads(out)
    return report["outcome"] == "Success", report["quality"], report["steps"], report["quality_steps"], report["wall_ms"]


def auc(scores, labels):
    """Mann–Whitney AUC of `scores` for the positives of `labels` (ties count one half)."""
    scores, labels = np.asarray(scores, float), np.asarray(labels, bool)
    pos, neg = scores[labels], scores[~labels]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    greater = (pos[:, None] > neg[None, :]).sum()
    ties = (pos[:, None] == neg[None, :]).sum()
    return (greater + 0.5 * ties) / (len(pos) * len(neg))


def pairs(grasps):
    """(quality_i, success_i, success_j) over ordered pairs of different repeats, per grasp."""
    out = []
    for runs in grasps:
        rows = [(runs[i][1], float(runs[i][0]), runs[j][0]) for i, j in itertools.permutations(range(len(runs)), 2)]
        out.append(rows)
    return out


def bootstrap(per_grasp, score_column, boot, rng):
    """AUC over all grasps' pairs and its 95% percentile interval over grasps resampled."""
    def value(groups):
        rows = [r for g in groups for r in g]
        return auc([r[score_column] for r in rows], [r[2] for r in rows])
    estimate = value(per_grasp)
    draws = [value([per_grasp[k] for k in rng.integers(0, len(per_grasp), len(per_grasp))]) for _ in range(boot)]
    draws = [d for d in draws if np.isfinite(d)]
    return estimate, np.percentile(draws, 2.5), np.percentile(draws, 97.5)


def measure(args, scene, rng):
    grasps = []
    for name, theta, phi in itertools.product(OBJECTS, THETAS, PHIS):
        runs = []
        for _ in range(args.repeats):
            xy = rng.normal(0.0, args.jitter_mm / 1000.0, 2)
            yaw = rng.normal(0.0, args.jitter_deg)
            runs.append(trial(args.bin, scene, name, theta, phi, xy, yaw))
        grasps.append(runs)
    return grasps


def report(scene, grasps, args, rng):
    q = np.array([[r[1] for r in runs] for runs in grasps])
    s = np.array([[r[0] for r in runs] for runs in grasps])
    always = s.all(axis=1)
    pooled = np.sqrt(q.var(axis=1, ddof=1).mean())
    pooled_success = np.sqrt(q[always].var(axis=1, ddof=1).mean()) if always.any() else float("nan")
    print(f"## {scene}: {len(grasps)} grasps × {args.repeats} repeats, jitter {args.jitter_mm} mm, {args.jitter_deg}°")
    print(f"success rate {s.mean():.3f}; grasps succeeding on every repeat {always.sum()}, on none {(~s.any(axis=1)).sum()}")
    print(f"quality: mean {q.mean():.3f}, sd over all trials {q.std(ddof=1):.3f}; of the successes: mean {q[s].mean():.3f}, "
          f"sd {q[s].std(ddof=1):.3f}, share below 1 {np.mean(q[s] < 1.0):.3f}")
    print(f"repeatability: within-grasp sd {pooled:.3f} (all grasps), {pooled_success:.3f} (the {always.sum()} always-successful)")
    per_grasp = pairs(grasps)
    for label, column in (("quality", 0), ("success", 1)):
        est, lo, hi = bootstrap(per_grasp, column, args.boot, rng)
        print(f"AUC of repeat i's {label} for repeat j's success: {est:.3f} [{lo:.3f}, {hi:.3f}]")
    steps = np.array([r[2] for runs in grasps for r in runs if r[0]])
    ramp = np.array([r[3] for runs in grasps for r in runs if r[0]])
    if len(ramp):
        print(f"cost over {len(ramp)} successful trials: ramp steps mean {ramp.mean():.1f} (max {ramp.max()}), "
              f"trial steps mean {steps.mean():.1f}: {ramp.sum() / steps.sum():.3f} extra steps per step")
    print()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bin", default="target/debug/graspbench")
    parser.add_argument("--scenes", nargs="+", default=["scenes/lab.toml", "scenes/lab-v2.toml"])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--jitter-mm", type=float, default=3.0)
    parser.add_argument("--jitter-deg", type=float, default=3.0)
    parser.add_argument("--boot", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=34)
    args = parser.parse_args()
    if args.repeats < 2:
        sys.exit("--repeats must be at least 2 (a repeat needs another run of the same grasp)")
    for scene in args.scenes:
        rng = np.random.default_rng(args.seed)
        report(scene, measure(args, scene, rng), args, rng)


if __name__ == "__main__":
    main()
