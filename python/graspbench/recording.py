"""Rerun recordings of a graspbench trial or scan, from the JSON the crate writes
(``graspbench trial --replay FILE.json``, ``graspbench scan --replay FILE.json``).

It needs numpy and ``rerun-sdk`` only, not graspbench's native module: the ``graspbench``
binary runs this very file (embedded in it) with any interpreter that has
``pip install rerun-sdk==0.36.3`` when a replay's name ends in ``.rrd``. By hand::

    python -m graspbench.recording trial.json trial.rrd [more.json more.rrd ...]
    rerun trial.rrd

A trial's recording, on the ``sim_time`` timeline:

- ``world/<body>`` for every body (``object``, ``foam``, ``palm``, ``finger_left``,
  ``finger_right``, ``link_1`` … ``link_6``): a ``Transform3D`` per frame, its mesh under
  ``world/<body>/mesh``; the object's true surface is ``world/object/mesh`` and its convex
  hulls ``world/object/hulls/<k>`` (hide or show them together in the viewer);
  ``world/table`` and ``world/pedestal`` are fixed;
- ``world/contacts``: ``Arrows3D`` at every contact of the object or the gripper, the
  force on the object (or on the gripper part), 1 cm per ``ARROW_N_PER_CM`` newtons;
- ``plots/finger_force_n/{left,right}``, ``plots/opening_mm``, ``plots/lift_mm``,
  ``plots/slip_mm``: ``Scalars``;
- ``events``: a ``TextLog`` at each change of phase and one for the outcome.

A scan's recording: ``range_image`` (``DepthImage``, heights in metres),
``world/scan/points_raw`` and ``world/scan/points_used`` (``Points3D``),
``world/scan/object`` (the true surface) and ``world/scan/fit`` (the fitted superquadric).
"""

import json
import os
import sys

# The exit code that tells the graspbench binary what to install.
EXIT_MISSING_SDK = 3
# The rerun-sdk this module is written and tested against.
RERUN_SDK = "rerun-sdk==0.36.3"

try:
    import numpy as np
    import rerun as rr
except ImportError as missing:  # pragma: no cover - exercised by the binary's error path
    if __name__ == "__main__":
        print(f"{missing}; pip install {RERUN_SDK} numpy", file=sys.stderr)
        sys.exit(EXIT_MISSING_SDK)
    raise

# Newtons per centimetre of a contact arrow.
ARROW_N_PER_CM = 1.0
# Colours (RGBA) of the bodies and of the hulls, which cycle; the object's surface is
# translucent so that the contact arrows, drawn into it from its surface, show.
COLORS = {
    "object": [70, 110, 200, 150],
    "foam": [240, 200, 120, 255],
    "palm": [90, 90, 90, 255],
    "finger_left": [40, 40, 40, 255],
    "finger_right": [40, 40, 40, 255],
    "table": [200, 190, 170, 255],
    "pedestal": [150, 150, 160, 255],
}
LINK_COLOR = [230, 140, 40, 255]
HULL_COLORS = [[230, 80, 80, 110], [80, 200, 120, 110], [240, 200, 60, 110], [170, 90, 220, 110], [60, 190, 220, 110]]


def _mesh(part_list, color):
    """One ``Mesh3D`` of the meshes in ``part_list`` (dicts with vertices and triangles)."""
    vertices, triangles, offset = [], [], 0
    for part in part_list:
        v = np.asarray(part["vertices"], dtype=np.float32).reshape(-1, 3)
        t = np.asarray(part["triangles"], dtype=np.uint32).reshape(-1, 3)
        vertices.append(v)
        triangles.append(t + offset)
        offset += len(v)
    v = np.concatenate(vertices)
    return rr.Mesh3D(vertex_positions=v, triangle_indices=np.concatenate(triangles), albedo_factor=color)


def _log_meshes(rec, meshes):
    """Logs every body's meshes once (static): the object's surface and its hulls apart."""
    by_body = {}
    for m in meshes:
        by_body.setdefault(m["body"], []).append(m)
    for body, parts in by_body.items():
        color = COLORS.get(body, LINK_COLOR)
        visual = [p for p in parts if p["role"] == "visual"]
        collision = [p for p in parts if p["role"] == "collision"]
        rec.log(f"world/{body}/mesh", _mesh(visual or collision, color), static=True)
        if body == "object":
            for k, hull in enumerate(collision):
                rec.log(f"world/object/hulls/{k}", _mesh([hull], HULL_COLORS[k % len(HULL_COLORS)]), static=True)


def _transform(pose):
    x, y, z, qw, qx, qy, qz = pose
    return rr.Transform3D(translation=[x, y, z], quaternion=rr.Quaternion(xyzw=[qx, qy, qz, qw]))


def _contact_arrows(contacts):
    """Arrows of the contact forces: on the object when it is one side, else on the second."""
    origins, vectors, labels = [], [], []
    for c in contacts:
        sign = -1.0 if c["between"][0] == "object" else 1.0
        length = c["force_n"] / ARROW_N_PER_CM * 0.01
        origins.append(c["point_m"])
        vectors.append([sign * n * length for n in c["normal"]])
        labels.append(f"{c['between'][0]}–{c['between'][1]} {c['force_n']:.1f} N")
    return rr.Arrows3D(
        origins=np.asarray(origins, dtype=np.float32).reshape(-1, 3),
        vectors=np.asarray(vectors, dtype=np.float32).reshape(-1, 3),
        radii=0.002,
        colors=[220, 30, 30],
        labels=labels,
        show_labels=False,
    )


def _log_series_styles(rec):
    for path, name in [
        ("plots/finger_force_n/left", "left finger force, N"),
        ("plots/finger_force_n/right", "right finger force, N"),
        ("plots/opening_mm", "opening, mm"),
        ("plots/lift_mm", "lift, mm"),
        ("plots/slip_mm", "slip, mm"),
    ]:
        rec.log(path, rr.SeriesLines(names=name), static=True)


def trial_blueprint(time_panel=None):
    """The trial's default layout: the 3D scene looking at the pad, the finger forces, the
    opening, lift and slip, and the events; ``time_panel``, if given, replaces the default
    ``rrb.TimePanel(timeline="sim_time")``."""
    import rerun.blueprint as rrb

    scene = rrb.Spatial3DView(
        origin="world",
        name="trial",
        eye_controls=rrb.EyeControls3D(position=[0.10, 0.30, 0.24], look_target=[0.0, 0.0, 0.11], eye_up=[0.0, 0.0, 1.0]),
    )
    plots = rrb.Vertical(
        rrb.TimeSeriesView(origin="plots/finger_force_n", name="finger forces, N"),
        rrb.TimeSeriesView(origin="plots", contents=["plots/opening_mm", "plots/lift_mm", "plots/slip_mm"], name="opening, lift, slip, mm"),
        rrb.TextLogView(origin="events", name="phases and outcome"),
    )
    time_panel = time_panel or rrb.TimePanel(timeline="sim_time")
    return rrb.Blueprint(rrb.Horizontal(scene, plots, column_shares=[3, 2]), time_panel, collapse_panels=True)


def scan_blueprint():
    """The scan's default layout: the points and the fit in 3D beside the range image."""
    import rerun.blueprint as rrb

    scene = rrb.Spatial3DView(
        origin="world",
        name="scan",
        eye_controls=rrb.EyeControls3D(position=[0.22, -0.28, 0.25], look_target=[0.0, 0.0, 0.03], eye_up=[0.0, 0.0, 1.0]),
    )
    side = rrb.Vertical(rrb.Spatial2DView(origin="range_image", name="range image"), rrb.TextLogView(origin="events", name="fit"))
    return rrb.Blueprint(rrb.Horizontal(scene, side, column_shares=[3, 2]), collapse_panels=True)


def log_trial(rec, replay):
    """Logs a trial's replay (the parsed JSON) to the recording stream ``rec``."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    _log_meshes(rec, replay.get("meshes", []))
    _log_series_styles(rec)
    phase = None
    for frame in replay["frames"]:
        rec.set_time("sim_time", duration=frame["t_s"])
        for name, pose in frame["bodies"]:
            rec.log(f"world/{name}", _transform(pose))
        rec.log("world/contacts", _contact_arrows(frame.get("contacts", [])))
        left, right = frame["finger_forces_n"]
        rec.log("plots/finger_force_n/left", rr.Scalars(left))
        rec.log("plots/finger_force_n/right", rr.Scalars(right))
        rec.log("plots/opening_mm", rr.Scalars(frame["opening_m"] * 1e3))
        rec.log("plots/lift_mm", rr.Scalars(frame["lift_m"] * 1e3))
        rec.log("plots/slip_mm", rr.Scalars(frame["slip_m"] * 1e3))
        if frame["phase"] != phase:
            phase = frame["phase"]
            rec.log("events", rr.TextLog(f"phase: {phase}", level=rr.TextLogLevel.INFO))
    report = replay.get("report", {})
    outcome = report.get("outcome", "unknown")
    detail = f" ({report['reason']})" if "reason" in report else ""
    forces = report.get("finger_forces_n", [0.0, 0.0])
    text = f"outcome: {outcome}{detail}; finger forces {forces[0]:.2f} N, {forces[1]:.2f} N, lift {report.get('lift_m', 0.0) * 1e3:.1f} mm"
    level = rr.TextLogLevel.INFO if outcome == "Success" else rr.TextLogLevel.WARN
    rec.log("events", rr.TextLog(text, level=level))


def log_scan(rec, scan):
    """Logs a scan (the parsed JSON) to the recording stream ``rec``."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    image = scan["range_image"]
    heights = np.array([[np.nan if h is None else h for h in row] for row in image["heights_m"]], dtype=np.float32)
    # Row 0 is the first stripe (lowest y): flipped so that +y is up in the image.
    rec.log("range_image", rr.DepthImage(np.nan_to_num(heights[::-1], nan=0.0), meter=1.0), static=True)
    for name, color in [("points_raw_m", [150, 150, 150]), ("points_used_m", [220, 40, 40])]:
        points = np.asarray(scan[name], dtype=np.float32).reshape(-1, 3)
        rec.log(f"world/scan/{name[:-2]}", rr.Points3D(points, radii=0.0008, colors=color), static=True)
    if scan.get("object_meshes"):
        rec.log("world/scan/object", _mesh(scan["object_meshes"], [70, 110, 200, 120]), static=True)
    fit = scan["fit"]
    if "mesh" in fit:
        rec.log("world/scan/fit", _mesh([fit["mesh"]], [80, 200, 120, 140]), static=True)
        hwl = ", ".join(f"{v * 1e3:.1f}" for v in fit["hwl"])
        rec.log("events", rr.TextLog(f"fit: h, w, l = {hwl} mm; eps = {fit['eps'][0]:.2f}, {fit['eps'][1]:.2f}"), static=True)
    else:
        rec.log("events", rr.TextLog(f"no fit: {fit.get('error', 'unknown')}", level=rr.TextLogLevel.WARN), static=True)


def convert(json_path, rrd_path, time_panel=None):
    """Writes the recording ``rrd_path`` from the trial or scan JSON at ``json_path``; the
    file appears whole (written under a hidden name, then renamed). ``time_panel`` replaces a
    trial's default time panel (``scripts/screenshot-recording`` plays it to its end)."""
    with open(json_path, encoding="utf-8") as f:
        data = json.load(f)
    kind = data.get("kind", "trial")
    if kind not in ("trial", "scan"):
        raise ValueError(f"{json_path}: field `kind` is {kind!r}, expected 'trial' or 'scan'")
    name = os.path.splitext(os.path.basename(rrd_path))[0]
    rec = rr.RecordingStream("graspbench", recording_id=f"{kind}-{name}")
    directory = os.path.dirname(os.path.abspath(rrd_path))
    hidden = os.path.join(directory, f".{os.path.basename(rrd_path)}.partial")
    rec.save(hidden)
    # Sent as the active layout, so that opening the file shows it even where the viewer
    # remembers another layout for graspbench's recordings.
    rec.send_blueprint(trial_blueprint(time_panel) if kind == "trial" else scan_blueprint(), make_active=True)
    (log_trial if kind == "trial" else log_scan)(rec, data)
    rec.flush()
    rec.disconnect()
    os.replace(hidden, rrd_path)


def main(argv=None):
    """``python -m graspbench.recording IN.json OUT.rrd [IN2.json OUT2.rrd ...]``."""
    args = sys.argv[1:] if argv is None else argv
    if not args or len(args) % 2:
        print("usage: python -m graspbench.recording IN.json OUT.rrd [IN2.json OUT2.rrd ...]", file=sys.stderr)
        return 2
    for json_path, rrd_path in zip(args[::2], args[1::2]):
        try:
            convert(json_path, rrd_path)
        except (OSError, ValueError, KeyError) as e:
            print(f"{json_path}: {e!r}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
