#!/usr/bin/env python3
"""A convolutional network on range images, with Thompson sampling over an ensemble: the
deep-learning baseline of graspbench's range-image tasks (in the spirit of GQ-CNN: a depth
image and a candidate grasp in, a success probability out).

Each of `members` small networks (two convolutions over the 64 x 64 height map and its
validity mask, pooled, then a head over those features and the candidate action) is
trained on its own bootstrap resample of the attempts seen so far, so the spread between
members stands for what the data do not yet say. `select` draws one member and takes the
candidate action it rates best (Thompson sampling); `exploit` and `predict` use the
members' mean. Until it has seen both a success and a failure it acts uniformly at random.

    pip install .  torch                 # from the clone (CPU is enough)
    python examples/cnn_range.py --epochs 50 --out results/bench/cnn-range --baselines
    graspbench leaderboard results/bench/cnn-range

The network runs on one CPU thread per epoch (`torch.set_num_threads(1)`), as graspbench
runs epochs in parallel; every draw (weights, bootstrap, candidates) comes from the epoch's
nonce, so a run is reproducible on any number of threads.
"""

import argparse

import numpy as np
import torch
from torch import nn

import graspbench

#: Heights are scaled by this (mm) before the network sees them.
HEIGHT_SCALE_MM = 100.0


class RangeNet(nn.Module):
    """Image features, then a head over the features and one (normalised) action per row."""

    def __init__(self, channels: int, actions: int, width: int = 64):
        super().__init__()
        self.features = nn.Sequential(
            nn.Conv2d(channels, 8, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(8, 16, 3, stride=2, padding=1), nn.ReLU(),
            nn.AdaptiveAvgPool2d(4), nn.Flatten(),
        )
        self.head = nn.Sequential(nn.Linear(16 * 16 + actions, width), nn.ReLU(), nn.Linear(width, 1))

    def forward(self, images: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Success logits of `actions[i]` on `images[i]` (one image may serve every row)."""
        feats = self.features(images)
        if feats.shape[0] == 1 and actions.shape[0] > 1:
            feats = feats.expand(actions.shape[0], -1)
        return self.head(torch.cat([feats, actions], dim=1)).squeeze(1)


def image_of(percept, fields) -> np.ndarray:
    """The flat percept as a (channels, H, W) float32 array: one channel per 2-D field, in
    the order `percept_fields` lists them (heights scaled, the mask as it is)."""
    flat = np.asarray(percept, dtype=np.float32)
    channels, start = [], 0
    for name, shape, unit in fields:
        size = int(np.prod(shape)) if shape else 1
        if len(shape) == 2:
            values = flat[start:start + size].reshape(shape)
            channels.append(values / HEIGHT_SCALE_MM if unit == "mm" else values)
        start += size
    if not channels:
        raise ValueError("the cnn_range learner needs a range-image task (a percept with 2-D fields)")
    return np.stack(channels)


class CnnThompson:
    """An ensemble of :class:`RangeNet` over (range image, action) -> success, Thompson
    selection over its members."""

    name = "cnn_range"

    def __init__(self, nonce, percept_fields, action_low, action_high, members=4, candidates=64, train_every=10,
                 steps=20, batch=32, **_hello):
        torch.set_num_threads(1)
        self.rng = np.random.default_rng(nonce)
        torch.manual_seed(int(self.rng.integers(2**31)))
        self.fields = percept_fields
        self.low, self.high = np.array(action_low, dtype=np.float32), np.array(action_high, dtype=np.float32)
        self.candidates, self.train_every, self.steps, self.batch = candidates, train_every, steps, batch
        channels = sum(1 for _, shape, _ in percept_fields if len(shape) == 2)
        self.members = [RangeNet(channels, len(self.low)) for _ in range(members)]
        self.optims = [torch.optim.Adam(m.parameters(), lr=3e-3) for m in self.members]
        self.images, self.actions, self.labels = [], [], []
        self.trained = False

    def _norm(self, actions: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(((actions - self.low) / (self.high - self.low)).astype(np.float32))

    def _probabilities(self, percept, actions: np.ndarray, members) -> np.ndarray:
        image = torch.from_numpy(image_of(percept, self.fields)).unsqueeze(0)
        with torch.no_grad():
            probs = [torch.sigmoid(m(image, self._norm(actions))).numpy() for m in members]
        return np.mean(probs, axis=0)

    def _best(self, percept, members) -> list:
        actions = self.rng.uniform(self.low, self.high, size=(self.candidates, len(self.low))).astype(np.float32)
        if not self.trained:
            return actions[0].tolist()
        scores = self._probabilities(percept, actions, members)
        return actions[int(np.argmax(scores))].tolist()

    def select(self, percept, role):
        return self._best(percept, [self.members[self.rng.integers(len(self.members))]])

    def exploit(self, percept):
        return self._best(percept, self.members)

    def predict(self, percept, action):
        if not self.trained:
            return 0.5
        return float(self._probabilities(percept, np.array([action], dtype=np.float32), self.members)[0])

    def observe(self, percept, action, success):
        self.images.append(image_of(percept, self.fields))
        self.actions.append(np.asarray(action, dtype=np.float32))
        self.labels.append(float(success))
        if len(set(self.labels)) == 2 and len(self.labels) % self.train_every == 0:
            self._train()

    def _train(self):
        """`steps` Adam steps per member, each on a minibatch drawn with replacement (the
        member's bootstrap)."""
        images, labels = np.stack(self.images), np.array(self.labels, dtype=np.float32)
        actions = self._norm(np.stack(self.actions))
        loss_fn = nn.BCEWithLogitsLoss()
        for member, optim in zip(self.members, self.optims):
            for _ in range(self.steps):
                rows = self.rng.integers(len(labels), size=min(self.batch, len(labels)))
                optim.zero_grad()
                loss = loss_fn(member(torch.from_numpy(images[rows]), actions[rows]), torch.from_numpy(labels[rows]))
                loss.backward()
                optim.step()
        self.trained = True


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="sim-kinematic-range-v1", help="a range-image task (graspbench bench --list)")
    parser.add_argument("--epochs", type=int, default=None, help="the task's own unless given (changes its hash)")
    parser.add_argument("--out", default="results/bench/cnn-range")
    parser.add_argument("--baselines", action="store_true", help="also run ie_id3, knn_ci and random for comparison")
    args = parser.parse_args()
    learners = {"cnn_range": CnnThompson}
    if args.baselines:
        learners.update({"ie_id3": "ie_id3", "knn_ci": "knn_ci", "random": "random"})
    summary = graspbench.bench(args.task, learners, epochs=args.epochs, out=args.out)
    for name, score in summary["learners"].items():
        lo, hi = score["hit_rate_ci95"]
        print(f"{name:<10} mean hit rate {score['mean_hit_rate']:.3f}  95% CI [{lo:.3f}, {hi:.3f}]  failed epochs {score['failed_epochs']}")
    print(f"results in {args.out} ({summary['wall_s']:.1f} s)")


if __name__ == "__main__":
    main()
