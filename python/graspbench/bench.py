"""``graspbench.bench``: built-in and Python learners on a versioned task, writing the same
run folder and score files as ``graspbench bench`` (so Python learners appear on the
leaderboard: ``graspbench leaderboard DIR``)."""

from __future__ import annotations

import os

from graspbench import _native


def bench(task: str, learners: dict, epochs: int | None = None, seed: int | None = None, out=None, threads: int = 0,
          learner_timeout: float = 30.0) -> dict:
    """Runs ``learners`` on ``task`` and returns the summary (``summary.json``) as a dict.

    Args:
        task: a task id (:func:`graspbench.tasks`).
        learners: name -> learner. A learner is a built-in spec string (``"random"``,
            ``"ie_id3:alpha=0.05"``, ``"exec:python3 my.py"``) or a factory called once per
            epoch with the protocol's ``hello`` fields as keyword arguments (``seed``,
            ``epoch``, ``task``, ``percept_names``, ``action_names``, ``action_low``,
            ``action_high``) that returns an object with ``select(percept, role)``,
            ``observe(percept, action, success)``, ``predict(percept, action)`` and
            ``exploit(percept)``, and optionally ``schedule`` (a list of ``"learn"``,
            ``"explore"``, ``"test"``; default ``["learn"]``), ``name`` and ``end()``.
            Results are keyed by the name (a spec string under its own text keeps it).
        epochs, seed: override the task's (changing its hash, as on the command line).
        out: the run folder (default ``results/bench/<task>``), replaced if it exists.
        threads: worker threads (0: one per core); results do not depend on it.
        learner_timeout: longest wait for one answer of an ``exec:`` learner, seconds.

    An exception raised by a Python learner fails that learner's epoch, recorded in
    ``summary["learners"][name]["failures"]``, and the run goes on. The benchmark runs with
    the GIL released; Python learners take it for each call.
    """
    if not isinstance(learners, dict) or not learners:
        raise ValueError("learners must be a non-empty dict of name -> spec string or factory")
    pairs = [(str(name), learner) for name, learner in learners.items()]
    return _native.bench(task, pairs, epochs=epochs, seed=seed, out=None if out is None else os.fspath(out), threads=threads,
                         learner_timeout=learner_timeout)
