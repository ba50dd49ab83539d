"""The grasp trial as a Gymnasium environment: one grasp is one episode (a contextual
bandit step). ``reset`` puts the task's next object on the table (its object stream and
retirement rule, as in ``graspbench bench``) and returns the percept; ``step`` tries an
approach (theta, phi) in degrees and ends the episode with reward 1.0 or 0.0.
"""

from __future__ import annotations

import numpy as np
import gymnasium
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from graspbench import _native, render

#: Bounds of the observation space, mm: a percept is the extents of an object on the table.
PERCEPT_RANGE_MM = (0.0, 1000.0)

#: Bounds of an array field of the observation (a range image's heights, points), by unit:
#: object-centred coordinates in mm may be negative; a mask is 0 or 1.
ARRAY_RANGE = {"mm": (-1000.0, 1000.0), "1": (0.0, 1.0)}


class _Layout:
    """How a percept's flat values become an observation: one float32 ``Box`` of every value
    where all fields are numbers (the tasks before percept levels), otherwise a ``Dict`` with
    one ``Box`` per field of its shape (``height_mm`` (64, 64), ``valid`` (64, 64), ...)."""

    def __init__(self, fields):
        self.fields = [(name, tuple(shape), unit) for name, shape, unit in fields]
        self.flat = all(shape == () for _, shape, _ in self.fields)

    def space(self, n_values: int):
        if self.flat:
            return spaces.Box(*PERCEPT_RANGE_MM, shape=(n_values,), dtype=np.float32)
        boxes = {}
        for name, shape, unit in self.fields:
            low, high = ARRAY_RANGE.get(unit, PERCEPT_RANGE_MM) if shape else PERCEPT_RANGE_MM
            boxes[name] = spaces.Box(low, high, shape=shape, dtype=np.float32)
        return spaces.Dict(boxes)

    def copy(self, observation):
        """A copy of ``observation`` (the step returns its own)."""
        return observation.copy() if self.flat else {k: v.copy() for k, v in observation.items()}

    def observation(self, values):
        """``values`` (the session's float64 ``percept_array``) as this layout's observation:
        float32 views cut from one converted array, reshaped without per-value work."""
        values = np.asarray(values, dtype=np.float32)
        if self.flat:
            return values
        out, at = {}, 0
        for name, shape, _ in self.fields:
            size = int(np.prod(shape)) if shape else 1
            out[name] = values[at:at + size].reshape(shape)
            at += size
        return out


def environment_tasks() -> list[str]:
    """The tasks the environment serves: the simulation tasks, whose objects come one at a
    time from a stream (a laboratory task's objects are its runs', so it runs only through
    :func:`graspbench.bench`)."""
    return [t for t in _native.tasks() if _native.task_definition(t)["study"]["kind"] == "sim"]


def _spaces(task: str):
    """The (observation, action) spaces of ``task`` and its task definition; a ValueError
    naming the tasks the environment serves for any other."""
    definition = _native.task_definition(task)
    served = environment_tasks()
    if definition["study"]["kind"] != "sim":
        raise ValueError(f"task {task!r} is a benchmark task for graspbench.bench, not one the environment serves; "
                         f"the environment serves {', '.join(served)} (graspbench.tasks(environment=True))")
    session = _native.Session(task, definition["seed"])
    names, low, high = session.action_space
    percept_names = session.percept_names
    layout = _Layout(session.percept_fields)
    observation = layout.space(len(percept_names))
    action = spaces.Box(np.array(low, dtype=np.float32), np.array(high, dtype=np.float32), dtype=np.float32)
    return observation, action, definition, list(names), list(percept_names), layout


def _action_values(action, n: int) -> list[float]:
    """``action`` as a list of ``n`` floats (float64 kept exact); a ValueError for any other
    shape, (1, n) included: the action space's shape is (n,)."""
    values = np.asarray(action, dtype=np.float64)
    if values.shape != (n,):
        if values.ndim == 1:
            raise ValueError(f"the action has {values.size} values, the action space has {n}")
        raise ValueError(f"the action has shape {values.shape}, the action space's shape is ({n},)")
    return values.tolist()


def _observation(percept) -> np.ndarray:
    return np.asarray(percept, dtype=np.float32)


class GraspEnv(gymnasium.Env):
    """One grasp per episode on a graspbench task.

    Args:
        task: a task id from :func:`graspbench.tasks` (``sim-kinematic-v1``, ``sim-physics-v1``),
            or a suite task's file (``graspbench task new --out my-task.json``).
        epoch: the epoch of the task's streams to follow (default 0).
        invalid: what a trial whose simulation broke down (``PhysicsInvalid``) does:
            ``"raise"`` (default) raises :class:`graspbench.InvalidTrial` carrying the info,
            ``"fail"`` returns it as a failed grasp.
        render_mode: ``None`` or ``"rgb_array"``: :meth:`render` then returns a top-view
            schematic of the last grasp (:mod:`graspbench.render`: the object's true box where
            it lay, the perceived box dashed, the jaws on the chosen closing axis, a border in
            the outcome's colour) as an ``(H, W, 3)`` ``uint8`` array; not a camera image.

    ``reset(seed=S)`` starts epoch ``epoch`` of master seed S afresh; ``reset()`` moves on to
    the next interaction of the same stream (the first unseeded reset uses the task's seed).
    For seed S the episodes are the ``learn`` attempts of ``graspbench bench --seed S`` epoch
    ``epoch`` for a learner that chose the same actions. The observation is the percept
    (``info["percept_names"]``, mm, float32; ``info["percept"]`` holds it in float64); on a
    task whose percept holds arrays (``range_image``, ``points``) it is a ``Dict`` with one
    float32 ``Box`` per field of its shape (``session.percept_fields``: name, shape, unit) and
    ``info["percept"]`` holds the number fields only. The
    step's info has ``mode`` (``"Success"`` or the failure mode), ``finger_forces_n``,
    ``lift_m``, ``slip_m`` (physics tasks; ``None`` on the kinematic one), ``true_dims_mm``,
    ``perceived_dims_mm``, ``closing_extent_mm`` (kinematic task), ``quality`` (the grasp's
    graded outcome in [0, 1]: on a physics task the load ramp's breaking acceleration after the
    check over the grip's Coulomb prediction, on a kinematic preshape task the Coulomb hold
    margin, elsewhere the outcome as 0 or 1; 0 for a failure), the placement, the object's
    name and index and whether it was retired. The reward stays the binary outcome.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, task: str = "sim-kinematic-v1", epoch: int = 0, invalid: str = "raise", render_mode=None):
        if render_mode not in self.metadata["render_modes"] and render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (None or 'rgb_array')")
        if invalid not in ("raise", "fail"):
            raise ValueError(f"invalid must be 'raise' or 'fail', not {invalid!r}")
        (self.observation_space, self.action_space, self.task_definition, self.action_names, self.percept_names,
         self._layout) = _spaces(task)
        self.task = task
        self.epoch = int(epoch)
        self.invalid = invalid
        self.render_mode = render_mode
        self._session = _native.Session(task, self.task_definition["seed"], self.epoch)
        self._presented = None
        self._last_info = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Presents the next object (or, with ``seed``, the first of a fresh stream)."""
        super().reset(seed=seed)
        if options and "epoch" in options:
            self.epoch = int(options["epoch"])
        if seed is not None:
            self._session.restart(int(seed), self.epoch)
        shown = self._session.present()
        self._presented = self._layout.observation(shown.pop("percept_array"))
        self._last_info = None
        return self._presented, shown

    def step(self, action):
        """Tries ``action`` = (theta_deg, phi_deg) on the presented object."""
        if self._presented is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        info = self._session.grasp(_action_values(action, len(self.action_names)))
        observation = self._layout.copy(self._presented)
        self._presented = None
        self._last_info = info
        if info["mode"] == "PhysicsInvalid" and self.invalid == "raise":
            raise _native.InvalidTrial(f"the trial's simulation broke down: {info['reason']}", info)
        return observation, 1.0 if info["success"] else 0.0, True, False, info

    def render(self):
        """The last grasp as an RGB array (``render_mode="rgb_array"``; see
        :mod:`graspbench.render`); the empty pad before the episode's grasp; ``None`` without
        a render mode."""
        if self.render_mode is None:
            return None
        return render.draw(self._last_info, self.percept_names, self._session.gripper_span_mm)


class GraspVecEnv(VectorEnv):
    """``num_envs`` grasp environments of one task stepped together: the N trials run on a
    thread pool of their own (``threads`` workers, 0: one per core) with the GIL released.

    Sub-environment i seeded with S + i is exactly :class:`GraspEnv` reset with seed S + i:
    the batch is bit-identical to stepping them one by one. Every step ends every episode, so
    the autoreset mode is ``SAME_STEP``: ``step`` returns the next objects' percepts, and
    ``infos["final_obs"]`` the percepts the actions were taken on. The step infos are batched
    as Gymnasium does (``infos[key]`` an array over the sub-environments).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int = 1, task: str = "sim-kinematic-v1", epoch: int = 0, threads: int = 0, render_mode=None):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported by the vector environment (None; "
                             "GraspEnv renders one grasp)")
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, not {num_envs}")
        single_obs, single_action, self.task_definition, self.action_names, self.percept_names, layout = _spaces(task)
        if not layout.flat:
            raise ValueError(f"task {task!r} shows arrays ({', '.join(n for n, s, _ in layout.fields if s)}): the vector "
                             "environment batches flat percepts only; use GraspEnv for it")
        self.num_envs = int(num_envs)
        self.single_observation_space = single_obs
        self.single_action_space = single_action
        self.observation_space = gymnasium.vector.utils.batch_space(single_obs, self.num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(single_action, self.num_envs)
        self.task = task
        self.epoch = int(epoch)
        seed = self.task_definition["seed"]
        self._sessions = _native.VecSession(task, [seed + i for i in range(self.num_envs)], self.epoch, threads)
        self._presented = None

    def reset(self, *, seed=None, options=None):
        """Presents every sub-environment's object; ``seed`` (an int S: S + i; or a list)
        restarts their streams."""
        super().reset(seed=seed)
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
            for i, s in enumerate(seeds):
                self._sessions.restart(i, int(s), self.epoch)
        return self._present()

    def _present(self):
        shown = self._sessions.present()
        self._presented = np.stack([_observation(s.pop("percept_array")) for s in shown])
        infos = {}
        for i, s in enumerate(shown):
            infos = self._add_info(infos, s, i)
        return self._presented.copy(), infos

    def step(self, actions):
        """Tries ``actions[i]`` in sub-environment i, all in parallel."""
        if self._presented is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        actions = np.asarray(actions, dtype=np.float64)
        expected = (self.num_envs, len(self.action_names))
        if actions.shape != expected:
            raise ValueError(f"the actions have shape {actions.shape}, the batched action space's shape is {expected}")
        results = self._sessions.grasp([_action_values(a, len(self.action_names)) for a in actions])
        final_obs = self._presented
        rewards = np.array([1.0 if r["success"] else 0.0 for r in results])
        infos = {}
        for i, r in enumerate(results):
            infos = self._add_info(infos, r, i)
        observation, _ = self._present()
        infos["final_obs"] = final_obs
        terminations = np.ones(self.num_envs, dtype=bool)
        truncations = np.zeros(self.num_envs, dtype=bool)
        return observation, rewards, terminations, truncations, infos
