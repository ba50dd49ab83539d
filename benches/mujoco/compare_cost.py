#!/usr/bin/env python3
"""graspbench against MuJoCo on the same box grasp: instructions and wall time per trial
(run by scripts/mujoco-trial-cost, which sets up the virtual environment and the build).

Instructions per trial are callgrind's, the marginal cost of N more trials in one process:
(Ir of N+1 trials - Ir of 1 trial) / N, so process start-up, model loading and Python's
imports cancel out. graspbench runs `trial --object box:40x60x100 --repeat K` with the arm
and with `--mount free`; MuJoCo runs trial_cost.py (the gripper alone, the same phases and
simulated durations, the same scene values). Each engine's whole trial includes its
controller (MuJoCo's: the Python loop that drives the fingers and reads the contact forces,
as a MuJoCo user runs it); the engine alone is the inclusive cost of its step function
(MuJoCo's mj_step, rapier's PhysicsPipeline::step, inlined into its step_inner), counted apart by callgrind_annotate, and
the engine-only ratio compares those two.

Two configurations: at an equal step (both engines 2 ms throughout: graspbench's scene
without its held step) and at each engine's validated step (graspbench's scene as it is, the
held step included, checked by `graspbench physics-check`; MuJoCo at --mujoco-dt, by default
the largest step at which it passes every criterion of the physics check, which
validated_step.py searches first).

The wall-time ratio alternates the engines: K pairs, each running graspbench (arm, then free
gripper) and then MuJoCo in fresh processes, each with 1 and with N+1 trials; a trial's wall
time is the marginal (t of N+1 - t of 1) / N. On a shared machine wall time swings; the
instruction counts are the number to quote.

Usage: compare_cost.py [--trials N] [--pairs K] [--scene FILE] [--mujoco-dt S] [--mujoco-held-dt S] [--no-wall] [--out FILE]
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


CONFIGS = ("equal_step", "validated_step")
CONFIG_LABELS = {"equal_step": "equal step", "validated_step": "validated steps"}
# The inclusive cost of each engine's step function (callgrind_annotate's function names).
# rapier 0.36's PhysicsPipeline::step is inlined into its step_inner (substep.rs), which is the
# whole step.
ENGINE_STEP = {"mujoco": r":mj_step \[", "graspbench": r"PhysicsPipeline>::step_inner \["}


def mujoco_validated_dt(args):
    """MuJoCo's validated step: --mujoco-dt, or validated_step.py's search on the scene (with
    its table of criteria); BenchError if no step passes."""
    if args.mujoco_dt:
        return args.mujoco_dt, None
    print("  MuJoCo's physics check at each candidate step (validated_step.py) ...", file=sys.stderr, flush=True)
    found, _ = run([args.python, str(HERE / "validated_step.py"), "--scene", args.scene])
    if found["validated_dt_s"] is None:
        raise BenchError("MuJoCo passes the physics check at none of the steps tried: no validated step")
    return found["validated_dt_s"], found


def configurations(args, workdir):
    """Each configuration's graspbench scene file and MuJoCo time steps (dt, held dt), and the
    validated-step search (None with --mujoco-dt)."""
    text = Path(args.scene).read_text()
    equal = Path(workdir) / "equal-step.toml"
    equal.write_text(re.sub(r"(?m)^held_dt_s\s*=.*$", "", text))
    dt = scene_value(args.scene, "integration", "dt_s")
    validated, search = mujoco_validated_dt(args)
    held = args.mujoco_held_dt or validated
    return {
        "equal_step": {"scene": str(equal), "mujoco_dt": (dt, dt)},
        "validated_step": {"scene": args.scene, "mujoco_dt": (validated, held)},
    }, search


def command(engine, trials, args, config):
    """The command line that runs `trials` trials of `engine` in `config` and prints a JSON."""
    if engine == "mujoco":
        dt, held = config["mujoco_dt"]
        return [args.python, str(HERE / "trial_cost.py"), "--trials", str(trials), "--scene", args.scene,
                "--dt", repr(dt), "--held-dt", repr(held)]
    mount = "arm" if engine == "graspbench_arm" else "free"
    return [args.graspbench, "trial", "--object", OBJECT, "--scene", config["scene"], "--mount", mount,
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


def callgrind(cmd, out_file, step_pattern):
    """Runs `cmd` under callgrind; its JSON, the total instructions (the out file's `totals:`
    line) and the inclusive instructions of the engine's step function (`step_pattern`)."""
    result, _ = run(cmd, ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}"])
    text = Path(out_file).read_text(errors="replace")
    found = re.search(r"^totals:\s+(\d+)", text, re.M) or re.search(r"^summary:\s+(\d+)", text, re.M)
    if not found:
        raise BenchError(f"no totals in the callgrind file {out_file}")
    return result, int(found.group(1)), inclusive(out_file, step_pattern)


def inclusive(out_file, pattern):
    """The inclusive instructions of the first function matching `pattern` in a callgrind file
    (callgrind_annotate lists them by inclusive cost); BenchError if there is none."""
    annotated = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out_file)],
                               capture_output=True, text=True).stdout
    for line in annotated.splitlines():
        count = re.match(r"\s*([\d,]+)\s", line)
        if count and re.search(pattern, line):
            return int(count.group(1).replace(",", ""))
    raise BenchError(f"no function matching {pattern!r} in {out_file}: the engine-only count needs it")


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


def instructions(args, scene_lift_m, workdir, config, name):
    """Callgrind's instructions per trial for each engine in `config` (whole trial and engine
    step alone), with the outcome, steps and simulated time of its trial: a dict by engine."""
    n = args.trials
    rows = {}
    for engine in ENGINES:
        runs = {}
        pattern = ENGINE_STEP["mujoco" if engine == "mujoco" else "graspbench"]
        for trials in (1, n + 1):
            print(f"  callgrind, {CONFIG_LABELS[name]}: {LABELS[engine]}, {trials} trial(s) ...", file=sys.stderr, flush=True)
            started = time.perf_counter()
            out_file = Path(workdir) / f"{name}.{engine}.{trials}.out"
            result, total, step = callgrind(command(engine, trials, args, config), out_file, pattern)
            runs[trials] = {"ir": total, "step_ir": step, "seconds": time.perf_counter() - started}
        check_outcome(engine, result, scene_lift_m)
        one, many = runs[1], runs[n + 1]
        row = {
            "ir_1_trial": one["ir"], f"ir_{n + 1}_trials": many["ir"],
            "ir_per_trial": marginal(many["ir"], one["ir"], n),
            "engine_ir_per_trial": marginal(many["step_ir"], one["step_ir"], n),
            "callgrind_s": one["seconds"] + many["seconds"],
            "outcome": result["outcome"], "steps": result["steps"], "glided_steps": result.get("glided_steps", 0),
            "sim_s": result["sim_s"],
            "finger_forces_n": result["finger_forces_n"], "lift_m": result["lift_m"], "slip_m": result["slip_m"],
        }
        if engine == "mujoco":
            row["engine"] = result["engine"]
            row["phase_steps"] = result["phase_steps"]
            row["dt_s"], row["held_dt_s"] = result["dt_s"], result["held_dt_s"]
        rows[engine] = row
    return rows


def wall_pairs(args, config):
    """The alternated wall-time pairs, after one untimed warm-up run of each engine: for each
    pair, every engine's marginal wall time per trial (fresh processes of 1 and N+1 trials,
    graspbench first) and the ratios MuJoCo / graspbench; also each process's own per-trial
    time (graspbench's median, MuJoCo's loop / trials), which has no process start-up in it."""
    n = args.trials
    for engine in ENGINES:  # a warm-up: the first run of each reads its files from disk
        run(command(engine, 1, args, config))
    pairs = []
    for _ in range(args.pairs):
        pair = {}
        for engine in ENGINES:
            _, t1 = run(command(engine, 1, args, config))
            result, tn = run(command(engine, n + 1, args, config))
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
    """Instruction ratios MuJoCo / graspbench: whole trial over whole trial, mj_step over
    graspbench's whole trial, and engine over engine (mj_step over rapier's step)."""
    mj = rows["mujoco"]
    return {
        f"mujoco_over_{e}": {"whole_trial": mj["ir_per_trial"] / rows[e]["ir_per_trial"],
                             "mj_step_over_whole_trial": mj["engine_ir_per_trial"] / rows[e]["ir_per_trial"],
                             "engine_only": mj["engine_ir_per_trial"] / rows[e]["engine_ir_per_trial"]}
        for e in ENGINES[:2]
    }


def print_instructions(rows, n, name):
    """The instruction table of one configuration."""
    mj = rows["mujoco"]
    print(f"\n{CONFIG_LABELS[name]}: instructions per trial (callgrind; marginal: (Ir of {n + 1} trials - Ir of 1) / {n}); "
          f"MuJoCo at {mj['dt_s'] * 1e3:g} ms, {mj['held_dt_s'] * 1e3:g} ms once held")
    print(f"{'engine':<36} {'whole trial':>12} {'engine step':>12} {'steps (glided)':>15} {'sim s':>6}  outcome")
    for e in ENGINES:
        r = rows[e]
        label = f"{LABELS[e]} ({r['engine']})" if e == "mujoco" else LABELS[e]
        print(f"{label:<36} {r['ir_per_trial'] / 1e6:>10.1f} M {r['engine_ir_per_trial'] / 1e6:>10.1f} M "
              f"{r['steps']:>8} ({r['glided_steps']:>3}) {r['sim_s']:>6.3f}  {r['outcome']}, "
              f"forces {r['finger_forces_n'][0]:.2f}/{r['finger_forces_n'][1]:.2f} N, lift {r['lift_m'] * 1e3:.1f} mm")
    print("  (engine step: mj_step, or rapier's PhysicsPipeline::step, inclusive; the rest of the whole trial is the\n"
          "   controller: MuJoCo's Python loop driving the fingers and reading contact forces, graspbench's trial code)")


def print_ratios(r, name):
    """The instruction ratios of one configuration."""
    print(f"{CONFIG_LABELS[name]}: ratio of instructions per trial, MuJoCo gripper only / graspbench")
    print(f"{'':<34} {'whole trial':>12} {'mj_step / whole':>16} {'engine only':>12}")
    for e, label in (("graspbench_arm", "/ graspbench with the arm"), ("graspbench_free", "/ graspbench free gripper")):
        x = r[f"mujoco_over_{e}"]
        print(f"  {label:<32} {x['whole_trial']:>12.2f} {x['mj_step_over_whole_trial']:>16.2f} {x['engine_only']:>12.2f}")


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


def scene_value(scene_file, table, key):
    """A value of the scene file (`[table] key`)."""
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    with open(scene_file, "rb") as f:
        return tomllib.load(f)[table][key]


def git_commit():
    """The commit the source tree is at (with `-dirty` if it has changes), or None."""
    out = subprocess.run(["git", "describe", "--always", "--dirty", "--abbrev=12"], capture_output=True, text=True, cwd=ROOT)
    return out.stdout.strip() or None


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=5, help="N: the marginal is over N more trials (default 5)")
    ap.add_argument("--pairs", type=int, default=5, help="K alternated wall-time pairs (default 5)")
    ap.add_argument("--scene", default="scenes/lab.toml", help="the scene file, for both engines")
    ap.add_argument("--mujoco-dt", type=float, help="MuJoCo's validated time step, s (default: searched, validated_step.py)")
    ap.add_argument("--mujoco-held-dt", type=float, help="MuJoCo's validated held time step, s (default --mujoco-dt)")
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
        scene_lift = scene_value(args.scene, "trial", "lift_height_m")
        with tempfile.TemporaryDirectory(prefix="mujoco-trial-cost.") as workdir:
            configs, search = configurations(args, workdir)
            rows = {name: instructions(args, scene_lift, workdir, configs[name], name) for name in CONFIGS}
            pairs = [] if args.no_wall else wall_pairs(args, configs["validated_step"])
    except (BenchError, OSError, KeyError) as e:
        print(f"mujoco-trial-cost: {e}", file=sys.stderr)
        return 1
    out = {
        "object": OBJECT, "scene": args.scene, "trials": n, "source_commit": git_commit(),
        "mujoco_validated_step": search,
        "instructions": rows, "instruction_ratios": {name: ratios(rows[name]) for name in CONFIGS},
        "wall": None if args.no_wall else {
            "method": f"marginal: (t of {n + 1} trials - t of 1) / {n}, fresh processes, graspbench (arm, free) then MuJoCo, "
                      "after one warm-up run of each; in_process: graspbench's median trial, MuJoCo's trial loop / trials",
            "pairs": pairs,
            "ratios": {k: spread([p[k] for p in pairs]) for k in pairs[0] if k.startswith(("ratio", "in_process_ratio"))},
            "load_average_1min": os.getloadavg()[0], "cpus": os.cpu_count(),
        },
        "seconds": None,
    }
    if search:
        print("MuJoCo's physics check (graspbench's criteria; validated_step.py) by time step:")
        for t in search["tried"]:
            failed = [f"{c['name']} ({c['detail']})" for c in t["criteria"] if not c["pass"]]
            print(f"  {t['dt_s'] * 1e3:>5g} ms  {'pass' if t['pass'] else 'FAIL: ' + '; '.join(failed)}")
        print(f"  validated: {search['validated_dt_s'] * 1e3:g} ms (the largest with every smaller step passing)")
    for name in CONFIGS:
        print_instructions(rows[name], n, name)
        print_ratios(out["instruction_ratios"][name], name)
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
