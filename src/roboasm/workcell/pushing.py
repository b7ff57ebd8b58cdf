"""Pushing a part home: the closed fingertips on its trailing end, then along its axis to its seat.

A part that sits flush or sunk in its host at its mate (a headed pin in hinge knuckles) leaves no
room for fingers there: it is inserted held as far as its grasp clears the host
(``insert(host, stop_short=...)``), let go, and pushed the rest of the way with empty, closed
fingers. ``push`` starts from the part's actual pose (within the lead-in tolerance of its axis, as
``insert``) and from the TCP's (on the part's centre line, pointing along the axis, behind its
trailing end); the tips move straight onto that end, then on with the part to its seat.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import InsertionError, ToolError, WorkcellError
from roboasm.boxes import corners
from roboasm.constants import LEAD_IN_ANGLE_DEG, LEAD_IN_MM
from roboasm.types import Pose
from roboasm.workcell.state import Attachment

if TYPE_CHECKING:
    from roboasm.workcell.handling import Handler, Mate

__all__ = ["PUSH_GAP", "PUSH_OPEN", "push", "push_frame"]

Mat = NDArray[np.float64]

PUSH_OPEN = 0.002
"""Fingers open at most this much in all (m) count as closed for a push: a gap narrower than any
finger of the default rack's finger grippers is thick (2.5 mm at the thinnest), so the pair presses
as one pad."""
PUSH_GAP = 0.005
"""How far behind a part's trailing end (m) its ``push:<part>`` frame stands the fingertips: clear of
it when the arm gets there, a straight 5 mm for ``push()`` to close."""
PUSH_COVER = 0.001
"""How far inside the closed fingers' pad (m) ``push:<part>`` puts the centre of the part's trailing
end, so the push goes through the pad and not past its edge (``push()`` needs it on the pad)."""
_LEVEL = 0.5
"""TCP y at least this far up (cosine of 60 degrees from vertical): the push goes sideways."""
_SLACK = 1e-6
"""Rounding slack (m) in comparisons of distances along an axis."""


def push(h: Handler, robot: str, part: str, host: str, path: list[Sequence[float]]) -> None:
    """Push ``part``, standing on its axis in ``host``, home with the closed fingertips: straight
    along the axis onto its trailing end, then on with it to its seat."""
    tool = h.tool_of(robot)
    h.known_part(part)
    h.known_part(host)
    h.design_host(part, host)
    _can_push(h, tool)
    m = h.mate(part, host)
    tolerance = f"{LEAD_IN_MM:.1f} mm, {LEAD_IN_ANGLE_DEG:.1f} degrees"
    if m.lateral_mm > LEAD_IN_MM or m.angle_deg > LEAD_IN_ANGLE_DEG or m.remaining < -1e-4:
        raise InsertionError(part, host, m.lateral_mm, m.angle_deg, tolerance)
    tcp = h.sim.cell.tcp(tool)
    across, along, tilt = _behind(h, part, m, tcp)
    half = _pad(h, tool)  # the end's centre on the pad, where the push goes through it
    if abs(across[0]) > half[0] or abs(across[1]) > half[1] or tilt > LEAD_IN_ANGLE_DEG or along < -_SLACK:
        raise InsertionError.because(
            part,
            host,
            f"the closed fingertips of {tool} are not behind its trailing end: its centre is at "
            f"({across[0] * 1e3:.1f}, {across[1] * 1e3:.1f}) mm in TCP x and y (the pad reaches "
            f"{half[0] * 1e3:.1f} and {half[1] * 1e3:.1f} mm), {along * 1e3:.1f} mm ahead along TCP z, which "
            f"is {tilt:.1f} degrees off its axis (at most {LEAD_IN_ANGLE_DEG:.1f}); move the TCP to "
            f"frame('push:{part}') first",
        )
    tcp[:3, 3] += along * m.axis
    h.sim.move_linear(robot, Pose.from_matrix(tcp), path)  # the tips meet the trailing end
    _carry(h, part, Attachment.held(tool, np.linalg.inv(tcp) @ h.sim.cell.part_pose(part)))
    tcp[:3, 3] += m.remaining * m.axis
    extra = {frozenset((f"part/{part}", f"part/{n}")) for n in (host, *h.sim.cell.design_contacts(part))}
    before = h.sim.cell.state.parts[part]
    try:
        h.sim.move_linear(robot, Pose.from_matrix(tcp), path, extra=extra)
    except WorkcellError:
        _carry(h, part, before)
        raise
    _carry(h, part, Attachment.mated(host, np.linalg.inv(h.sim.cell.part_pose(host)) @ m.target))
    h.sim.note(seated=part, host=host, by="push")


def _carry(h: Handler, part: str, attachment: Attachment) -> None:
    """Make ``attachment`` the part's in the cell's current state."""
    now = h.sim.cell.state
    h.sim.cell.apply(now.model_copy(update={"parts": dict(now.parts) | {part: attachment}}))


def _can_push(h: Handler, tool: str) -> None:
    """ToolError unless ``tool`` holds nothing and its fingers are closed."""
    held, spec = h.holding(tool), h.sim.layout.config.gripper(tool)
    if held is not None:
        raise ToolError(f"{tool} holds {held}: push() pushes with empty fingers; release() it first")
    if spec.grips == "bit":
        raise ToolError(f"{tool} has no fingers to push with; mount a finger gripper")
    if h.sim.cell.state.fingers[tool] > PUSH_OPEN:
        raise ToolError(f"the fingers of {tool} are open; close() them to push with their tips")


def push_frame(h: Handler, part: str, host: str) -> Mat:
    """The TCP pose (world) to push ``part`` into ``host`` from: :data:`PUSH_GAP` behind its
    trailing end, TCP z along its insertion axis, TCP x level. For a part going in sideways, TCP y
    points up and the pad of the tool that pushes it (its grasp's) stands over the end's centre by
    all but :data:`PUSH_COVER`: below a sideways part is what it sits on or in, so the pad stays
    above."""
    m = h.mate(part, host)
    z = m.axis
    x = np.cross((0.0, 0.0, 1.0), z)
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-6 else np.array([1.0, 0.0, 0.0])
    y = np.cross(z, x)
    frame = np.eye(4)
    frame[:3, :3] = np.column_stack([x, y, z])
    frame[:3, 3] = _trailing_end(h, part, z) - PUSH_GAP * z
    pusher = h.sim.layout.pushers.get(part)
    if pusher is not None and float(y[2]) > _LEVEL:  # sideways: the pad over the end, not below it
        frame[:3, 3] += (_pad(h, pusher)[1] - PUSH_COVER) * y
    return frame


def _trailing_end(h: Handler, part: str, axis: Mat) -> Mat:
    """The middle of the face of ``part``'s box that goes in last (world)."""
    lo, hi = h.local_box[part]
    pose = h.sim.cell.part_pose(part)
    axis_in_part = pose[:3, :3].T @ axis
    centre = (lo + hi) / 2
    back = min(float((c - centre) @ axis_in_part) for c in corners(lo, hi))
    return np.asarray(pose[:3, :3] @ (centre + back * axis_in_part) + pose[:3, 3], dtype=float)


def _behind(h: Handler, part: str, m: Mate, tcp: Mat) -> tuple[Mat, float, float]:
    """Where ``part``'s trailing end is from the TCP: across (TCP x and y, m), ahead along the axis
    (m), and TCP z's tilt from the axis (degrees)."""
    offset = _trailing_end(h, part, m.axis) - tcp[:3, 3]
    along = float(offset @ m.axis)
    across = tcp[:3, :2].T @ (offset - along * m.axis)
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(tcp[:3, 2] @ m.axis)))))
    return across, along, tilt


def _pad(h: Handler, tool: str) -> Mat:
    """Half extents (m) in TCP x and y of the closed fingers' tips: two fingers side by side across
    x, each its thickness, and their width across y."""
    thick, wide = h.sim.layout.config.gripper(tool).finger_size
    return np.array([thick, wide / 2])
