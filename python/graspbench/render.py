"""``render_mode="rgb_array"``: a top-view schematic of a grasp, drawn with NumPy alone.

The picture is what a person checking a learner wants at a glance, not a camera image: the
pad seen from above, the object as the box of its true extents where it lay (its yaw and
offset from the step's info), the perceived box dashed over it when the percept is one of
extents, the two jaws of the gripper at their full opening on the closing axis the action
chose (the object's w axis turned by φ), and a border in the outcome's colour (green for a
success, red for a failure, grey before the first grasp). θ tilts the approach out of this
view and is printed nowhere; the info dict has it.
"""

from __future__ import annotations

import numpy as np

#: Image size in pixels (height, width).
SIZE = (256, 256)
#: Millimetres shown across the image.
VIEW_MM = 240.0
_PAD = np.array([222, 214, 196], dtype=np.uint8)
_OBJECT = np.array([86, 132, 196], dtype=np.uint8)
_PERCEIVED = np.array([30, 30, 30], dtype=np.uint8)
_JAW = np.array([60, 60, 60], dtype=np.uint8)
_BORDER = {None: np.array([150, 150, 150], np.uint8), True: np.array([40, 170, 60], np.uint8), False: np.array([200, 50, 40], np.uint8)}


def _grid():
    """Pixel centres in mm, x to the right and y up, origin at the image centre."""
    h, w = SIZE
    scale = VIEW_MM / w
    xs = (np.arange(w) + 0.5 - w / 2) * scale
    ys = (h / 2 - np.arange(h) - 0.5) * scale
    return np.meshgrid(xs, ys)


def _in_box(x, y, centre, yaw_rad, half_x, half_y):
    """Mask of the pixels inside a box of half-sizes (half_x, half_y) turned by yaw."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    dx, dy = x - centre[0], y - centre[1]
    u = c * dx + s * dy
    v = -s * dx + c * dy
    return (np.abs(u) <= half_x) & (np.abs(v) <= half_y)


def _box_outline(x, y, centre, yaw_rad, half_x, half_y, width=1.2, dash=None):
    """Mask of a box's outline (optionally dashed with period ``dash`` mm)."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    dx, dy = x - centre[0], y - centre[1]
    u = c * dx + s * dy
    v = -s * dx + c * dy
    inside = (np.abs(u) <= half_x + width) & (np.abs(v) <= half_y + width)
    edge = inside & ((np.abs(np.abs(u) - half_x) <= width) | (np.abs(np.abs(v) - half_y) <= width))
    if dash:
        edge &= ((np.floor((u + v + 1000.0) / dash)).astype(int) % 2) == 0
    return edge


def draw(info: dict | None, percept_names: list[str], span_mm: float) -> np.ndarray:
    """The schematic of the grasp described by a step's ``info`` (``None``: the empty pad)
    as an ``(H, W, 3)`` ``uint8`` array."""
    image = np.empty(SIZE + (3,), dtype=np.uint8)
    image[:] = _PAD
    x, y = _grid()
    success = None
    if info is not None:
        success = bool(info["success"])
        centre = 1000.0 * np.asarray(info.get("placement_xy_m") or (0.0, 0.0), dtype=float)
        yaw = np.radians(float(info.get("placement_yaw_deg") or 0.0))
        _h, w, l = info["true_dims_mm"]
        # The object's l axis along its yaw, w across it (its action frame's axes).
        image[_in_box(x, y, centre, yaw, l / 2, w / 2)] = _OBJECT
        perceived = info.get("perceived_dims_mm")
        if perceived and percept_names[:3] == ["h_mm", "w_mm", "l_mm"] and all(v is not None for v in perceived[:3]):
            image[_box_outline(x, y, centre, yaw, perceived[2] / 2, perceived[1] / 2, dash=6.0)] = _PERCEIVED
        phi = np.radians(float(info["action"][1])) if len(info["action"]) > 1 else 0.0
        # The closing axis: the object's w axis turned by phi; the jaws sit at ± span / 2.
        closing = yaw + np.pi / 2 + phi
        for side in (-1.0, 1.0):
            jaw_centre = centre + side * (span_mm / 2 + 3.0) * np.array([np.cos(closing), np.sin(closing)])
            image[_in_box(x, y, jaw_centre, closing, 3.0, 12.0)] = _JAW
    border = 6
    colour = _BORDER[success]
    image[:border] = colour
    image[-border:] = colour
    image[:, :border] = colour
    image[:, -border:] = colour
    return image
