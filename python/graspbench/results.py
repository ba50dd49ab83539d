"""Run folders as data: ``load_run(DIR)`` reads a run's ``trials.csv`` into a pandas
DataFrame (when pandas is installed) or a NumPy structured array, and its ``summary.json``
and ``manifest.json`` into dicts."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Columns of ``trials.csv`` read as text; the others are numbers (empty cells are NaN).
TEXT_COLUMNS = {"learner", "role", "object_name", "mode"}
#: Columns read as 0/1 booleans.
BOOL_COLUMNS = {"success"}
#: Counters and indices, read as int64 when every cell is a whole number (a laboratory run's
#: ``object`` is the object's name, and stays text).
INT_COLUMNS = {"epoch", "interaction", "object", "run", "trial"}


@dataclass
class Run:
    """One run folder's results."""

    #: One row per attempt: a pandas DataFrame, or a NumPy structured array without pandas.
    trials: object
    #: ``summary.json``.
    summary: dict
    #: ``manifest.json`` (configuration, seed, version, commit), empty if the folder has none.
    manifest: dict
    #: The folder.
    path: Path


def _column_type(name: str, values: list[str]):
    if name in BOOL_COLUMNS:
        return np.bool_
    if name in TEXT_COLUMNS:
        return f"U{max([len(v) for v in values] + [1])}"
    if name in INT_COLUMNS and all(v.lstrip("-").isdigit() for v in values):
        return np.int64
    try:
        [float(v) for v in values if v != ""]
    except ValueError:
        return f"U{max([len(v) for v in values] + [1])}"
    return np.float64


def _convert(value: str, kind):
    if kind is np.bool_:
        return value in ("1", "true", "True")
    if kind is np.float64:
        return float(value) if value != "" else np.nan
    if kind is np.int64:
        return int(value)
    return value


def _structured(path: Path) -> np.ndarray:
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None:
            raise ValueError(f"{path}: empty file, expected a header")
        rows = list(reader)
    columns = list(zip(*rows)) if rows else [[] for _ in header]
    kinds = [_column_type(name, list(col)) for name, col in zip(header, columns)]
    dtype = np.dtype([(name, kind) for name, kind in zip(header, kinds)])
    return np.array([tuple(_convert(v, k) for v, k in zip(row, kinds)) for row in rows], dtype=dtype)


def load_run(path, frame: bool | None = None) -> Run:
    """Loads the run folder ``path`` (a ``graspbench bench``, ``paper sim`` or ``paper lab``
    run). ``frame``: True for a pandas DataFrame (pandas required), False for a NumPy
    structured array, None (default) for a DataFrame when pandas is installed."""
    path = Path(path)
    trials_csv = path / "trials.csv"
    summary_json = path / "summary.json"
    for required in (trials_csv, summary_json):
        if not required.is_file():
            raise FileNotFoundError(f"{required}: not found; is {path} a graspbench run folder?")
    summary = json.loads(summary_json.read_text())
    manifest_json = path / "manifest.json"
    manifest = json.loads(manifest_json.read_text()) if manifest_json.is_file() else {}
    if frame is None:
        try:
            import pandas  # noqa: F401
            frame = True
        except ImportError:
            frame = False
    array = _structured(trials_csv)
    if frame:
        import pandas

        trials = pandas.DataFrame.from_records(array)
    else:
        trials = array
    return Run(trials=trials, summary=summary, manifest=manifest, path=path)
