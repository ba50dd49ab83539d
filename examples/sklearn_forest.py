#!/usr/bin/env python3
"""A scikit-learn learner on the graspbench benchmark: a random forest over the joint
percept-action space with Thompson selection (each tree, fitted on a bootstrap sample, is a
draw from the posterior: `select` picks one tree at random and takes the candidate action it
rates best), run on `sim-kinematic-v1` through `graspbench.bench`.

    pip install .  scikit-learn          # from the clone
    python examples/sklearn_forest.py --epochs 20 --out results/sklearn-forest
    graspbench leaderboard results/sklearn-forest

Until it has seen both a success and a failure it acts uniformly at random.
"""

import argparse

import numpy as np
from sklearn.ensemble import RandomForestClassifier

import graspbench


class ForestThompson:
    """Random forest over (percept, action) -> success, Thompson selection over its trees."""

    name = "sklearn_forest"

    def __init__(self, seed, epoch, action_low, action_high, trees=25, candidates=64, refit_every=5, **_hello):
        self.rng = np.random.default_rng([seed, epoch])
        self.low, self.high = np.array(action_low), np.array(action_high)
        self.trees, self.candidates, self.refit_every = trees, candidates, refit_every
        self.x, self.y = [], []
        self.forest = None

    def _candidates(self, percept):
        actions = self.rng.uniform(self.low, self.high, size=(self.candidates, len(self.low)))
        return actions, np.hstack([np.tile(percept, (self.candidates, 1)), actions])

    def _best(self, percept, model):
        actions, rows = self._candidates(percept)
        if model is None:
            return actions[0].tolist()
        scores = model.predict_proba(rows)[:, 1]
        best = np.flatnonzero(scores == scores.max())
        return actions[self.rng.choice(best)].tolist()

    def select(self, percept, role):
        tree = None if self.forest is None else self.forest.estimators_[self.rng.integers(len(self.forest.estimators_))]
        return self._best(percept, tree)

    def exploit(self, percept):
        return self._best(percept, self.forest)

    def predict(self, percept, action):
        if self.forest is None:
            return 0.5
        return float(self.forest.predict_proba([list(percept) + list(action)])[0, 1])

    def observe(self, percept, action, success):
        self.x.append(list(percept) + list(action))
        self.y.append(int(success))
        if len(set(self.y)) == 2 and len(self.y) % self.refit_every == 0:
            forest = RandomForestClassifier(n_estimators=self.trees, min_samples_leaf=2,
                                            random_state=int(self.rng.integers(2**31)))
            self.forest = forest.fit(np.array(self.x), np.array(self.y))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="results/sklearn-forest")
    parser.add_argument("--baselines", action="store_true", help="also run ie_id3 and random for comparison")
    args = parser.parse_args()
    learners = {"sklearn_forest": ForestThompson}
    if args.baselines:
        learners.update({"ie_id3": "ie_id3", "random": "random"})
    summary = graspbench.bench("sim-kinematic-v1", learners, epochs=args.epochs, seed=args.seed, out=args.out)
    for name, score in summary["learners"].items():
        lo, hi = score["hit_rate_ci95"]
        print(f"{name:<16} mean hit rate {score['mean_hit_rate']:.3f}  95% CI [{lo:.3f}, {hi:.3f}]  failed epochs {score['failed_epochs']}")
    print(f"results in {args.out} ({summary['wall_s']:.1f} s)")


if __name__ == "__main__":
    main()
