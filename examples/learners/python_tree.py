#!/usr/bin/env python3
"""An example graspbench learner in plain Python (standard library only), protocol v1.

Run it with `graspbench bench --task sim-kinematic-v1 --learner "exec:python3
examples/learners/python_tree.py"` (or `paper sim --learner ...`). It reads one JSON
object per line on stdin and answers each with one line on stdout (docs/PROTOCOL.md).

The model: the action space is cut into a fixed grid of cells; for a percept, the
exemplars whose percept lies within CELL units of it in every attribute are its
neighbours, and each action cell keeps Beta(1 + successes, 1 + failures) counts over
those neighbours. `select` takes the cell with the highest upper confidence bound
(mean + Z standard deviations, ties to the first), `exploit` the highest mean, and the
action is drawn uniformly inside the cell from a generator seeded by the epoch's seed,
so a run is reproducible.
"""
import json
import math
import random
import sys

CELL = 15.0  # percept neighbourhood half-width, in the percept's units
BINS = [6, 3]  # action cells per action attribute (more attributes reuse the last)
Z = 1.5  # upper-bound width in standard deviations


class Learner:
    def __init__(self, hello):
        self.low = hello["action_low"]
        self.high = hello["action_high"]
        dims = len(self.low)
        self.bins = [BINS[min(i, len(BINS) - 1)] for i in range(dims)]
        # Protocol 2 sends an opaque per-epoch nonce (the seed and epoch only when not isolated).
        self.rng = random.Random(hello["nonce"])
        self.data = []  # (percept, cell, success)

    def n_cells(self):
        return math.prod(self.bins)

    def cell_of(self, action):
        index = 0
        for a, lo, hi, b in zip(action, self.low, self.high, self.bins):
            k = int((a - lo) / (hi - lo) * b) if hi > lo else 0
            index = index * b + min(max(k, 0), b - 1)
        return index

    def draw_in(self, cell):
        ks = []
        for b in reversed(self.bins):
            ks.append(cell % b)
            cell //= b
        ks.reverse()
        return [lo + (hi - lo) * (k + self.rng.random()) / b for lo, hi, k, b in zip(self.low, self.high, ks, self.bins)]

    def counts(self, percept):
        wins = [1.0] * self.n_cells()
        losses = [1.0] * self.n_cells()
        for p, cell, success in self.data:
            if all(abs(x - y) <= CELL for x, y in zip(p, percept)):
                if success:
                    wins[cell] += 1
                else:
                    losses[cell] += 1
        return wins, losses

    def best(self, percept, score):
        wins, losses = self.counts(percept)
        scores = [score(a, b) for a, b in zip(wins, losses)]
        return self.draw_in(max(range(len(scores)), key=scores.__getitem__))

    def select(self, percept):
        def ucb(a, b):
            n = a + b
            return a / n + Z * math.sqrt(a * b / (n * n * (n + 1)))

        return self.best(percept, ucb)

    def exploit(self, percept):
        return self.best(percept, lambda a, b: a / (a + b))

    def predict(self, percept, action):
        wins, losses = self.counts(percept)
        cell = self.cell_of(action)
        return wins[cell] / (wins[cell] + losses[cell])

    def observe(self, percept, action, success):
        self.data.append((percept, self.cell_of(action), success))


def main():
    learner = None
    for line in sys.stdin:
        msg = json.loads(line)
        op = msg["op"]
        if op == "end":
            break
        if op == "hello":
            learner = Learner(msg)
            answer = {"name": "python_tree", "schedule": ["learn"]}
        elif op == "select":
            answer = {"action": learner.select(msg["percept"])}
        elif op == "exploit":
            answer = {"action": learner.exploit(msg["percept"])}
        elif op == "predict":
            answer = {"p": learner.predict(msg["percept"], msg["action"])}
        elif op == "observe":
            learner.observe(msg["percept"], msg["action"], msg["success"])
            answer = {}
        else:
            answer = {"error": "unknown op " + op}
        sys.stdout.write(json.dumps(answer) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
