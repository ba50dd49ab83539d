"""Shared helpers of the Python package's tests."""

import random
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "learners"))
sys.path.insert(0, str(ROOT / "examples"))


class Recorder:
    """A uniformly random Python learner that logs every (percept, action, success) it learns
    from into ``log`` (a list shared by the test)."""

    def __init__(self, log, seed, epoch, action_low, action_high, **_hello):
        self.rng = random.Random(seed * 1_000_003 + epoch)
        self.low, self.high = action_low, action_high
        self.log = log

    def _draw(self):
        return [self.rng.uniform(lo, hi) for lo, hi in zip(self.low, self.high)]

    def select(self, percept, role):
        assert role == "learn"
        return self._draw()

    def exploit(self, percept):
        return self._draw()

    def predict(self, percept, action):
        return 0.5

    def observe(self, percept, action, success):
        self.log.append((list(percept), list(action), bool(success)))


@pytest.fixture
def out(tmp_path):
    """A run folder that does not exist yet."""
    return tmp_path / "run"
