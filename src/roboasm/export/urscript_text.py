"""The text of a URScript program: numbers, pose literals, the handshake functions, the whole program.

A program is ``def <robot>_program(): ... end`` followed by the line that calls it. Its body starts
with two comments (run, design, estimated times), one ``global <name>_frame = p[...]`` per frame
that can be re-taught, and the two handshake functions; then come the statements written for the
robot, each motion with its blend radius filled in (:func:`render`).

Interlock: only the robot holding the *turn* moves. When the acting robot changes from A to B (at
a subtask boundary, or inside a subtask whose script moves both), A calls ``handoff()`` and B
``accept_handoff()``, a four-phase handshake (:func:`handshake`):

1. A waits until its acknowledge input is low, then raises its request output;
2. B, waiting for its request input to be high, raises its acknowledge output;
3. A sees the acknowledge, drops its request and waits for the acknowledge to drop;
4. B sees the request drop, drops its acknowledge and proceeds; A next waits for its turn back.

Each step waits for a level, not an edge, so no edge can be missed whatever the timing.
**Wiring assumption:** each robot's standard digital output ``n`` is wired to the other robot's
standard digital input ``n``, for ``n`` = :attr:`UrOptions.handoff_io` (request) and
:attr:`UrOptions.ack_io` (acknowledge). Both programs clear both outputs when they start. Cells of
one or two robots only.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.export.urscript_options import UrOptions
from roboasm.types import Pose

__all__ = [
    "Line",
    "handshake",
    "number",
    "numbers",
    "one_line",
    "pose_literal",
    "program_text",
    "render",
    "rotation_vector",
]

Mat = NDArray[np.float64]
Line = tuple[str, str]
"""One statement of a program body: its kind (``code``, ``comment``, ``move``, or ``via``: a motion to
a planned via point whose text carries its own checked blend radius) and its text."""

_DECIMALS = 8
"""Digits after the point of joints (rad) and poses (m, rad): 1e-8."""


def rotation_vector(m: Mat) -> tuple[float, float, float]:
    """The rotation of the 4x4 (or 3x3) ``m`` as a rotation vector (axis times angle, rad)."""
    full = np.eye(4)
    full[:3, :3] = np.asarray(m, dtype=float)[:3, :3]
    w, x, y, z = Pose.from_matrix(full).quaternion
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-15:
        return (0.0, 0.0, 0.0)
    lead = next((v for v in (x, y, z) if abs(v) > 1e-9), 0.0)
    if abs(w) < 1e-12 and lead < 0:  # a half turn: +-pi about the axis is the same; print one of them
        x, y, z = -x, -y, -z
    angle = 2.0 * math.atan2(s, w)
    return (x / s * angle, y / s * angle, z / s * angle)


def number(v: float) -> str:
    """A number with :data:`_DECIMALS` digits, never ``-0.0...``."""
    text = f"{v:.{_DECIMALS}f}"
    return f"{0.0:.{_DECIMALS}f}" if float(text) == 0.0 else text


def numbers(values: Any) -> str:
    """Numbers separated by commas."""
    return ", ".join(number(float(v)) for v in values)


def pose_literal(m: Mat) -> str:
    """A 4x4 pose as a URScript pose literal ``p[x, y, z, rx, ry, rz]``."""
    return f"p[{numbers([*m[:3, 3], *rotation_vector(m)])}]"


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines too) as one space."""
    return " ".join(text.split())


def handshake(o: UrOptions) -> list[str]:
    """The two handshake functions, ``handoff()`` and ``accept_handoff()`` (see the module docstring)."""
    h, a = o.handoff_io, o.ack_io
    return [
        "def handoff():",
        *_wait(a, False),
        f"  set_standard_digital_out({h}, True)",
        *_wait(a, True),
        f"  set_standard_digital_out({h}, False)",
        *_wait(a, False),
        "end",
        "def accept_handoff():",
        *_wait(h, True),
        f"  set_standard_digital_out({a}, True)",
        *_wait(h, False),
        f"  set_standard_digital_out({a}, False)",
        "end",
    ]


def _wait(line: int, high: bool) -> list[str]:
    """A loop that waits, in sync with the controller, until standard input ``line`` is ``high``."""
    test = "not " if high else ""
    return [f"  while {test}get_standard_digital_in({line}):", "    sync()", "  end"]


def render(lines: list[Line], blend: float) -> list[str]:
    """Statements as text; a motion blends only into a motion that directly follows it."""
    out = []
    for k, (kind, text) in enumerate(lines):
        if kind != "move":
            out.append(text)
            continue
        following = next((kd for kd, _ in lines[k + 1 :] if kd != "comment"), None)
        out.append(f"{text}, r={blend if following in ('move', 'via') else 0.0:g})")
    return out


def program_text(
    robot: str, comments: list[str], frames: dict[str, Mat], lines: list[Line], o: UrOptions
) -> str:
    """The whole program of ``robot``: header comments, frames, handshake, then its statements."""
    header = [
        *comments,
        *(f"global {n}_frame = {pose_literal(m)}" for n, m in frames.items()),
        *handshake(o),
    ]
    body = header + render(lines, o.blend_radius)
    name = f"{robot}_program"
    return "\n".join([f"def {name}():", *(f"  {line}" for line in body), "end", f"{name}()", ""])
