#!/usr/bin/env python3
"""Measures what the Python binding costs on top of the Rust trial, and how a vectorised
step scales with threads. Not a test: timings depend on the machine and its load.

    python examples/binding_overhead.py [--steps 30] [--envs 4]

1. One `GraspEnv.step` on `sim-physics-v1` against the same trial's wall time measured
   inside Rust (`Session.last_wall_ms`: the trial through the Rust API, settle to check);
   the difference is everything the binding adds (conversion, GIL hand-off, info dict).
2. `GraspVecEnv.step` of N physics trials with 1 and with 2 worker threads.
"""

import argparse
import statistics
import time

import numpy as np

import graspbench


def step_overhead(steps: int):
    env = graspbench.GraspEnv(task="sim-physics-v1")
    rng = np.random.default_rng(0)
    env.reset(seed=1)
    python_ms, rust_ms = [], []
    for _ in range(steps):
        action = rng.uniform(env.action_space.low, env.action_space.high)
        start = time.perf_counter()
        env.step(action)
        python_ms.append((time.perf_counter() - start) * 1e3)
        rust_ms.append(env._session.last_wall_ms)
        env.reset()
    py, rs = statistics.median(python_ms), statistics.median(rust_ms)
    overheads = [(p - r) / r for p, r in zip(python_ms, rust_ms)]
    print(f"physics step: median {py:.2f} ms through Python, {rs:.2f} ms inside Rust; "
          f"median overhead {100 * statistics.median(overheads):.2f}% ({steps} steps)")


def vec_scaling(n: int, steps: int):
    rates = {}
    for threads in (1, 2):
        vec = graspbench.GraspVecEnv(num_envs=n, task="sim-physics-v1", threads=threads)
        rng = np.random.default_rng(0)
        vec.reset(seed=1)
        start = time.perf_counter()
        for _ in range(steps):
            vec.step(rng.uniform(vec.single_action_space.low, vec.single_action_space.high, size=(n, 2)))
        rates[threads] = n * steps / (time.perf_counter() - start)
        print(f"vector step, {n} physics trials, {threads} thread(s): {rates[threads]:.1f} trials/s")
    print(f"speed-up with 2 threads: {rates[2] / rates[1]:.2f}x")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--envs", type=int, default=4)
    args = parser.parse_args()
    step_overhead(args.steps)
    vec_scaling(args.envs, max(1, args.steps // args.envs))


if __name__ == "__main__":
    main()
