"""The environment on the percept and action levels (issue 34): a range-image task's
observation is a Dict of float32 Boxes of the announced shapes, a preshape task's action a
Box of five, and Gymnasium's own checker passes on both."""

import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

import graspbench
from graspbench import _native

from conftest import ROOT


def test_check_env_passes_on_a_range_image_task():
    env = graspbench.GraspEnv("sim-kinematic-range-v1")
    check_env(env, skip_render_check=True)
    assert isinstance(env.observation_space, spaces.Dict)
    assert env.observation_space["height_mm"].shape == (64, 64)
    assert env.observation_space["valid"].shape == (64, 64)
    assert env.action_space.shape == (3,)
    obs, info = env.reset(seed=3)
    assert obs["height_mm"].dtype == np.float32 and obs["valid"].min() == 1.0
    assert info["percept"] == [] and "percept_array" not in info
    _, reward, terminated, _, step = env.step(np.array([0.0, 0.0, 0.0], dtype=np.float32))
    assert terminated and reward in (0.0, 1.0) and step["perceived_dims_mm"] == []
    # The box's top at its true height, the pad around it at 0.
    assert obs["height_mm"].max() == pytest.approx(step["true_dims_mm"][0], rel=1e-6)
    assert obs["height_mm"].min() == 0.0


def test_check_env_passes_on_a_preshape_task():
    env = graspbench.GraspEnv("sim-kinematic-preshape-v1")
    check_env(env, skip_render_check=True)
    assert isinstance(env.observation_space, spaces.Box) and env.observation_space.shape == (3,)
    assert env.action_names == ["theta_deg", "phi_deg", "offset_mm", "opening_mm", "grip_force_n"]
    env.reset(seed=1)
    # Opened narrower than the smallest box (35 mm): the fingers land on it.
    _, reward, _, _, info = env.step([0.0, 0.0, 0.0, 6.0, 10.0])
    assert (reward, info["mode"]) == (0.0, "TooWide")


def test_the_percept_crosses_as_one_numpy_buffer():
    session = _native.Session("sim-kinematic-range-v1", 1)
    assert session.percept_fields == [("height_mm", [64, 64], "mm"), ("valid", [64, 64], "1")]
    array = session.present()["percept_array"]
    assert isinstance(array, np.ndarray) and array.shape == (2 * 64 * 64,) and array.dtype == np.float64
    # The array wraps the Rust buffer it was handed (numpy's from-Vec path), not a copy NumPy made.
    assert not array.flags.owndata


def test_the_vector_environment_says_it_batches_flat_percepts_only():
    with pytest.raises(ValueError, match="batches flat percepts only"):
        graspbench.GraspVecEnv(2, task="sim-kinematic-range-v1")


def test_check_env_passes_on_the_physics_preshape_task():
    env = graspbench.GraspEnv("sim-physics-preshape-v2")
    check_env(env, skip_render_check=True)
    assert isinstance(env.observation_space, spaces.Box) and env.observation_space.shape == (3,)
    assert env.action_names == ["theta_deg", "phi_deg", "offset_mm", "opening_mm", "grip_force_n"]
    assert list(env.action_space.low[3:]) == [5.0, 1.0] and list(env.action_space.high[3:]) == [70.0, 15.0]
    env.reset(seed=1)
    # Opened to the smallest opening: the fingers meet every box on its top, never around it.
    _, reward, terminated, _, info = env.step(np.array([0.0, 0.0, 0.0, 5.0, 10.0], dtype=np.float32))
    assert terminated and reward == 0.0 and info["mode"] != "Success"
    assert info["finger_forces_n"] is not None


@pytest.mark.skipif(not (ROOT / "suites" / "procedural-v2").is_dir(), reason="the procedural suite is built by scripts/procedural-suite")
def test_check_env_passes_on_the_physics_range_image_task(monkeypatch):
    monkeypatch.chdir(ROOT)
    env = graspbench.GraspEnv("objects-procedural-range-v2")
    check_env(env, skip_render_check=True)
    assert isinstance(env.observation_space, spaces.Dict)
    assert env.observation_space["height_mm"].shape == (64, 64) and env.observation_space["valid"].shape == (64, 64)
    assert env.action_names == ["theta_deg", "phi_deg", "offset_mm"]
    obs, _ = env.reset(seed=2)
    # The scan saw the object: some cells measured, heights above the pad where they are.
    valid = obs["valid"] == 1.0
    assert valid.any() and (obs["height_mm"][valid] > 0.0).all() and (obs["height_mm"][~valid] == 0.0).all()
