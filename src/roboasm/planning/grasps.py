"""Part geometry and grasp frames: where a gripper's TCP goes on a part, or why it cannot.

A part's :class:`Shape` is taken in the assembly frame, which the generated vise keeps aligned
with the world; a :class:`Rest` says which of its faces lies on the tray.

A grasp comes from above in the tray (TCP z down), centred on the part, the fingers closing across
its narrowest horizontal extent (the other one if that fails). The fingertips go as deep as keeps
the fingers on the part (the grip ``handling`` checks: the fingers span the TCP's z from
``-finger_length`` to 0) and clear of everything already assembled when the part goes in: the
closed fingers, the gripper's body and the wrist over the whole insertion from the approach
frame, the opened fingers as they back away. Parts already mated are the boxes of their convex
collision pieces (what the simulation collides; the whole bounding box where the design folder has
none: an angle bracket's box would fill the space over its flange), the vise, its jaws and the
table are boxes. A slender part that goes into a host is held near the end that goes in last; the
grasp written to ``workcell.toml`` (what ``grasp_pose`` gives every script) is the one checked.

Two tools grip otherwise (``GripperConfig.grips``). An inside grip stands its closed fingers on the
axis of a bore that opens at the part's top and opens them against it: the bore's diameter is the
width it holds, and the fingers are checked only against parts that fill that bore (anything else
would have to be inside the part). A bit stands its tip on the part's top end, along the insertion
(a screw driven down its own axis): the width across that end is what it holds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from roboasm.bores import Bore, bores_of
from roboasm.boxes import corners
from roboasm.constants import END_MARGIN, WIDTH_TOLERANCE
from roboasm.design.model import Assembly, Part
from roboasm.workcell.config import GripperConfig, PoseSpec
from roboasm.workcell.layout import standoff

__all__ = [
    "FINGER",
    "INSIDE_PLAY",
    "Grasp",
    "Mate",
    "Rect",
    "Rest",
    "Shape",
    "finger_size",
    "held_gap",
    "plan_grasp",
    "pose_spec",
    "release_opening",
    "shapes",
    "standoff",
    "tray_zones",
]

Mat = NDArray[np.float64]
FINGER = 0.01
"""Finger thickness across the closing direction and half its width along it (m)."""
_CLEAR = 3e-4
"""Least clearance (m) between the tool and an obstacle along the TCP axis."""
_LATERAL = 2e-4
"""Sideways overlap (m) below which the tool only touches an obstacle."""
_RETREAT = 0.1
"""How far the released tool backs away along its axis (the planner's CLEARANCE, m)."""
_WRIST = (0.045, 0.12)
"""Half-width and length (m) of the tool changer and wrist behind the tool plate."""
_ZONE = 0.003
"""Extra room (m) around the finger and body zones of a grasp in the tray."""
INSIDE_PLAY = 0.001
"""Room (m) each side between the closed fingers of an inside grip and the bore they go into: the
lead-in a part's position in the tray allows (``constants.LEAD_IN_MM``)."""
_ALONG = 0.999
"""A bore lies along the TCP axis when the cosine between them is at least this (2.6 degrees)."""
_OPENS = 1e-3
"""A bore opens at a face (or runs through) when its entry or depth is within this of it (m)."""
Rect = NDArray[np.float64]
"""``[x0, y0, x1, y1]``: an axis-aligned rectangle in the tray plane."""


@dataclass(frozen=True)
class Shape:
    """One part's geometry: points and box in the assembly frame, its box in its own frame."""

    part: Part
    points: Mat
    lo: Mat
    hi: Mat
    com: Mat
    rotation: Mat
    origin: Mat
    local: tuple[Mat, Mat]
    round_axis: Mat | None = None
    from_mesh: bool = False
    pieces: tuple[tuple[Mat, Mat], ...] = ()
    """Boxes (assembly frame) of its convex collision pieces, where the design folder has them."""
    bores: tuple[Bore, ...] = ()
    """Its round holes, where an inside grip can open (a part already in one is an obstacle)."""

    def boxes(self) -> list[tuple[Mat, Mat]]:
        """The part as boxes in the assembly frame: its collision pieces', else its bounding box."""
        return list(self.pieces) or [(self.lo, self.hi)]

    def to_part(self, points: Mat) -> Mat:
        """Assembly-frame points in the part's own frame."""
        return np.asarray((points - self.origin) @ self.rotation)


def shapes(assembly: Assembly, folder: Path | None) -> dict[str, Shape]:
    """Every part's :class:`Shape`; its mesh (``folder``-relative) gives the points where it exists."""
    cache: dict[str, Mat | None] = {}
    return {p.id: _shape(assembly, p, folder, cache) for p in assembly.parts}


def _shape(assembly: Assembly, part: Part, folder: Path | None, cache: dict[str, Mat | None]) -> Shape:
    """One part's :class:`Shape` (meshes read once each, through ``cache``)."""
    rotation, origin = part.pose.rotation_matrix(), np.asarray(part.pose.position, dtype=float)
    lo, hi = np.asarray(part.bbox.min, dtype=float), np.asarray(part.bbox.max, dtype=float)
    mesh = None
    if folder is not None and part.mesh:
        if part.mesh not in cache:
            cache[part.mesh] = _vertices(folder / part.mesh)
        mesh = cache[part.mesh]
    points = corners(lo, hi) if mesh is None else mesh @ rotation.T + origin
    moved = (corners(lo, hi) - origin) @ rotation
    return Shape(
        part=part,
        points=points,
        lo=lo,
        hi=hi,
        com=np.asarray(part.center_of_mass, dtype=float),
        rotation=rotation,
        origin=origin,
        local=(moved.min(axis=0), moved.max(axis=0)),
        round_axis=_round_axis(assembly, part, hi - lo),
        from_mesh=mesh is not None,
        pieces=_piece_boxes(part, folder, cache),
        bores=bores_of(assembly, part.id),
    )


def _piece_boxes(
    part: Part, folder: Path | None, cache: dict[str, Mat | None]
) -> tuple[tuple[Mat, Mat], ...]:
    """The boxes (assembly frame) of the part's convex collision pieces; none if any is unreadable."""
    if folder is None:
        return ()
    rotation, origin = part.pose.rotation_matrix(), np.asarray(part.pose.position, dtype=float)
    out = []
    for piece in part.collision:
        if piece not in cache:
            cache[piece] = _vertices(folder / piece)
        found = cache[piece]
        if found is None:  # a piece missing: the whole bounding box stands for the part
            return ()
        points = found @ rotation.T + origin
        out.append((points.min(axis=0), points.max(axis=0)))
    return tuple(out)


def _vertices(path: Path) -> Mat | None:
    """Mesh vertices (part frame, m), or None if the file is missing or unreadable."""
    if not path.is_file():
        return None
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh")
    except (ValueError, OSError):
        return None
    vertices: Mat = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), dtype=np.float64)
    return vertices if len(vertices) >= 4 else None


def _round_axis(assembly: Assembly, part: Part, size: Mat) -> Mat | None:
    """The axis of a cylinder fit through the part if its cross-section is round, else None."""
    for joint in assembly.joints:
        if part.id in (joint.a, joint.b) and joint.axis is not None:
            axis = np.abs(np.asarray(joint.axis, dtype=float))
            k = int(np.argmax(axis))
            if axis[k] > 0.999:
                cross = [float(size[j]) for j in range(3) if j != k]
                if max(cross) <= min(cross) * 1.16:
                    return np.asarray(joint.axis, dtype=float)
    return None


@dataclass(frozen=True)
class Rest:
    """A way to lie in the tray: ``down`` (assembly frame) rests on it; ``tilt`` turns it so."""

    down: Mat
    tilt: Mat
    kind: str


@dataclass(frozen=True)
class Mate:
    """What a part meets when it goes in: its host, direction and travel, the boxes already there."""

    host: str | None
    direction: Mat
    travel: float
    obstacles: list[tuple[str, Mat, Mat]]
    slender: bool


@dataclass(frozen=True)
class Grasp:
    """A grasp of ``part`` by ``gripper``: TCP axes and origin in the part frame."""

    part: str
    gripper: str
    rotation: Mat
    position: Mat
    """The TCP origin in the part frame: centred across the part, and for a slender part that goes
    into a host, near the end that goes in last (the fingers stay clear of the host)."""
    width: float
    opening: float
    """How wide the built-in planner opens the fingers to pick it."""
    tip: float
    """Fingertip height above the tray top (m)."""
    push: float = 0.0
    """Held so, the part stops this far (m) short of its seat and is pushed home (see
    :mod:`~roboasm.planning.pushing`); 0: held all the way in."""


def plan_grasp(shape: Shape, rest: Rest, gripper: GripperConfig, mate: Mate) -> Grasp | str:
    """The grasp of ``shape`` lying as ``rest`` by ``gripper``, or why there is none."""
    tilted = rest.tilt @ shape.rotation  # part frame -> tray frame (before the yaw)
    local = corners(*shape.local) @ tilted.T
    across = [0, 1] if np.ptp(local[:, 0]) <= np.ptp(local[:, 1]) else [1, 0]
    why: list[str] = []
    for k in across:
        found = _GRIPS[gripper.grips](shape, tilted, k, gripper, mate)
        if isinstance(found, Grasp):
            return found
        why += [found] if found not in why else []
    return "; turned a quarter, ".join(why)


def _axes(tilted: Mat, k: int) -> Mat:
    """TCP axes in the part frame: z down in the tray, x (the fingers' closing) along tray axis ``k``."""
    x = np.eye(3)[k]
    z = np.array([0.0, 0.0, -1.0])
    return np.asarray(tilted.T @ np.column_stack([x, np.cross(z, x), z]))


def _grasp_across(shape: Shape, tilted: Mat, k: int, gripper: GripperConfig, mate: Mate) -> Grasp | str:
    """The grasp with the fingers closing along tray axis ``k``, or why there is none."""
    g = _axes(tilted, k)
    if float((shape.rotation @ g[:, 2])[2]) > 0.1:
        return "its TCP would point up at its mate"
    box = corners(*shape.local) @ g
    lo, hi = box.min(axis=0), box.max(axis=0)
    width = float(hi[0] - lo[0])
    holds = gripper.holds
    if not holds.takes(width) or width > gripper.stroke + WIDTH_TOLERANCE:
        return (
            f"too {'narrow' if width < holds.min_width else 'wide'}: {width * 1e3:.1f} mm across the fingers "
            f"of {gripper.name}, which grips {holds.min_width * 1e3:.0f} to {holds.max_width * 1e3:.0f} mm"
        )
    tight = shape.to_part(corners(shape.lo, shape.hi)) @ g
    top, bottom = float(tight[:, 2].min()), float(tight[:, 2].max())
    centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    shift = _trailing_shift(shape, g, mate) @ g
    tcp = centre + np.array([shift[0], shift[1], 0.0])
    depth = _depth(
        shape, g, mate, tcp=tcp, shift_u=float(shift[2]), extent=(top, bottom), width=width, gripper=gripper
    )
    if isinstance(depth, str):
        return depth
    position = g @ (centre + np.array([0.0, 0.0, depth])) + g @ shift
    size = shape.local[1] - shape.local[0]
    opening = min(gripper.stroke, max(float(size[0]), float(size[1])) + 0.012)
    return Grasp(shape.part.id, gripper.name, g, position, width, opening, bottom - depth - float(shift[2]))


def _grasp_inside(shape: Shape, tilted: Mat, k: int, gripper: GripperConfig, mate: Mate) -> Grasp | str:
    """The grasp with the fingers going into a bore that opens at the part's top in the tray and
    opening against it along tray axis ``k``, or why there is none."""
    g = _axes(tilted, k)
    if float((shape.rotation @ g[:, 2])[2]) > 0.1:
        return "its TCP would point up at its mate"
    tight = shape.to_part(corners(shape.lo, shape.hi)) @ g
    top, bottom = float(tight[:, 2].min()), float(tight[:, 2].max())
    why = f"it has no bore along the fingers of {gripper.name}"
    for bore in shape.bores:
        length = _open_length(bore, g, (top, bottom))
        if length is None:
            continue
        thick, wide = finger_size(gripper)
        if math.hypot(thick, wide / 2) + INSIDE_PLAY > bore.diameter / 2:
            why = (
                f"its {bore.diameter * 1e3:.1f} mm bore is narrower than the closed fingers of {gripper.name}"
            )
            continue
        if not gripper.holds.takes(bore.diameter):
            why = (
                f"its {bore.diameter * 1e3:.1f} mm bore is outside what {gripper.name} opens in "
                f"({gripper.holds.min_width * 1e3:.0f} to {gripper.holds.max_width * 1e3:.0f} mm)"
            )
            continue
        tcp = np.array([*(bore.origin @ g)[:2], 0.0])
        span, filling = (top, top + length), frozenset(bore.filled_by)
        depth = _depth(
            shape,
            g,
            mate,
            tcp=tcp,
            shift_u=0.0,
            extent=span,
            width=bore.diameter,
            gripper=gripper,
            in_bore=filling,
        )
        if isinstance(depth, str):
            why = depth
            continue
        opening = max(0.0, bore.diameter - 2 * finger_size(gripper)[0] - 2 * INSIDE_PLAY)
        position = g @ (tcp + np.array([0.0, 0.0, depth]))
        return Grasp(shape.part.id, gripper.name, g, position, bore.diameter, opening, bottom - depth)
    return why


def _grasp_bit(shape: Shape, tilted: Mat, k: int, gripper: GripperConfig, mate: Mate) -> Grasp | str:
    """The grasp with the bit on the part's top end in the tray, along its insertion (a screw
    driven down its own axis), or why there is none."""
    g = _axes(tilted, k)
    if float((shape.rotation @ g[:, 2]) @ mate.direction) < _ALONG:
        return f"the bit of {gripper.name} would not point along its insertion"
    tight = shape.to_part(corners(shape.lo, shape.hi)) @ g
    lo, hi = tight.min(axis=0), tight.max(axis=0)
    width = float(min(hi[0] - lo[0], hi[1] - lo[1]))
    if not gripper.holds.takes(width):
        said = "narrow" if width < gripper.holds.min_width else "wide"
        drives = f"{gripper.holds.min_width * 1e3:.0f} to {gripper.holds.max_width * 1e3:.0f} mm"
        return f"too {said}: {width * 1e3:.1f} mm across its end for the bit of {gripper.name} ({drives})"
    tcp = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    top = float(lo[2])
    extent = (top, float(hi[2]))
    # the bit, thinner than the screw's end it stands in, follows the screw into the host's hole:
    # the screw's own insertion clears it there (the host's pieces' boxes would fill the hole)
    beside = frozenset([mate.host]) if mate.host is not None else None
    depth = _depth(
        shape,
        g,
        mate,
        tcp=tcp,
        shift_u=0.0,
        extent=extent,
        width=width,
        gripper=gripper,
        at=top,
        beside=beside,
    )
    if isinstance(depth, str):
        return depth
    position = g @ (tcp + np.array([0.0, 0.0, depth]))
    return Grasp(shape.part.id, gripper.name, g, position, width, 0.0, float(hi[2]) - depth)


def _open_length(bore: Bore, g: Mat, extent: tuple[float, float]) -> float | None:
    """How deep fingers coming down the TCP axis can go into ``bore`` from the part's top (m); None
    if it does not lie along that axis or does not open at the top."""
    if abs(float(bore.axis @ g[:, 2])) < _ALONG:
        return None
    top, bottom = extent
    height = bottom - top
    if bore.depth is None or bore.depth >= height - _OPENS:  # through the part
        return height
    entry = float(bore.origin @ g[:, 2])
    return bore.depth if abs(entry - top) <= _OPENS else None


def _trailing_shift(shape: Shape, g: Mat, mate: Mate) -> Mat:
    """The move of the grasp from the part's middle toward a slender part's trailing end, so the
    fingers stay clear of the host it goes into (part frame); none if gripped from its end."""
    if not mate.slender:
        return np.zeros(3)
    axis = shape.rotation.T @ mate.direction
    if abs(float(g[:, 2] @ axis)) > 0.5:
        return np.zeros(3)
    length = float(np.abs(axis) @ (shape.local[1] - shape.local[0]))
    return np.asarray(-(length / 2 - END_MARGIN) * axis)


_GRIPS = {"outside": _grasp_across, "inside": _grasp_inside, "bit": _grasp_bit}
"""The grasp of each kind of grip (``GripperConfig.grips``)."""


def finger_size(gripper: GripperConfig) -> tuple[float, float]:
    """A finger's thickness along the closing direction and its width across it (m), as configured."""
    return gripper.finger_size


def held_gap(gripper: GripperConfig, width: float) -> float:
    """The gap between the fingers (m) holding a part ``width`` across, or, for an inside grip,
    opened in a bore ``width`` across."""
    if gripper.grips == "bit":
        return 0.0
    return width if gripper.grips == "outside" else max(0.0, width - 2 * finger_size(gripper)[0])


def release_opening(gripper: GripperConfig, width: float) -> float:
    """How far apart the fingers stand once they let go of a part ``width`` across (m).

    ``handling.release`` backs each finger off by the tool's ``release_room``: outward (else it
    opens fully), or, for an inside grip, inward (else it closes fully).
    """
    room, gap = gripper.release_room, held_gap(gripper, width)
    if gripper.grips == "bit":
        return 0.0
    if gripper.grips == "inside":
        return 0.0 if room is None else max(0.0, gap - 2 * room)
    return gripper.stroke if room is None else min(gripper.stroke, gap + 2 * room)


def _elements(width: float, gripper: GripperConfig) -> list[tuple[Mat, float, float, bool, str]]:
    """The tool as boxes: (lateral rectangle, u from, u to, swept along the insertion, what it is)."""
    fl, tcp = gripper.finger_length, float(np.linalg.norm(gripper.tcp.position))
    bx, by = gripper.body[0] / 2, gripper.body[1] / 2
    thick, half_y = finger_size(gripper)[0], finger_size(gripper)[1] / 2
    gap = held_gap(gripper, width)
    open_x = release_opening(gripper, width) / 2
    out: list[tuple[Mat, float, float, bool, str]] = []
    for side in (-1, 1):
        closed = sorted((side * gap / 2, side * (gap / 2 + thick)))
        opened = sorted((side * open_x, side * (open_x + thick)))
        out.append((np.array([closed[0], -half_y, closed[1], half_y]), -fl, 0.0, True, "fingers"))
        out.append(
            (np.array([opened[0], -half_y, opened[1], half_y]), -fl - _RETREAT, 0.0, False, "opened fingers")
        )
    out.append((np.array([-bx, -by, bx, by]), -tcp, -(fl - 0.005), True, "body"))
    out.append((np.array([-bx, -by, bx, by]), -tcp - _RETREAT, -(fl - 0.005), False, "body"))
    w = _WRIST[0]
    out.append((np.array([-w, -w, w, w]), -tcp - _WRIST[1], -tcp, True, "wrist"))
    return out


def _obstacle_boxes(shape: Shape, g: Mat, mate: Mate) -> list[tuple[str, Mat, Mat, bool]]:
    """Obstacles in grasp coordinates (part frame turned to the TCP axes): at the mate and swept."""
    out = []
    for name, lo, hi in mate.obstacles:
        box = corners(lo, hi)
        still = shape.to_part(box) @ g
        swept = np.vstack([still, shape.to_part(box + mate.travel * mate.direction) @ g])
        out.append((name, still.min(axis=0), still.max(axis=0), False))
        out.append((name, swept.min(axis=0), swept.max(axis=0), True))
    return out


def _depth(
    shape: Shape,
    g: Mat,
    mate: Mate,
    *,
    tcp: Mat,
    shift_u: float,
    extent: tuple[float, float],
    width: float,
    gripper: GripperConfig,
    at: float | None = None,
    in_bore: frozenset[str] | None = None,
    beside: frozenset[str] | None = None,
) -> float | str:
    """The fingertips' u (depth coordinate) for the grasp: nearest the preferred grip, clear of all
    (``at``: the one depth there may be, a bit's on the part's end; ``in_bore``: the fingers stand
    in the part's own bore, where only these parts, those that fill it, can be: no other is tested
    against them, whose boxes would fill the bore's corner of a housing's convex pieces; ``beside``:
    parts the fingers are not tested against, a hole's host where a bit follows its screw in)."""
    top, bottom = extent
    height = bottom - top
    least = min(0.001, 0.4 * height)
    low = top + least + max(0.0, -shift_u)
    high = min(bottom - least, top + gripper.finger_length - 0.006) - max(0.0, shift_u)
    if at is not None:
        low = high = at
    if high < low:
        return f"it is too thin for the fingers of {gripper.name} ({height * 1e3:.1f} mm)"
    banned: list[tuple[float, float, str]] = []
    obstacles = _obstacle_boxes(shape, g, mate)
    for rect, a, b, swept, what in _elements(width, gripper):
        for name, lo, hi, moving in obstacles:
            if in_bore is not None and "fingers" in what and name not in in_bore:
                continue
            if beside is not None and "fingers" in what and name in beside:
                continue
            if moving != swept or not _overlaps(rect, lo - tcp, hi - tcp):
                continue
            banned.append((lo[2] - b - _CLEAR - shift_u, hi[2] - a + _CLEAR - shift_u, f"{what}\0{name}"))
    want = top + min(0.5 * height, 0.6 * (gripper.finger_length - 0.005), 0.03) if at is None else at
    best = _nearest_free(low, high, banned, want)
    if best is None:
        hits: dict[str, set[str]] = {}
        for a, b, tag in banned:
            if a < high and b > low:
                what, name = tag.split("\0")
                hits.setdefault(what, set()).add(name)
        said = [f"{what} {', '.join(sorted(names))}" for what, names in hits.items()]
        first = next(iter(hits))
        said[0] = f"the {first} of {gripper.name} would hit {', '.join(sorted(hits[first]))}"
        return f"{'; its '.join(said)} at its mate"
    return best


def _overlaps(rect: Mat, lo: Mat, hi: Mat) -> bool:
    """True if ``rect`` (sideways, in grasp coordinates) cuts into the box ``lo``..``hi``."""
    return bool(
        rect[0] < hi[0] - _LATERAL
        and lo[0] < rect[2] - _LATERAL
        and rect[1] < hi[1] - _LATERAL
        and lo[1] < rect[3] - _LATERAL
    )


def _nearest_free(
    low: float, high: float, banned: list[tuple[float, float, str]], want: float
) -> float | None:
    """The value in [low, high] outside every open interval of ``banned`` nearest ``want``."""
    free = [(low, high)]
    for a, b, _ in sorted(banned):
        free = [
            piece for lo, hi in free for piece in ((lo, min(hi, a)), (max(lo, b), hi)) if piece[1] >= piece[0]
        ]
    if not free:
        return None
    return min((min(max(want, lo), hi) for lo, hi in free), key=lambda v: abs(v - want))


def tray_zones(
    grasp: Grasp, gripper: GripperConfig, tilted: Mat, centre: Mat
) -> tuple[list[Rect], list[tuple[Rect, float]]]:
    """The finger and body zones of ``grasp`` in the tray (tilted frame, relative to ``centre``)."""
    k = 0 if abs(float((tilted @ grasp.rotation[:, 0])[0])) > 0.5 else 1
    fingers: list[Rect] = []
    bodies: list[tuple[Rect, float]] = []
    thick, wide = finger_size(gripper)
    half = np.array([grasp.opening / 2 + thick, wide / 2]) + _ZONE
    body = np.array(gripper.body[:2]) / 2 + _ZONE
    at = (tilted @ grasp.position)[:2] - centre
    fingers.append(_rect(at, half, k))
    bodies.append((_rect(at, body, k), grasp.tip + gripper.finger_length - 0.005))
    return fingers, bodies


def _rect(at: Mat, half: Mat, k: int) -> Rect:
    """A rectangle about ``at``: ``half`` along tray axis ``k``, then along the other."""
    hx, hy = (half[0], half[1]) if k == 0 else (half[1], half[0])
    return np.array([at[0] - hx, at[1] - hy, at[0] + hx, at[1] + hy])


def pose_spec(rotation: Mat, position: Mat) -> PoseSpec:
    """A :class:`PoseSpec` (roll-pitch-yaw in degrees, as ``config`` composes them), rounded."""
    r = np.asarray(rotation)
    pitch = math.asin(max(-1.0, min(1.0, -float(r[2, 0]))))
    if abs(float(r[2, 0])) < 1 - 1e-9:
        roll, yaw = math.atan2(r[2, 1], r[2, 2]), math.atan2(r[1, 0], r[0, 0])
    else:
        roll, yaw = 0.0, math.atan2(-float(r[0, 1]), float(r[1, 1]))
    angles = tuple(round(math.degrees(a), 4) + 0.0 for a in (roll, pitch, yaw))
    pos = tuple(round(float(v), 6) + 0.0 for v in position)
    return PoseSpec.model_validate({"position": pos, "rpy_deg": angles if any(angles) else None})
