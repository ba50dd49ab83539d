"""``graspbench.bench``: built-in and Python learners on a versioned task, writing the same
run folder and score files as ``graspbench bench`` (so Python learners appear on the
leaderboard: ``graspbench leaderboard DIR``)."""

from __future__ import annotations

import os
import warnings

from graspbench import _native

#: The methods every Python learner has (``schedule``, ``name`` and ``end()`` are optional).
METHODS = ("select", "observe", "predict", "exploit")


class LearnerFailed(_native.GraspbenchError):
    """Epochs of a :func:`bench` run failed. The message is the command line's (how many, and
    the first failure's one line naming the learner, the epoch and the op); ``summary`` holds
    the run's summary (the failures are in ``summary["learners"][name]["failures"]``), and the
    run folder is written, as ``graspbench bench`` writes it."""

    def __init__(self, message: str, summary: dict):
        super().__init__(message)
        self.summary = summary


def _check_learner(name: str, learner) -> None:
    """Refuses, before anything runs, a learner that is neither a spec string nor callable, and
    a learner class that lacks one of :data:`METHODS` (a factory of another kind is checked
    by the native module when it builds each epoch's learner)."""
    if isinstance(learner, str):
        return
    if not callable(learner):
        raise ValueError(f"learner '{name}': expected a spec string or a factory callable, not {type(learner).__name__}")
    if isinstance(learner, type):
        missing = [m for m in METHODS if not callable(getattr(learner, m, None))]
        if missing:
            raise ValueError(f"learner '{name}': {learner.__name__} has no method {', '.join(missing)} "
                             f"(a learner needs {', '.join(METHODS)})")


def _failure_message(summary: dict, out) -> str | None:
    """The command line's message for a run with failed epochs; ``None`` without any."""
    failures = [f for score in summary["learners"].values() for f in score["failures"]]
    if not failures:
        return None
    return f"{len(failures)} epochs failed (the first: {failures[0]['error']}); the other results are in {out}"


def bench(task: str, learners: dict, epochs: int | None = None, seed: int | None = None, out=None, threads: int = 0,
          learner_timeout: float = 30.0, learner_threads: int = 1, on_failure: str = "raise") -> dict:
    """Runs ``learners`` on ``task`` and returns the summary (``summary.json``) as a dict.

    Args:
        task: a task id (:func:`graspbench.tasks`) or a task file (``graspbench task new``'s
            ``my-task.json``: your own folder of objects with its splits).
        learners: name -> learner. A learner is a built-in spec string (``"random"``,
            ``"ie_id3:alpha=0.05"``, ``"exec:python3 my.py"``) or a factory called once per
            epoch with the protocol's ``hello`` fields as keyword arguments (``seed``,
            ``epoch``, ``task``, ``percept_names``, ``percept_fields`` (each field of the
            flat percept as ``(name, shape, unit)``, in order: reshape a range image with
            it), ``action_names``, ``action_low``, ``action_high``) that returns an object with ``select(percept, role)``,
            ``observe(percept, action, success)``, ``predict(percept, action)`` and
            ``exploit(percept)``, and optionally ``observe_graded(percept, action, success,
            quality)`` (called instead of ``observe`` when present, with the grasp's quality in
            [0, 1]), ``schedule`` (a list of ``"learn"``,
            ``"explore"``, ``"test"``; default ``["learn"]``), ``name`` and ``end()``.
            Results are keyed by the name (a spec string under its own text keeps it). A
            class without one of the four methods is refused before the run starts; an
            object without one fails its epoch when it is built.
        epochs, seed: override the task's (changing its hash, as on the command line: a
            warning says so, since such a run ranks only beside runs of the same settings).
        out: the run folder (default ``results/bench/<task>``), replaced if it exists.
        threads: worker threads (0: one per core); results do not depend on it.
        learner_timeout: longest wait for one answer of an ``exec:`` learner, seconds.
        learner_threads: the thread count an ``exec:`` learner's maths libraries start with
            (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS`` and the like,
            where not set already; 0 leaves its environment as it is), as on the command line.
        on_failure: what failed epochs do, once the run folder is written: ``"raise"``
            (default) raises :class:`LearnerFailed` with the command line's message (the
            summary on its ``summary`` attribute), ``"warn"`` warns with it and returns the
            summary.

    An exception raised by a Python learner fails that learner's epoch, recorded in
    ``summary["learners"][name]["failures"]``, and the other epochs go on. The benchmark runs
    with the GIL released; Python learners take it for each call.
    """
    if on_failure not in ("raise", "warn"):
        raise ValueError(f"on_failure must be 'raise' or 'warn', not {on_failure!r}")
    if not isinstance(learners, dict) or not learners:
        raise ValueError("learners must be a non-empty dict of name -> spec string or factory")
    pairs = [(str(name), learner) for name, learner in learners.items()]
    for name, learner in pairs:
        _check_learner(name, learner)
    notice = _native.task_notice(task, epochs=epochs, seed=seed)
    if notice:
        warnings.warn(notice, UserWarning, stacklevel=2)
    out = None if out is None else os.fspath(out)
    summary = _native.bench(task, pairs, epochs=epochs, seed=seed, out=out, threads=threads,
                            learner_timeout=learner_timeout, learner_threads=learner_threads)
    message = _failure_message(summary, out or os.path.join("results", "bench", summary["task"]))
    if message and on_failure == "raise":
        raise LearnerFailed(message, summary)
    if message:
        warnings.warn(message, RuntimeWarning, stacklevel=2)
    return summary
