"""The graspbench binary for the tests that drive the CLI: $GRASPBENCH_BIN (scripts/test sets
it), else the newer of the workspace's debug and release builds."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def candidates() -> list[Path]:
    """Where the binary may be, in the order the tests look."""
    given = os.environ.get("GRASPBENCH_BIN")
    return [Path(given)] if given else [ROOT / "target" / p / "graspbench" for p in ("debug", "release")]


def find_binary() -> Path | None:
    """The newest built binary among :func:`candidates`, or None when none is built."""
    found = [c for c in candidates() if c.is_file()]
    return max(found, key=lambda p: p.stat().st_mtime) if found else None


def binary_or_skip() -> Path:
    """:func:`find_binary`, skipping the test when no binary is built."""
    found = find_binary()
    if found is None:
        pytest.skip("no graspbench binary built (cargo build); scripts/test sets GRASPBENCH_BIN")
    return found


def run(*args) -> str:
    """Runs the binary (skipping without one) from the workspace's root with ``args`` and
    returns its stdout; a failure fails the test with its stderr."""
    done = subprocess.run([str(binary_or_skip()), *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout
