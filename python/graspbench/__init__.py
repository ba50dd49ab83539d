"""graspbench in Python: the grasp trial as a Gymnasium environment, Python learners on the
benchmark, and run folders as data. The physics and the protocols run in Rust
(``graspbench._native``); this package adds the Gymnasium and NumPy layer.

>>> import gymnasium, graspbench
>>> env = gymnasium.make("graspbench/Grasp-v0", task="sim-kinematic-v1")
>>> obs, info = env.reset(seed=1)
>>> info["percept_names"]
['h_mm', 'w_mm', 'l_mm']
"""

import gymnasium

from graspbench._native import GraspbenchError, InvalidTrial, __version__
from graspbench._native import tasks as _tasks
from graspbench.bench import LearnerFailed, bench
from graspbench.env import GraspEnv, GraspVecEnv, environment_tasks
from graspbench.results import Run, load_run

__all__ = [
    "GraspEnv",
    "GraspVecEnv",
    "GraspbenchError",
    "InvalidTrial",
    "LearnerFailed",
    "Run",
    "__version__",
    "bench",
    "load_run",
    "tasks",
]

ENV_ID = "graspbench/Grasp-v0"


def tasks(environment: bool = False):
    """The ids of the versioned tasks :func:`graspbench.bench` runs (``sim-kinematic-v1``,
    ``sim-physics-v1``, ``lab-v1``, ``lab-shape-v1``); with ``environment=True`` only those the
    Gymnasium environment serves (``sim-kinematic-v1``, ``sim-physics-v1``: one object at a
    time from a stream; the laboratory tasks run through ``bench`` only)."""
    if environment:
        return environment_tasks()
    return list(_tasks())


if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="graspbench.env:GraspEnv",
        vector_entry_point="graspbench.env:GraspVecEnv",
        max_episode_steps=None,
    )
