#!/usr/bin/env python3
"""A scikit-learn k-nearest-neighbour learner with upper-confidence selection, runnable both
ways: as a Python learner (``graspbench.bench(..., {"knn": KnnUcb})``) and as an ``exec:``
learner over the JSON-lines protocol (``--learner "exec:python3 examples/learners/sklearn_knn.py"``),
with the same answers, so the two routes' wall times compare the hosting alone.

Each exemplar is (percept, action) scaled to [0, 1] by the percept's 35-90 mm and the action
space; a candidate action's score is the success rate of its k nearest exemplars plus a bonus
of their mean distance (far from the data: worth trying). Until it holds k exemplars it acts
uniformly at random.

    python examples/learners/sklearn_knn.py --compare --epochs 20   # both routes, timed
"""

import json
import sys
import time

import numpy as np
from sklearn.neighbors import NearestNeighbors


class KnnUcb:
    """k nearest neighbours over (percept, action) -> success; UCB over random candidates."""

    name = "sklearn_knn"

    def __init__(self, nonce, action_low, action_high, k=7, candidates=64, bonus=1.0, **_hello):
        # The epoch's opaque nonce (protocol 2; the Python API passes the same number).
        self.rng = np.random.default_rng(nonce)
        self.low, self.high = np.array(action_low, float), np.array(action_high, float)
        self.k, self.candidates, self.bonus = k, candidates, bonus
        self.x, self.y = [], []
        self.index = None

    def _row(self, percept, action):
        return np.concatenate([(np.asarray(percept, float) - 35.0) / 55.0, (np.asarray(action, float) - self.low) / (self.high - self.low)])

    def _scores(self, percept, bonus):
        actions = self.rng.uniform(self.low, self.high, size=(self.candidates, len(self.low)))
        if self.index is None:
            return actions, self.rng.uniform(size=self.candidates)
        rows = np.array([self._row(percept, a) for a in actions])
        dist, idx = self.index.kneighbors(rows)
        return actions, np.asarray(self.y)[idx].mean(axis=1) + bonus * dist.mean(axis=1)

    def select(self, percept, role):
        actions, scores = self._scores(percept, self.bonus)
        return [float(v) for v in actions[int(np.argmax(scores))]]

    def exploit(self, percept):
        actions, scores = self._scores(percept, 0.0)
        return [float(v) for v in actions[int(np.argmax(scores))]]

    def predict(self, percept, action):
        if self.index is None:
            return 0.5
        _, idx = self.index.kneighbors([self._row(percept, action)])
        return float(np.asarray(self.y)[idx].mean())

    def observe(self, percept, action, success):
        self.x.append(self._row(percept, action))
        self.y.append(1.0 if success else 0.0)
        if len(self.x) >= self.k:
            self.index = NearestNeighbors(n_neighbors=self.k).fit(np.array(self.x))


def serve():
    """The JSON-lines protocol on stdin and stdout (docs/PROTOCOL.md)."""
    learner = None
    for line in sys.stdin:
        msg = json.loads(line)
        op = msg["op"]
        if op == "hello":
            learner = KnnUcb(msg["nonce"], msg["action_low"], msg["action_high"])
            answer = {"name": KnnUcb.name}
        elif op == "select":
            answer = {"action": learner.select(msg["percept"], msg["role"])}
        elif op == "exploit":
            answer = {"action": learner.exploit(msg["percept"])}
        elif op == "predict":
            answer = {"p": learner.predict(msg["percept"], msg["action"])}
        elif op == "observe":
            learner.observe(msg["percept"], msg["action"], msg["success"])
            answer = {}
        else:
            return
        sys.stdout.write(json.dumps(answer) + "\n")
        sys.stdout.flush()


def compare(epochs, out):
    """The same learner through graspbench.bench and through exec:, timed."""
    import warnings

    import graspbench

    warnings.simplefilter("ignore", UserWarning)
    started = time.perf_counter()
    api = graspbench.bench("sim-kinematic-v1", {"sklearn_knn": KnnUcb}, epochs=epochs, seed=1, out=f"{out}/api", threads=2)
    api_s = time.perf_counter() - started
    started = time.perf_counter()
    spec = f"exec:{sys.executable} {__file__}"
    ex = graspbench.bench("sim-kinematic-v1", {"sklearn_knn": spec}, epochs=epochs, seed=1, out=f"{out}/exec", threads=2)
    exec_s = time.perf_counter() - started
    same = api["learners"]["sklearn_knn"]["per_epoch_hit_rate"] == ex["learners"]["sklearn_knn"]["per_epoch_hit_rate"]
    print(f"python API {api_s:.1f} s, exec: {exec_s:.1f} s ({exec_s / api_s:.2f}x), mean hit rate "
          f"{api['learners']['sklearn_knn']['mean_hit_rate']:.3f} / {ex['learners']['sklearn_knn']['mean_hit_rate']:.3f}, identical: {same}")


if __name__ == "__main__":
    if "--compare" in sys.argv:
        epochs = int(sys.argv[sys.argv.index("--epochs") + 1]) if "--epochs" in sys.argv else 20
        compare(epochs, "results/sklearn-knn")
    else:
        serve()
