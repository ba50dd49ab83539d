"""``render_mode="rgb_array"``: a top-view schematic of a grasp, drawn with NumPy alone.

The picture is what a person checking a learner wants at a glance, not a camera image: the
pad seen from above, the object as the box of its true extents where it lay (its w axis along
the placement's yaw, l across it; its offset from the step's info), the perceived box dashed
over it when the percept is one of extents, the two jaws of the gripper at their full opening
on the finger-closing axis of the action, and where the approach comes from (a line from the
aimed centre, as long as the approach's tilt φ makes it; a dot when it comes straight down).
The axes come from the native module (``graspbench._native.action_axes``: the rotation the
trial turns its gripper with, `Rz(θ)·Rx(φ)` in the object frame), so the closing axis turns
with θ from w and φ tilts the approach about it. The frame prints θ, φ and the outcome at the
top, a 50 mm scale bar and a legend at the bottom, and its border is in the outcome's colour
(green for a success, red for a failure, grey before the first grasp).
"""

from __future__ import annotations

import numpy as np

from graspbench import _native

#: Image size in pixels (height, width).
SIZE = (256, 256)
#: Millimetres shown across the image.
VIEW_MM = 240.0
#: The scale bar's length, mm.
SCALE_BAR_MM = 50.0
#: Where the approach line of a 90° tilt ends, mm from the aimed centre.
APPROACH_MM = 60.0
_PAD = np.array([222, 214, 196], dtype=np.uint8)
_OBJECT = np.array([86, 132, 196], dtype=np.uint8)
_PERCEIVED = np.array([30, 30, 30], dtype=np.uint8)
_JAW = np.array([60, 60, 60], dtype=np.uint8)
_APPROACH = np.array([230, 140, 30], dtype=np.uint8)
_TEXT = np.array([20, 20, 20], dtype=np.uint8)
_BORDER = {None: np.array([150, 150, 150], np.uint8), True: np.array([40, 170, 60], np.uint8), False: np.array([200, 50, 40], np.uint8)}

# A 3 x 5 pixel font: each glyph five rows of three bits, drawn at twice the size.
_GLYPHS = {
    "0": "111101101101111", "1": "010110010010111", "2": "111001111100111", "3": "111001111001111",
    "4": "101101111001001", "5": "111100111001111", "6": "111100111101111", "7": "111001001010010",
    "8": "111101111101111", "9": "111101111001111", "A": "010101111101101", "B": "110101110101110",
    "C": "011100100100011", "D": "110101101101110", "E": "111100110100111", "F": "111100110100100",
    "G": "011100101101011", "H": "101101111101101", "I": "111010010010111", "J": "001001001101010",
    "K": "101101110101101", "L": "100100100100111", "M": "101111111101101", "N": "110101101101101",
    "O": "010101101101010", "P": "110101110100100", "Q": "010101101110011", "R": "110101110101101",
    "S": "011100010001110", "T": "111010010010010", "U": "101101101101111", "V": "101101101101010",
    "W": "101101111111101", "X": "101101010101101", "Y": "101101010010010", "Z": "111001010100111",
    " ": "000000000000000", ".": "000000000000010", "-": "000000111000000", ":": "000010000010000",
    "=": "000111000111000", "°": "010101010000000", "θ": "010101111101010", "φ": "010111101111010",
    "/": "001001010100100", "(": "010100100100010", ")": "010001001001010", ",": "000000000010100",
}
_FONT_SCALE = 2
#: Pixels from one character's left edge to the next's.
_ADVANCE = 4 * _FONT_SCALE


def _grid():
    """Pixel centres in mm, x to the right and y up, origin at the image centre."""
    h, w = SIZE
    scale = VIEW_MM / w
    xs = (np.arange(w) + 0.5 - w / 2) * scale
    ys = (h / 2 - np.arange(h) - 0.5) * scale
    return np.meshgrid(xs, ys)


def _local(x, y, centre, yaw_rad):
    """Pixel coordinates in a frame at ``centre`` turned by ``yaw_rad``."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    dx, dy = x - centre[0], y - centre[1]
    return c * dx + s * dy, -s * dx + c * dy


def _in_box(x, y, centre, yaw_rad, half_x, half_y):
    """Mask of the pixels inside a box of half-sizes (half_x, half_y) turned by yaw."""
    u, v = _local(x, y, centre, yaw_rad)
    return (np.abs(u) <= half_x) & (np.abs(v) <= half_y)


def _box_outline(x, y, centre, yaw_rad, half_x, half_y, width=1.2, dash=None):
    """Mask of a box's outline (optionally dashed with period ``dash`` mm)."""
    u, v = _local(x, y, centre, yaw_rad)
    inside = (np.abs(u) <= half_x + width) & (np.abs(v) <= half_y + width)
    edge = inside & ((np.abs(np.abs(u) - half_x) <= width) | (np.abs(np.abs(v) - half_y) <= width))
    if dash:
        edge &= ((np.floor((u + v + 1000.0) / dash)).astype(int) % 2) == 0
    return edge


def _segment(x, y, start, end, width=1.0):
    """Mask of the pixels within ``width`` mm of the segment from ``start`` to ``end``."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    d = end - start
    length2 = float(d @ d)
    t = np.zeros_like(x) if length2 == 0.0 else np.clip(((x - start[0]) * d[0] + (y - start[1]) * d[1]) / length2, 0.0, 1.0)
    return np.hypot(x - (start[0] + t * d[0]), y - (start[1] + t * d[1])) <= width


def text_width(text: str) -> int:
    """The width in pixels :func:`draw_text` gives ``text``."""
    return len(text) * _ADVANCE - _FONT_SCALE


def draw_text(image: np.ndarray, text: str, row: int, col: int, colour=_TEXT) -> None:
    """Writes ``text`` (upper-cased; characters the font lacks as blanks) with its top-left
    corner at pixel (row, col), clipped to the image."""
    for i, ch in enumerate(text.upper()):
        bits = _GLYPHS.get(ch, _GLYPHS[" "])
        for k, bit in enumerate(bits):
            if bit == "1":
                r, c = row + (k // 3) * _FONT_SCALE, col + i * _ADVANCE + (k % 3) * _FONT_SCALE
                image[max(r, 0):max(r + _FONT_SCALE, 0), max(c, 0):max(c + _FONT_SCALE, 0)] = colour


def jaw_axis(info: dict) -> np.ndarray:
    """The horizontal unit vector the jaws are drawn along for a step's ``info``: the trial's
    finger-closing axis for its action in the frame of the placement's yaw."""
    closing, _ = _axes(info)
    xy = np.asarray(closing[:2], dtype=float)
    return xy / np.linalg.norm(xy)


def _axes(info: dict):
    """(closing, approach) world axes of the step's action, from the native action frame."""
    action = list(info["action"]) + [0.0, 0.0]
    return _native.action_axes(float(info.get("placement_yaw_deg") or 0.0), float(action[0]), float(action[1]))


def _draw_grasp(image, x, y, info, percept_names, span_mm):
    """The object, the perceived box, the jaws and the approach of one grasp."""
    centre = 1000.0 * np.asarray(info.get("placement_xy_m") or (0.0, 0.0), dtype=float)
    yaw = np.radians(float(info.get("placement_yaw_deg") or 0.0))
    _h, w, l = info["true_dims_mm"]
    # The object frame: w along its yaw (x), l across it (y), as the box collider is built.
    image[_in_box(x, y, centre, yaw, w / 2, l / 2)] = _OBJECT
    perceived = info.get("perceived_dims_mm")
    if perceived and percept_names[:3] == ["h_mm", "w_mm", "l_mm"] and all(v is not None for v in perceived[:3]):
        image[_box_outline(x, y, centre, yaw, perceived[1] / 2, perceived[2] / 2, dash=6.0)] = _PERCEIVED
    _, approach = _axes(info)
    axis = jaw_axis(info)
    angle = np.arctan2(axis[1], axis[0])
    # The jaws at the oracle's own opening (an oracle without a gripper draws none).
    for side in (-1.0, 1.0) if span_mm is not None else ():
        image[_in_box(x, y, centre + side * (span_mm / 2 + 3.0) * axis, angle, 3.0, 10.0)] = _JAW
    # Where the gripper comes from: against the approach's horizontal part.
    image[_segment(x, y, centre, centre - APPROACH_MM * np.asarray(approach[:2]), width=1.0)] = _APPROACH
    image[np.hypot(x - centre[0], y - centre[1]) <= 2.5] = _APPROACH


def _annotate(image, info, border):
    """θ, φ and the outcome at the top; the scale bar and the legend at the bottom."""
    h, w = image.shape[:2]
    action = list(info["action"]) + [0.0, 0.0]
    draw_text(image, f"θ{action[0]:.0f}° φ{action[1]:.0f}°", border + 3, border + 3)
    mode = "SUCCESS" if info["success"] else str(info.get("mode") or "FAILURE")
    draw_text(image, mode, border + 3, w - border - 3 - text_width(mode))
    # The scale bar: SCALE_BAR_MM long, with its length written beside it.
    bar_px = int(round(SCALE_BAR_MM * w / VIEW_MM))
    row, col = h - border - 8, border + 4
    image[row:row + 2, col:col + bar_px] = _TEXT
    image[row - 3:row + 2, col:col + 1] = _TEXT
    image[row - 3:row + 2, col + bar_px - 1:col + bar_px] = _TEXT
    draw_text(image, f"{SCALE_BAR_MM:.0f} MM", row - 7, col + bar_px + 4)
    # The legend, one swatch and word per element, right-aligned above the bottom border.
    items = [("TRUE", _OBJECT), ("SEEN", _PERCEIVED), ("JAWS", _JAW), ("FROM", _APPROACH)]
    col = w - border - 3 - sum(8 + text_width(name) + 6 for name, _ in items) + 6
    row = h - border - 14
    for name, colour in items:
        image[row + 2:row + 8, col:col + 6] = colour
        draw_text(image, name, row, col + 8)
        col += 8 + text_width(name) + 6


def draw(info: dict | None, percept_names: list[str], span_mm: float | None) -> np.ndarray:
    """The schematic of the grasp described by a step's ``info`` (``None``: the empty pad)
    as an ``(H, W, 3)`` ``uint8`` array, the jaws ``span_mm`` apart (the native session's
    ``gripper_span_mm``; ``None`` draws no jaws)."""
    image = np.empty(SIZE + (3,), dtype=np.uint8)
    image[:] = _PAD
    x, y = _grid()
    success = None
    border = 6
    if info is not None:
        success = bool(info["success"])
        _draw_grasp(image, x, y, info, percept_names, span_mm)
        _annotate(image, info, border)
    colour = _BORDER[success]
    image[:border] = colour
    image[-border:] = colour
    image[:, :border] = colour
    image[:, -border:] = colour
    return image
