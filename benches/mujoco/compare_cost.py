#!/usr/bin/env python3
"""graspbench against MuJoCo on the same box grasp: instructions and wall time per trial
(run by scripts/mujoco-trial-cost, which sets up the virtual environment and the build).

Instructions per trial are callgrind's, the marginal cost of N more trials in one process:
(Ir of N+1 trials - Ir of 1 trial) / N, so process start-up, model loading and Python's
imports cancel out. graspbench runs `trial --object box:40x60x100 --repeat K` with the arm
and with `--mount free`; MuJoCo runs trial_cost.py (the gripper alone, the same phases, dt
and scene values). MuJoCo's figure is the whole trial: MuJoCo's step plus the Python loop
that drives the fingers and reads the contact forces, as a MuJoCo user runs it; the
inclusive cost of mj_step alone is printed beside it.

The wall-time ratio alternates the engines: K pairs, each running graspbench (arm, then free
gripper) and then MuJoCo in fresh processes, each with 1 and with N+1 trials; a trial's wall
time is the marginal (t of N+1 - t of 1) / N. On a shared machine wall time swings; the
instruction counts are the number to quote.

Usage: compare_cost.py [--trials N] [--pairs K] [--scene FILE] [--no-wall] [--out FILE]
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
OBJECT = "box:40x60x100"
ENGINES = ("graspbench_arm", "graspbench_free", "mujoco")
LABELS = {
    "graspbench_arm": "graspbench, arm (PUMA 560)",
    "graspbench_free": "graspbench, free gripper",
    "mujoco": "MuJoCo, gripper only",
}
# Python's hash seed and one BLAS thread keep the MuJoCo process's instruction count repeatable.
QUIET_ENV = {"PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


class BenchError(Exception):
    """A run failed or its result makes the comparison meaningless; the message says which."""


def command(engine, trials, args):
    """The command line that runs `trials` trials of `engine` and prints a JSON."""
    if engine == "mujoco":
        return [args.python, str(HERE / "trial_cost.py"), "--trials", str(trials), "--scene", args.scene]
    mount = "arm" if engine == "graspbench_arm" else "free"
    return [args.graspbench, "trial", "--object", OBJECT, "--scene", args.scene, "--mount", mount,
            "--repeat", str(trials), "--json"]


def run(cmd, prefix=()):
    """Runs `cmd` (after `prefix`, e.g. valgrind) in a fresh process; its JSON output and wall
    time in seconds. A failing run raises BenchError with its stderr."""
    env = {**os.environ, **QUIET_ENV}
    started = time.perf_counter()
    proc = subprocess.run([*prefix, *cmd], capture_output=True, text=True, env=env, cwd=ROOT)
    wall = time.perf_counter() - started
    if proc.returncode != 0:
        raise BenchError(f"`{' '.join(cmd)}` failed (exit {proc.returncode}):\n{proc.stderr.strip()}")
    try:
        return json.loads(proc.stdout), wall
    except json.JSONDecodeError as e:
        raise BenchError(f"`{' '.join(cmd)}` printed no JSON ({e}):\n{proc.stdout[:500]}") from e


def callgrind(cmd, out_file):
    """Runs `cmd` under callgrind; its JSON, the total instructions (the out file's `totals:`
    line) and the inclusive instructions of mj_step (None if the program has none)."""
    result, _ = run(cmd, ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}"])
    text = Path(out_file).read_text(errors="replace")
    found = re.search(r"^totals:\s+(\d+)", text, re.M) or re.search(r"^summary:\s+(\d+)", text, re.M)
    if not found:
        raise BenchError(f"no totals in the callgrind file {out_file}")
    return result, int(found.group(1)), mj_step_inclusive(out_file)


def mj_step_inclusive(out_file):
    """The inclusive instructions of mj_step in a callgrind file (callgrind_annotate), or None."""
    annotated = subprocess.run(["callgrind_annotate", "--inclusive=yes", str(out_file)],
                               capture_output=True, text=True).stdout
    for line in annotated.splitlines():
        if re.search(r":mj_step \[", line):
            return int(line.split()[0].replace(",", ""))
    return None


def marginal(many, one, n):
    """The marginal cost of one trial: (cost of n + 1 trials - cost of 1) / n."""
    return (many - one) / n


def check_outcome(engine, result, scene_lift_m):
    """Raises BenchError unless the trial succeeded with the box lifted (more than half the
    lift height) and, for MuJoCo, every trial had the same outcome."""
    lifted = result.get("lift_m", 0.0)
    if result.get("outcome") != "Success" or lifted < 0.5 * scene_lift_m:
        raise BenchError(f"{LABELS[engine]}: the box grasp did not succeed (outcome {result.get('outcome')}, "
                         f"lift {lifted * 1e3:.1f} mm of {scene_lift_m * 1e3:.0f} mm): the comparison would be meaningless")
    if engine == "mujoco" and result["same_outcome"] != result["trials"]:
        raise BenchError(f"MuJoCo: only {result['same_outcome']} of {result['trials']} trials had the first one's outcome")


def instructions(args, scene_lift_m, workdir):
    """Callgrind's instructions per trial for each engine, with the outcome and steps of its
    trial: a dict by engine."""
    n = args.trials
    rows = {}
    for engine in ENGINES:
        runs = {}
        for trials in (1, n + 1):
            print(f"  callgrind: {LABELS[engine]}, {trials} trial(s) ...", file=sys.stderr, flush=True)
            started = time.perf_counter()
            result, total, step = callgrind(command(engine, trials, args), Path(workdir) / f"{engine}.{trials}.out")
            runs[trials] = {"ir": total, "mj_step_ir": step, "seconds": time.perf_counter() - started}
        check_outcome(engine, result, scene_lift_m)
        one, many = runs[1], runs[n + 1]
        row = {
            "ir_1_trial": one["ir"], f"ir_{n + 1}_trials": many["ir"],
            "ir_per_trial": marginal(many["ir"], one["ir"], n),
            "callgrind_s": one["seconds"] + many["seconds"],
            "outcome": result["outcome"], "steps": result["steps"], "glided_steps": result.get("glided_steps", 0),
            "finger_forces_n": result["finger_forces_n"], "lift_m": result["lift_m"], "slip_m": result["slip_m"],
        }
        if engine == "mujoco":
            row["engine"] = result["engine"]
            row["mj_step_ir_per_trial"] = marginal(many["mj_step_ir"], one["mj_step_ir"], n)
            row["phase_steps"] = result["phase_steps"]
        rows[engine] = row
    return rows


def wall_pairs(args):
    """The alternated wall-time pairs, after one untimed warm-up run of each engine: for each
    pair, every engine's marginal wall time per trial (fresh processes of 1 and N+1 trials,
    graspbench first) and the ratios MuJoCo / graspbench; also each process's own per-trial
    time (graspbench's median, MuJoCo's loop / trials), which has no process start-up in it."""
    n = args.trials
    for engine in ENGINES:  # a warm-up: the first run of each reads its files from disk
        run(command(engine, 1, args))
    pairs = []
    for _ in range(args.pairs):
        pair = {}
        for engine in ENGINES:
            _, t1 = run(command(engine, 1, args))
            result, tn = run(command(engine, n + 1, args))
            inside = result["wall_ms_per_trial"] if engine == "mujoco" else result["median_wall_ms"]
            pair[engine] = {"marginal_ms": marginal(tn, t1, n) * 1e3, "in_process_ms": inside}
        for engine in ENGINES[:2]:
            pair[f"ratio_mujoco_over_{engine}"] = pair["mujoco"]["marginal_ms"] / pair[engine]["marginal_ms"]
            pair[f"in_process_ratio_mujoco_over_{engine}"] = pair["mujoco"]["in_process_ms"] / pair[engine]["in_process_ms"]
        pairs.append(pair)
    return pairs


def spread(values):
    """Median, minimum and maximum of `values`."""
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def ratios(rows):
    """Instruction ratios MuJoCo / graspbench, for the whole trial and for mj_step alone."""
    mj = rows["mujoco"]
    return {
        f"mujoco_over_{e}": {"whole_trial": mj["ir_per_trial"] / rows[e]["ir_per_trial"],
                             "mj_step_only": mj["mj_step_ir_per_trial"] / rows[e]["ir_per_trial"]}
        for e in ENGINES[:2]
    }


def print_instructions(rows, n):
    """The instruction table."""
    print(f"\nInstructions per trial (callgrind; marginal: (Ir of {n + 1} trials - Ir of 1) / {n})")
    print(f"{'engine':<36} {'Ir, 1 trial':>13} {f'Ir, {n + 1} trials':>14} {'per trial':>11} {'steps (glided)':>15}  outcome")
    for e in ENGINES:
        r = rows[e]
        label = f"{LABELS[e]} ({r['engine']})" if e == "mujoco" else LABELS[e]
        print(f"{label:<36} {r['ir_1_trial'] / 1e6:>11.1f} M {r[f'ir_{n + 1}_trials'] / 1e6:>12.1f} M "
              f"{r['ir_per_trial'] / 1e6:>9.1f} M {r['steps']:>8} ({r['glided_steps']:>3})  {r['outcome']}, "
              f"forces {r['finger_forces_n'][0]:.2f}/{r['finger_forces_n'][1]:.2f} N, lift {r['lift_m'] * 1e3:.1f} mm")
    print(f"{'  of it in mj_step':<36} {'':>13} {'':>14} {rows['mujoco']['mj_step_ir_per_trial'] / 1e6:>9.1f} M"
          "   (the rest: the Python loop driving the fingers, reading contact forces)")


def print_ratios(r):
    """The instruction ratios."""
    print("\nRatio of instructions per trial, MuJoCo gripper only / graspbench:")
    print(f"{'':<34} {'whole trial':>12} {'mj_step only':>13}")
    for e, label in (("graspbench_arm", "/ graspbench with the arm"), ("graspbench_free", "/ graspbench free gripper")):
        x = r[f"mujoco_over_{e}"]
        print(f"  {label:<32} {x['whole_trial']:>12.2f} {x['mj_step_only']:>13.2f}")


def print_wall(pairs, n):
    """The wall-time pairs and their spread."""
    print(f"\nWall time per trial, {len(pairs)} alternated pairs (fresh processes; marginal: "
          f"(t of {n + 1} trials - t of 1) / {n}; in-process: each program's own per-trial time)")
    print(f"{'pair':<5} {'gb arm ms':>10} {'gb free ms':>11} {'MuJoCo ms':>10} {'MJ/arm':>8} {'MJ/free':>8}"
          f" {'in-process MJ/arm':>18} {'MJ/free':>8}")
    for k, p in enumerate(pairs, 1):
        print(f"{k:<5} {p['graspbench_arm']['marginal_ms']:>10.2f} {p['graspbench_free']['marginal_ms']:>11.2f} "
              f"{p['mujoco']['marginal_ms']:>10.2f} {p['ratio_mujoco_over_graspbench_arm']:>8.2f} "
              f"{p['ratio_mujoco_over_graspbench_free']:>8.2f} {p['in_process_ratio_mujoco_over_graspbench_arm']:>18.2f} "
              f"{p['in_process_ratio_mujoco_over_graspbench_free']:>8.2f}")
    for key, label in (("ratio_mujoco_over_graspbench_arm", "MuJoCo / graspbench arm, marginal"),
                       ("ratio_mujoco_over_graspbench_free", "MuJoCo / graspbench free, marginal"),
                       ("in_process_ratio_mujoco_over_graspbench_arm", "MuJoCo / graspbench arm, in-process"),
                       ("in_process_ratio_mujoco_over_graspbench_free", "MuJoCo / graspbench free, in-process")):
        s = spread([p[key] for p in pairs])
        print(f"  {label:<38} median {s['median']:.2f} (min {s['min']:.2f}, max {s['max']:.2f})")
    if any(p[e]["marginal_ms"] <= 0 for p in pairs for e in ENGINES):
        print("  (a marginal at or below 0 ms: that process of 1 trial took longer than the one of "
              f"{n + 1}, start-up noise; the in-process times have no start-up in them)")
    print(f"  Warning: wall time on a shared machine swings (load average now {os.getloadavg()[0]:.2f} on "
          f"{os.cpu_count()} cores); the instruction counts above are the number.")


def lift_height(scene_file):
    """The scene's lift height, m (for the outcome check)."""
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    with open(scene_file, "rb") as f:
        return tomllib.load(f)["trial"]["lift_height_m"]


def git_commit():
    """The commit the source tree is at (with `-dirty` if it has changes), or None."""
    out = subprocess.run(["git", "describe", "--always", "--dirty", "--abbrev=12"], capture_output=True, text=True, cwd=ROOT)
    return out.stdout.strip() or None


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=5, help="N: the marginal is over N more trials (default 5)")
    ap.add_argument("--pairs", type=int, default=5, help="K alternated wall-time pairs (default 5)")
    ap.add_argument("--scene", default="scenes/lab.toml", help="the scene file, for both engines")
    ap.add_argument("--no-wall", action="store_true", help="skip the wall-time pairs")
    ap.add_argument("--out", help="write the results as JSON here")
    ap.add_argument("--graspbench", default=str(ROOT / "target/release/graspbench"))
    ap.add_argument("--python", default=sys.executable, help="the interpreter with mujoco and numpy")
    args = ap.parse_args()
    if args.trials < 1 or args.pairs < 1:
        ap.error("--trials and --pairs must be at least 1")
    args.scene = str(Path(args.scene).resolve())
    return args


def main():
    sys.stdout.reconfigure(line_buffering=True)
    args = parse_args()
    n = args.trials
    started = time.perf_counter()
    try:
        scene_lift = lift_height(args.scene)
        with tempfile.TemporaryDirectory(prefix="mujoco-trial-cost.") as workdir:
            rows = instructions(args, scene_lift, workdir)
        pairs = [] if args.no_wall else wall_pairs(args)
    except (BenchError, OSError, KeyError) as e:
        print(f"mujoco-trial-cost: {e}", file=sys.stderr)
        return 1
    out = {
        "object": OBJECT, "scene": args.scene, "trials": n, "source_commit": git_commit(),
        "instructions": rows, "instruction_ratios": ratios(rows),
        "wall": None if args.no_wall else {
            "method": f"marginal: (t of {n + 1} trials - t of 1) / {n}, fresh processes, graspbench (arm, free) then MuJoCo, "
                      "after one warm-up run of each; in_process: graspbench's median trial, MuJoCo's trial loop / trials",
            "pairs": pairs,
            "ratios": {k: spread([p[k] for p in pairs]) for k in pairs[0] if k.startswith(("ratio", "in_process_ratio"))},
            "load_average_1min": os.getloadavg()[0], "cpus": os.cpu_count(),
        },
        "seconds": None,
    }
    print_instructions(rows, n)
    print_ratios(out["instruction_ratios"])
    if not args.no_wall:
        print_wall(pairs, n)
    out["seconds"] = time.perf_counter() - started
    print(f"\n(took {out['seconds']:.0f} s; source tree at {out['source_commit']})")
    if args.out:
        tmp = Path(args.out).with_suffix(Path(args.out).suffix + ".tmp")
        tmp.write_text(json.dumps(out, indent=1) + "\n")
        tmp.replace(args.out)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
