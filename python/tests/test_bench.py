"""``graspbench.bench`` with Python learners: the same run folder as ``graspbench bench``, the
same results as the same learner through ``exec:``, failures recorded per epoch."""

import json
import sys

import pytest

import graspbench
import python_tree
from conftest import ROOT


class TreeAdapter:
    """examples/learners/python_tree.py's Learner behind the Python API."""

    name = "python_tree"

    def __init__(self, **hello):
        self.inner = python_tree.Learner(hello)

    def select(self, percept, role):
        return self.inner.select(percept)

    def exploit(self, percept):
        return self.inner.exploit(percept)

    def predict(self, percept, action):
        return self.inner.predict(percept, action)

    def observe(self, percept, action, success):
        self.inner.observe(percept, action, success)


def _rows_without_learner(path):
    lines = (path / "trials.csv").read_text().splitlines()
    return [line.split(",", 1)[1] for line in lines]


def test_a_python_learner_gives_the_same_results_as_through_exec(tmp_path):
    exec_spec = f"exec:{sys.executable} {ROOT / 'examples/learners/python_tree.py'}"
    through_exec = graspbench.bench("sim-kinematic-v1", {exec_spec: exec_spec}, epochs=3, seed=2, out=tmp_path / "exec")
    direct = graspbench.bench("sim-kinematic-v1", {"python_tree": TreeAdapter}, epochs=3, seed=2, out=tmp_path / "py")
    a, b = through_exec["learners"][exec_spec], direct["learners"]["python_tree"]
    assert a["failed_epochs"] == b["failed_epochs"] == 0
    assert a["per_epoch_hit_rate"] == b["per_epoch_hit_rate"]
    assert a["mean_hit_rate"] == b["mean_hit_rate"]
    assert _rows_without_learner(tmp_path / "exec") == _rows_without_learner(tmp_path / "py")


def test_the_run_folder_is_a_benchmark_run(out):
    summary = graspbench.bench("sim-kinematic-v1", {"random": "random", "mine": "ie_id3:alpha=0.05"}, epochs=2, seed=1, out=out)
    assert sorted(summary["learners"]) == ["mine", "random"]
    assert 0.0 <= summary["learners"]["mine"]["mean_hit_rate"] <= 1.0
    assert summary["task"] == "sim-kinematic-v1" and summary["epochs"] == 2
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["learners"]["mine"]["per_epoch_hit_rate"] == summary["learners"]["mine"]["per_epoch_hit_rate"]
    for name in ("trials.csv", "task.json", "manifest.json"):
        assert (out / name).is_file(), name


class Failing:
    def __init__(self, epoch, **_hello):
        self.epoch = epoch

    def select(self, percept, role):
        if self.epoch == 1:
            raise RuntimeError("no idea")
        return [10.0, 10.0]

    def exploit(self, percept):
        return [10.0, 10.0]

    def predict(self, percept, action):
        return 0.5

    def observe(self, percept, action, success):
        pass


def test_an_exception_in_a_python_learner_fails_its_epoch_only(out):
    with pytest.warns(RuntimeWarning, match=r"^1 epochs failed \(the first: learner failing, epoch 1: op select"):
        summary = graspbench.bench("sim-kinematic-v1", {"failing": Failing}, epochs=3, seed=1, out=out, on_failure="warn")
    score = summary["learners"]["failing"]
    assert score["failed_epochs"] == 1
    assert score["per_epoch_hit_rate"][1] is None and score["per_epoch_hit_rate"][0] is not None
    assert score["failures"][0]["error"] == "learner failing, epoch 1: op select: the learner raised RuntimeError: no idea"


class Outside(Failing):
    def select(self, percept, role):
        return [500.0, 0.0]


def test_an_answer_outside_the_space_fails_the_epoch_like_exec(out):
    with pytest.raises(graspbench.LearnerFailed) as failed:
        graspbench.bench("sim-kinematic-v1", {"outside": Outside}, epochs=1, seed=1, out=out)
    score = failed.value.summary["learners"]["outside"]
    assert score["failures"][0]["error"] == "learner outside, epoch 0: op select: action theta_deg = 500 is outside [0, 90]"


def test_failed_epochs_raise_with_the_command_lines_message_after_the_run_is_written(out):
    with pytest.raises(graspbench.LearnerFailed) as failed:
        graspbench.bench("sim-kinematic-v1", {"outside": Outside, "random": "random"}, epochs=2, seed=1, out=out)
    assert isinstance(failed.value, graspbench.GraspbenchError)
    assert str(failed.value) == ("2 epochs failed (the first: learner outside, epoch 0: op select: action theta_deg = 500 is "
                                 f"outside [0, 90]); the other results are in {out}")
    # The run folder is whole, the random learner's results in it.
    assert (out / "summary.json").is_file()
    assert failed.value.summary["learners"]["random"]["failed_epochs"] == 0
    with pytest.raises(ValueError, match="on_failure"):
        graspbench.bench("sim-kinematic-v1", {"random": "random"}, out=out, on_failure="ignore")


class NoPredict:
    def __init__(self, **hello):
        pass

    def select(self, percept, role):
        return [45.0, 10.0]

    def exploit(self, percept):
        return [45.0, 10.0]

    def observe(self, percept, action, success):
        pass


def test_a_learner_without_a_method_is_refused_when_it_is_built(out):
    # A class: refused before anything runs.
    with pytest.raises(ValueError, match=r"learner 'lazy': NoPredict has no method predict \(a learner needs select, observe, predict, exploit\)"):
        graspbench.bench("sim-kinematic-v1", {"lazy": NoPredict}, epochs=1, seed=1, out=out)
    assert not out.exists()
    # Any other factory: its epoch fails when the learner is built, before its first select.
    with pytest.raises(graspbench.LearnerFailed, match=r"learner lazy, epoch 0: op hello: the learner has no method predict"):
        graspbench.bench("sim-kinematic-v1", {"lazy": lambda **hello: NoPredict()}, epochs=1, seed=1, out=out)


def test_a_changed_definition_warns_that_it_cannot_rank_beside_the_reference(out):
    with pytest.warns(UserWarning, match="never beside the reference results of sim-kinematic-v1"):
        graspbench.bench("sim-kinematic-v1", {"random": "random"}, epochs=1, seed=1, out=out)
    assert graspbench.load_run(out).manifest["config"]["task"]["description"].endswith(", 1 epochs × 300 interactions")


def test_bad_specs_and_tasks_raise_value_error(out):
    with pytest.raises(ValueError, match="unknown learner 'nope'"):
        graspbench.bench("sim-kinematic-v1", {"x": "nope"}, out=out)
    with pytest.raises(ValueError, match="unknown task"):
        graspbench.bench("sim-nope", {"random": "random"}, out=out)
    with pytest.raises(ValueError, match="factory"):
        graspbench.bench("sim-kinematic-v1", {"x": 3}, out=out)
    with pytest.raises(ValueError, match="epochs"):
        graspbench.bench("sim-kinematic-v1", {"random": "random"}, epochs=0, out=out)


def test_the_factory_gets_the_hello_fields(out):
    seen = []

    def factory(**hello):
        seen.append(hello)
        return Failing(epoch=0)

    graspbench.bench("sim-kinematic-v1", {"f": factory}, epochs=1, seed=4, out=out)
    # In-process learners keep the seed and the epoch, and get the epoch's opaque nonce too.
    nonce = seen[0].pop("nonce")
    assert isinstance(nonce, int) and 0 <= nonce < 2**53
    assert seen == [{
        "seed": 4, "epoch": 0, "task": "sim-kinematic-v1", "percept_names": ["h_mm", "w_mm", "l_mm"],
        "percept_fields": [("h_mm", [], "mm"), ("w_mm", [], "mm"), ("l_mm", [], "mm")],
        "action_names": ["theta_deg", "phi_deg"], "action_low": [0.0, 0.0], "action_high": [90.0, 90.0],
    }]
