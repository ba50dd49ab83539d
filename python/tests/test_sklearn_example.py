"""The scikit-learn example runs through graspbench.bench and learns something."""

import pytest

import graspbench

sklearn_forest = pytest.importorskip("sklearn_forest")


def test_the_forest_learner_runs_on_the_benchmark_and_beats_random(out):
    summary = graspbench.bench("sim-kinematic-v1", {"sklearn_forest": sklearn_forest.ForestThompson, "random": "random"},
                               epochs=2, seed=1, out=out)
    forest, random = summary["learners"]["sklearn_forest"], summary["learners"]["random"]
    assert forest["failed_epochs"] == 0, forest["failures"]
    assert forest["mean_hit_rate"] > random["mean_hit_rate"]
