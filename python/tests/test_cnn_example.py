"""The deep-learning baseline (examples/cnn_range.py): its network learns a planted rule,
and it runs through ``graspbench.bench`` on a range-image task, reproducibly, on a budget
small enough for CI (one epoch)."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import graspbench  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "cnn_range.py"
FIELDS = [("height_mm", [64, 64], "mm"), ("valid", [64, 64], "1")]


def _example():
    spec = importlib.util.spec_from_file_location("cnn_range", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _box_percept(height_mm):
    heights = np.zeros((64, 64))
    heights[20:44, 16:48] = height_mm
    return list(heights.ravel()) + [1.0] * (64 * 64)


def test_the_network_learns_a_planted_rule():
    cnn = _example()
    learner = cnn.CnnThompson(nonce=7, percept_fields=FIELDS, action_low=[0, 0, -30], action_high=[90, 90, 30])
    assert learner.predict(_box_percept(50), [10, 0, 0]) == 0.5  # untrained: no opinion
    rng = np.random.default_rng(3)
    for _ in range(120):
        action = [float(rng.uniform(0, 90)), float(rng.uniform(0, 90)), float(rng.uniform(-30, 30))]
        learner.observe(_box_percept(50), action, action[0] < 45)
    low, high = learner.predict(_box_percept(50), [10, 40, 0]), learner.predict(_box_percept(50), [80, 40, 0])
    assert low > 0.7 and high < 0.3, (low, high)
    # Exploiting, it chooses a θ the rule calls a success.
    assert learner.exploit(_box_percept(50))[0] < 45


def test_a_percept_without_an_image_is_refused_with_a_reason():
    cnn = _example()
    with pytest.raises(ValueError, match="needs a range-image task"):
        cnn.image_of([1.0, 2.0, 3.0], [("h_mm", [], "mm"), ("w_mm", [], "mm"), ("l_mm", [], "mm")])


def test_it_runs_on_the_range_image_task_and_reproduces(tmp_path):
    cnn = _example()
    runs = []
    for name in ("a", "b"):
        with pytest.warns(UserWarning, match="not the shipped definition"):
            summary = graspbench.bench("sim-kinematic-range-v1", {"cnn_range": cnn.CnnThompson}, epochs=1,
                                       out=tmp_path / name, threads=1)
        score = summary["learners"]["cnn_range"]
        assert score["failed_epochs"] == 0
        runs.append((tmp_path / name / "trials.csv").read_bytes())
    assert runs[0] == runs[1]
    assert len(runs[0].splitlines()) > 300  # one epoch of 300 interactions, more than one attempt each
