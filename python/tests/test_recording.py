"""Rerun recordings: the graspbench binary writes a successful and a failed trial (and a scan)
as .rrd through the embedded converter, and rerun-sdk's own tools (``rerun rrd verify``,
``rerun rrd print``) read them back: the entities are there, with one transform per frame."""

import json
import os
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import pytest

from graspbench import recording

from _cli import candidates, find_binary

ROOT = Path(__file__).resolve().parents[2]
RERUN = Path(sys.executable).with_name("rerun")


def _binary():
    """The graspbench binary (:func:`_cli.find_binary`); this module's tests need it."""
    found = find_binary()
    assert found, f"no graspbench binary at {', '.join(map(str, candidates()))}: run `cargo build` or set GRASPBENCH_BIN"
    return found


def _graspbench(*args):
    env = dict(os.environ, GRASPBENCH_PYTHON=sys.executable)
    done = subprocess.run([str(_binary()), *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done


# The recording's own entities; the blueprint's (the layout, under /container, /view, …) have
# random ids.
RECORDED = ("/world", "/plots", "/events", "/range_image")


def _chunks(rrd):
    """``rerun rrd print``'s summary: rows per (entity path, archetype) of the recorded
    entities, e.g. ``("/world/object", "Transform3D") -> 134``."""
    done = subprocess.run([str(RERUN), "rrd", "print", str(rrd)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    rows = defaultdict(int)
    for m in re.finditer(r"with (\d+) rows \([^)]*\) - (\S+) - data columns: \[([^\]]*)\]", done.stdout):
        if not m.group(2).startswith(RECORDED):
            continue
        for archetype in {c.split(":")[0] for c in m.group(3).split()}:
            rows[(m.group(2), archetype)] += int(m.group(1))
    assert rows, done.stdout[:2000]
    return rows


def _verify(rrd):
    done = subprocess.run([str(RERUN), "rrd", "verify", str(rrd)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "verified without error" in done.stdout + done.stderr


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    """A successful stapler grasp and a failed box grasp (fingers across its 100 mm length),
    each as replay JSON and recording."""
    out = tmp_path_factory.mktemp("recordings")
    runs = {
        "success": ["--object", "stapler", "--theta", "0", "--phi", "0"],
        "failure": ["--object", "box:40x60x100", "--theta", "90", "--phi", "0"],
    }
    result = {}
    for name, args in runs.items():
        rrd = out / f"{name}.rrd"
        done = _graspbench("trial", *args, "--json", "--replay", str(rrd))
        report = json.loads(done.stdout)
        replay = json.loads(rrd.with_suffix(".json").read_text())
        result[name] = (report, replay, rrd)
    return result


def test_a_successful_and_a_failed_trial_are_recorded(trials):
    assert trials["success"][0]["outcome"] == "Success"
    assert trials["failure"][0]["outcome"] != "Success"
    for report, replay, rrd in trials.values():
        _verify(rrd)
        rows = _chunks(rrd)
        frames = len(replay["frames"])
        assert frames > 50
        bodies = [name for name, _ in replay["frames"][0]["bodies"]]
        assert bodies[:5] == ["object", "foam", "palm", "finger_left", "finger_right"]
        assert [f"link_{k}" for k in range(1, 7)] == bodies[5:]
        for body in bodies:
            assert rows[(f"/world/{body}", "Transform3D")] == frames, body
            assert rows[(f"/world/{body}/mesh", "Mesh3D")] == 1, body
        for fixed in ("table", "pedestal"):
            assert rows[(f"/world/{fixed}/mesh", "Mesh3D")] == 1
        assert rows[("/world/contacts", "Arrows3D")] == frames
        for series in ("finger_force_n/left", "finger_force_n/right", "opening_mm", "lift_mm", "slip_mm"):
            assert rows[(f"/plots/{series}", "Scalars")] == frames, series
        phases = [f["phase"] for f in replay["frames"]]
        changes = 1 + sum(a != b for a, b in zip(phases, phases[1:]))
        assert rows[("/events", "TextLog")] == changes + 1  # every phase change, and the outcome
        assert replay["report"]["outcome"] == report["outcome"]


def test_the_stapler_shows_its_hulls_and_its_grip(trials):
    report, replay, rrd = trials["success"]
    rows = _chunks(rrd)
    hulls = [m for m in replay["meshes"] if m["body"] == "object" and m["role"] == "collision"]
    assert len(hulls) >= 2, "the stapler collides as a convex decomposition"
    for k in range(len(hulls)):
        assert rows[(f"/world/object/hulls/{k}", "Mesh3D")] == 1
    # Held: during the hold both fingers press the object, about the 10 N grip force, and the
    # contact arrows show it.
    hold = [f for f in replay["frames"] if f["phase"] == "hold"]
    assert hold and all(min(f["finger_forces_n"]) > 5.0 for f in hold)
    last = hold[-1]
    for finger in ("finger_left", "finger_right"):
        force = sum(c["force_n"] for c in last["contacts"] if set(c["between"]) == {"object", finger})
        assert abs(force - last["finger_forces_n"][0 if finger == "finger_left" else 1]) < 0.01 * force
    assert last["lift_m"] > 0.05 and replay["frames"][0]["phase"] == "transit"


def test_the_module_converts_by_hand(trials, tmp_path):
    """``python -m graspbench.recording IN.json OUT.rrd`` writes the same entities."""
    _, _, rrd = trials["failure"]
    again = tmp_path / "again.rrd"
    done = subprocess.run([sys.executable, "-m", "graspbench.recording", str(rrd.with_suffix(".json")), str(again)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert set(_chunks(again)) == set(_chunks(rrd))
    assert not list(tmp_path.glob(".*.partial"))


def test_a_scan_recording_holds_the_image_the_points_and_the_fit(tmp_path):
    rrd = tmp_path / "scan.rrd"
    _graspbench("scan", "--object", "stapler", "--yaw", "30", "--out", str(tmp_path / "scan"), "--replay", str(rrd))
    _verify(rrd)
    rows = _chunks(rrd)
    for entity, archetype in [
        ("/range_image", "DepthImage"),
        ("/world/scan/points_raw", "Points3D"),
        ("/world/scan/points_used", "Points3D"),
        ("/world/scan/object", "Mesh3D"),
        ("/world/scan/fit", "Mesh3D"),
    ]:
        assert rows[(entity, archetype)] == 1, entity
    scan = json.loads(rrd.with_suffix(".json").read_text())
    image = scan["range_image"]
    assert len(scan["points_raw_m"]) == sum(h is not None for row in image["heights_m"] for h in row)


def test_bad_input_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"kind": "movie"}))
    with pytest.raises(ValueError, match="field `kind` is 'movie'"):
        recording.convert(str(bad), str(tmp_path / "bad.rrd"))
    assert recording.main([str(tmp_path / "missing.json"), str(tmp_path / "x.rrd")]) == 1
    assert not (tmp_path / "x.rrd").exists()


def test_a_study_writes_recordings_that_verify(tmp_path):
    """``paper sim --oracle physics --replay-dir DIR --replay-format rrd``: each recorded trial
    is ``<job>-<index>-<outcome>`` as JSON, SVG and a recording that rerun-sdk verifies, with
    one transform of the object per frame and the outcome the JSON names."""
    replays = tmp_path / "replays"
    _graspbench(
        "paper", "sim", "--oracle", "physics", "--mount", "free", "--learners", "random",
        "--epochs", "1", "--interactions", "1", "--classification-window", "1", "--out", str(tmp_path / "sim"),
        "--replay-dir", str(replays), "--replay-format", "rrd", "--replay-first", "2",
    )  # fmt: skip
    rrds = sorted(replays.glob("*.rrd"))
    assert [p.stem.rsplit("-", 1)[0] for p in rrds] == ["l0-e0-0", "l0-e0-1"], rrds
    for rrd in rrds:
        _verify(rrd)
        replay = json.loads(rrd.with_suffix(".json").read_text())
        assert rrd.with_suffix(".svg").is_file()
        assert replay["trial"]["job"] == "l0-e0" and replay["trial"]["learner"] == "random"
        outcome = replay["report"]["outcome"]
        assert rrd.stem.endswith("-" + re.sub(r"(?<!^)(?=[A-Z])", "_", outcome).lower()), (rrd, outcome)
        rows = _chunks(rrd)
        # A frame every fifth tick from the end of the settle: 39 for the shorter of these two
        # trials (247 ticks, 50 of them the settle); the last within five ticks of the end.
        frames = replay["frames"]
        assert rows[("/world/object", "Transform3D")] == len(frames) > 30
        times = [f["t_s"] for f in frames]
        assert times == sorted(set(times)) and replay["report"]["sim_s"] - times[-1] <= 5 * 0.006 + 1e-9
    assert not list(replays.glob(".*.partial"))
