"""`graspbench dataset export`: a run's trials.csv as Parquet, read back by pyarrow and pandas
with the same rows, typed columns and the task's identity in the metadata."""

import json
import subprocess

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from _cli import binary_or_skip, run as _run


def test_the_parquet_file_holds_the_rows_of_trials_csv(tmp_path):
    run = tmp_path / "run"
    _run("bench", "--task", "sim-kinematic-v1", "--learner", "random", "--learner", "ie_id3",
         "--epochs", "2", "--interactions", "30", "--threads", "1", "--out", run)
    out = tmp_path / "trials.parquet"
    written = json.loads(_run("dataset", "export", run, "--out", out, "--json"))

    csv = pd.read_csv(run / "trials.csv", keep_default_na=False, dtype=str)
    table = pq.read_table(out)
    frame = table.to_pandas()
    assert written["rows"] == len(csv) == len(frame) > 0
    assert list(frame.columns) == list(csv.columns)
    # Typed: counters as integers, names as text, the outcome a boolean, the rest floats.
    assert str(table.schema.field("epoch").type) == "int64"
    assert str(table.schema.field("learner").type) == "string"
    assert str(table.schema.field("success").type) == "bool"
    assert str(table.schema.field("theta_deg").type) == "double"
    # The same values, cell by cell (an empty CSV cell is a null).
    for name in csv.columns:
        want = csv[name]
        got = frame[name]
        if name == "success":
            assert (got.astype(int).astype(str) == want).all(), name
        elif str(table.schema.field(name).type) == "int64":
            assert (got.astype(str) == want).all(), name
        elif str(table.schema.field(name).type) == "double":
            expect = np.array([float(v) if v != "" else np.nan for v in want])
            assert np.array_equal(got.to_numpy(dtype=float), expect, equal_nan=True), name
        else:
            assert (got.fillna("") == want).all(), name
    # The run's identity travels with the data.
    meta = {k.decode(): v.decode() for k, v in table.schema.metadata.items()}
    summary = json.loads((run / "summary.json").read_text())
    assert meta["graspbench.task"] == "sim-kinematic-v1"
    assert meta["graspbench.task_hash"] == summary["task_hash"]
    assert json.loads(meta["graspbench.manifest"])["seed"] == json.loads((run / "manifest.json").read_text())["seed"]


def test_a_folder_without_trials_is_refused_by_name(tmp_path):
    done = subprocess.run([str(binary_or_skip()), "dataset", "export", str(tmp_path), "--out", str(tmp_path / "x.parquet")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode != 0
    assert "no trials.csv" in done.stderr and str(tmp_path) in done.stderr
    assert not (tmp_path / "x.parquet").exists()
