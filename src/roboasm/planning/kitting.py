"""The kit: how each part rests in the tray, and where its slot is.

Geometry is taken in the assembly frame, which the generated vise keeps aligned with the world, so
a part "in its assembly orientation" is turned only about the vertical. A rest is the face of the
part (a direction of the assembly frame) that lies on the tray: the assembly orientation if its
lowest face is flat and large enough to stand on (the part is picked the way it is inserted),
else its largest flat face, else on its side for long parts. A part never lies upside down: the
TCP, pointing down into the part in the tray, would point up at its mate.

Slots are packed in rows, biggest parts first: parts whose tool comes from beyond the fixture
(a long way round for the robot) in the rows nearest the robots, the others from the far edge;
each row filled from the side of the robot that fetches the part's gripper (the middle if either may),
every footprint clear of the finger and gripper-body zones of its neighbours' grasps
(:class:`Item`). Parts lie as they rest (turned a quarter only if they do not fit so: the
wrist turns less). The tray grows, its far edge fixed, while both robots reach all of it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from roboasm.boxes import corners
from roboasm.constants import NEAR
from roboasm.planning.grasps import Grasp, Rect, Rest, Shape, pose_spec, tray_zones
from roboasm.workcell.config import CradleConfig, PoseSpec, TrayConfig, WorkcellConfig

__all__ = [
    "CRADLED",
    "CRADLE_DEPTH",
    "CRADLE_INSET",
    "CRADLE_RAIL",
    "GRID",
    "REACH",
    "Item",
    "cradle",
    "kit_layout",
    "pack",
    "rests",
]

Mat = NDArray[np.float64]
GRID = 0.005
"""Step of the slot raster (m)."""
RIM = 0.01
"""Footprints stay this far inside the tray's edge (m)."""
GAP = 0.006
"""Least gap between two footprints (m)."""
_CONTACT = 2e-4
"""Mesh points this close (m) above the lowest one touch the tray."""
_FIRM = (0.1, 12.0)
_COMPACT = (0.25, 5.0)
"""A part stands on a face covering this fraction of its footprint if tipping it over needs this
angle (degrees): firmly on a smaller face, or on a compact face (a shaft on its end)."""
LONG = 3.0
"""A part this many times longer than its next extent may lie on its side."""
CRADLED = "on its rim in a V-slot"
"""The rest of a round part that lies on its rim, where no face of it is one to stand on and be
picked from: the tray gives it a V-slot (:func:`cradle`)."""
CRADLE_DEPTH = 0.25
"""A V-slot's rails are this fraction of the part's radius high: they touch its rim 41 degrees
either side of its lowest line, so rolling out means lifting it a quarter of its radius."""
CRADLE_RAIL = 0.005
"""A V-slot's rail is at most this wide (m)."""
CRADLE_INSET = 0.001
"""The rails stop this short of the part's faces at either end (m): the fingers close on the faces."""


_DOWNS = ((0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0))


def _tilt(down: Mat) -> Mat:
    """The rotation (about a horizontal axis) that turns ``down`` to point down."""
    target = np.array([0.0, 0.0, -1.0])
    axis = np.cross(down, target)
    if np.linalg.norm(axis) < 1e-9:
        return np.eye(3)
    axis /= np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.asarray(np.eye(3) + k + k @ k)  # a quarter turn: sin = 1, 1 - cos = 1


def rests(shape: Shape, direction: Mat | None) -> list[Rest]:
    """The ways ``shape`` may lie in the tray, best first (see the module docstring)."""
    size = shape.hi - shape.lo
    order = np.sort(size)
    long_axis = int(np.argmax(size)) if order[2] >= LONG * order[1] else None
    found: list[tuple[tuple[float, ...], Rest]] = []
    for k, d in enumerate(_DOWNS):
        down = np.asarray(d, dtype=float)
        tilt = _tilt(down)
        area, stable = _support(shape, tilt, down)
        side = long_axis is not None and abs(down[long_axis]) < 0.5
        push = float(down @ direction) if direction is not None else 0.0
        if k == 0 and stable:
            found.append(((0,), Rest(down, tilt, "assembly orientation")))
        elif k == 0 and side:
            found.append(((1,), Rest(down, tilt, "on its side")))
        elif stable:
            found.append(((2, -round(area / _face_scale(size), 1), -push, k), Rest(down, tilt, "flat face")))
        elif side:
            found.append(((3, -push, k), Rest(down, tilt, "on its side")))
    found += [
        ((3.5, k), Rest(np.asarray(d, dtype=float), _tilt(np.asarray(d, dtype=float)), CRADLED))
        for k, d in enumerate(_DOWNS)
        if _rolls(shape, np.asarray(d, dtype=float))
    ]
    found.append(((4,), Rest(np.array([0.0, 0.0, -1.0]), np.eye(3), "unstable")))
    return [r for _, r in sorted(found, key=lambda f: f[0])]


def _rolls(shape: Shape, down: Mat) -> bool:
    """A round part lying on its rim when ``down`` faces down: a V-slot in the tray holds it."""
    return shape.round_axis is not None and abs(float(down @ shape.round_axis)) < 0.5


def cradle(shape: Shape, slot: PoseSpec) -> CradleConfig:
    """The V-slot under a part that lies on its rim in ``slot`` (a pose on the tray top): rails
    :data:`CRADLE_DEPTH` of its radius high, as far apart as lets its lowest line touch the tray,
    each at most :data:`CRADLE_RAIL` wide and no wider than keeps it under the part."""
    assert shape.round_axis is not None
    rotation = slot.pose().rotation_matrix()
    axis = rotation @ (shape.rotation.T @ shape.round_axis)  # in the tray frame
    size = shape.local[1] - shape.local[0]
    along = np.abs(shape.rotation.T @ shape.round_axis)
    radius = float(np.max(size[along < 0.5])) / 2
    length = float(size @ along)
    height = CRADLE_DEPTH * radius
    half_gap = math.sqrt(2 * radius * height - height**2)
    points = shape.to_part(shape.points) @ rotation.T + np.asarray(slot.position)
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    yaw = math.degrees(math.atan2(float(axis[1]), float(axis[0])))
    return CradleConfig(
        pose=PoseSpec(
            position=(round(float(centre[0]), 6), round(float(centre[1]), 6), 0.0),
            rpy_deg=(0.0, 0.0, round(yaw, 3)),
        ),
        size=(
            round(max(length - 2 * CRADLE_INSET, CRADLE_INSET), 5),
            round(2 * half_gap, 5),
            round(height, 5),
        ),
        rail_width=round(min(CRADLE_RAIL, radius - half_gap), 5),
    )


def _face_scale(size: Mat) -> float:
    """The largest face area of a box of ``size`` (to compare faces in coarse steps)."""
    s = np.sort(size)
    return float(s[1] * s[2]) or 1.0


def _support(shape: Shape, tilt: Mat, down: Mat) -> tuple[float, bool]:
    """The area of the face ``shape`` stands on when tilted so, and whether it stands stably."""
    pts = shape.points @ tilt.T
    z0 = float(pts[:, 2].min())
    contact = pts[pts[:, 2] < z0 + _CONTACT][:, :2]
    if shape.round_axis is not None and not shape.from_mesh and abs(float(down @ shape.round_axis)) < 0.5:
        return 0.0, False  # a cylinder on its curved side (no mesh to say otherwise)
    hull = _hull(contact)
    area = _area(hull)
    span = np.ptp(pts[:, :2], axis=0)
    com = tilt @ shape.com
    height = max(float(com[2]) - z0, 1e-6)
    edge = _inside_distance(hull, com[:2])
    tip = math.degrees(math.atan2(edge, height)) if edge > 0 else -1.0
    share = area / max(float(span[0] * span[1]), 1e-12)
    return area, any(share >= a and tip >= t for a, t in (_FIRM, _COMPACT))


def _hull(points: Mat) -> Mat:
    """Convex hull of 2-D points, counter-clockwise (monotone chain)."""
    pts = sorted({(round(float(x), 7), round(float(y), 7)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        """One chain of the hull (lower, or upper for the reversed points)."""
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    """The z of (a - o) x (b - o): positive if o, a, b turn counter-clockwise."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _area(hull: Mat) -> float:
    """Area of a polygon (shoelace)."""
    if len(hull) < 3:
        return 0.0
    x, y = hull[:, 0], hull[:, 1]
    return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))


def _inside_distance(hull: Mat, point: Mat) -> float:
    """Distance from ``point`` to the hull's boundary if inside (counter-clockwise hull), else -1."""
    if len(hull) < 3:
        return -1.0
    best = math.inf
    for a, b in zip(hull, np.roll(hull, -1, axis=0), strict=True):
        edge = b - a
        cross = float(edge[0] * (point[1] - a[1]) - edge[1] * (point[0] - a[0]))
        if cross < 0:
            return -1.0
        best = min(best, cross / max(float(np.linalg.norm(edge)), 1e-12))
    return best


@dataclass(frozen=True)
class Item:
    """A part to place: its footprint, height and the keep-out zones of its grasps (tray frame,
    relative to the footprint's centre, before the slot's yaw)."""

    part: str
    foot: Rect
    height: float
    fingers: list[Rect] = field(default_factory=list)
    bodies: list[tuple[Rect, float]] = field(default_factory=list)
    """Gripper bodies: their rectangle and how high above the tray their underside is."""
    side: float = 0.0
    """Where in a row it goes first: -1 the left end, 1 the right end (its robot's side), 0 the middle."""
    far: bool = False
    """Its tool comes in from beyond the fixture: it goes in the rows nearest the robots."""


@dataclass(frozen=True)
class _Placed:
    """An item at its place in the tray (rectangles absolute)."""

    foot: Rect
    height: float
    fingers: list[Rect]
    bodies: list[tuple[Rect, float]]


def _turned(rect: Rect, quarter: int) -> Rect:
    """``rect`` turned by ``quarter`` quarter turns about the vertical."""
    x0, y0, x1, y1 = rect
    return np.array([-y1, x0, -y0, x1]) if quarter else np.array(rect, dtype=float)


def _at(item: Item, centre: Mat, quarter: int) -> _Placed:
    """``item`` turned by ``quarter`` and placed at ``centre``."""
    shift = np.array([centre[0], centre[1], centre[0], centre[1]])
    return _Placed(
        _turned(item.foot, quarter) + shift,
        item.height,
        [_turned(r, quarter) + shift for r in item.fingers],
        [(_turned(r, quarter) + shift, h) for r, h in item.bodies],
    )


def pack(
    items: list[Item], size: tuple[float, float], fixed: list[tuple[Rect, float]], start: float = -1.0
) -> tuple[dict[str, tuple[Mat, int]], list[str]]:
    """Slot centres and quarter turns for ``items`` in a tray of ``size``; and those that do not fit.

    ``fixed`` are footprints already taken (rectangle, height). Items go biggest first, each at the
    first free place in rows from the edge ``start`` (-1: low y, 1: high y) if its tool comes from
    beyond the fixture, else from the other edge; each row from the item's side.
    """
    placed = [_Placed(r, h, [], []) for r, h in fixed]
    out: dict[str, tuple[Mat, int]] = {}
    missing: list[str] = []
    for item in sorted(items, key=lambda i: -_span(i.foot)[0] * _span(i.foot)[1]):
        best = None
        for quarter in (0, 1):  # turned only if it does not fit as it lies (the wrist turns less)
            spot = _first_free(item, quarter, placed, size, start)
            if spot is not None:
                best = (spot, quarter)
                break
        if best is None:
            missing.append(item.part)
            continue
        out[item.part] = best
        placed.append(_at(item, best[0], best[1]))
    return out, missing


def _span(rect: Rect) -> tuple[float, float]:
    """Width and depth of ``rect``."""
    return float(rect[2] - rect[0]), float(rect[3] - rect[1])


def _first_free(
    item: Item, quarter: int, placed: list[_Placed], size: tuple[float, float], start: float
) -> Mat | None:
    """The first raster centre where ``item`` (turned) keeps clear of everything placed."""
    foot = _turned(item.foot, quarter)
    xs = np.arange(-size[0] / 2 + RIM - foot[0], size[0] / 2 - RIM - foot[2] + 1e-9, GRID)
    ys = np.arange(size[1] / 2 - RIM - foot[3], -size[1] / 2 + RIM - foot[1] - 1e-9, -GRID)
    if not len(xs) or not len(ys):
        return None
    gy, gx = np.meshgrid(ys, xs, indexing="ij")
    grid = np.stack([gx.ravel(), gy.ravel()], axis=1)
    me = _at(item, np.zeros(2), quarter)
    banned = [b for other in placed for b in _banned(me, other)]
    if banned:
        boxes = np.array(banned)
        inside = (
            (grid[:, None, 0] > boxes[None, :, 0])
            & (grid[:, None, 0] < boxes[None, :, 2])
            & (grid[:, None, 1] > boxes[None, :, 1])
            & (grid[:, None, 1] < boxes[None, :, 3])
        )
        grid = grid[~inside.any(axis=1)]
    if not len(grid):
        return None
    x, y = grid[:, 0], -start * np.round(grid[:, 1], 6) * (1 if item.far else -1)
    along = item.side * -x if item.side else np.abs(x)  # from the item's side, else the middle
    return np.asarray(grid[np.lexsort((along, y))[0]])


def _banned(me: _Placed, other: _Placed) -> list[Rect]:
    """Centres (as open boxes) where ``me`` would clash with ``other``."""
    grow = np.array([-GAP, -GAP, GAP, GAP]) / 2
    pairs = [(me.foot + grow, other.foot + grow)]
    pairs += [(f, other.foot) for f in me.fingers] + [(me.foot, f) for f in other.fingers]
    pairs += [(b, other.foot) for b, h in me.bodies if other.height > h - GAP]
    pairs += [(me.foot, b) for b, h in other.bodies if me.height > h - GAP]
    return [np.array([b[0] - a[2], b[1] - a[3], b[2] - a[0], b[3] - a[1]]) for a, b in pairs]


# --- the tray ---------------------------------------------------------------------------------------
REACH = 1.0
"""The tray grows only while every corner is within this distance of every robot's base (m)."""
_STEP = 0.05
_BASE_CLEAR = 0.15
"""The tray stays this far from a robot's base axis and from the vise (m)."""
_ROBOT_LINE = 0.08
"""...and this far short of the line the robots stand on (m)."""


def _footprint(shape: Shape, tilt: Mat) -> tuple[Mat, Mat]:
    """The tilted part's box in the tray (assembly-frame origin): low and high corners."""
    pts = corners(shape.lo, shape.hi) @ tilt.T
    return pts.min(axis=0), pts.max(axis=0)


def _item(shape: Shape, rest: Rest, grasps: list[Grasp], cell: WorkcellConfig) -> Item:
    """The part lying as ``rest``, with the zones its grasps need, to be packed."""
    lo, hi = _footprint(shape, rest.tilt)
    centre = (lo[:2] + hi[:2]) / 2 - (rest.tilt @ shape.origin)[:2]  # relative to the part frame
    half = (hi[:2] - lo[:2]) / 2
    fingers: list[Rect] = []
    bodies: list[tuple[Rect, float]] = []
    for g in grasps:
        f, b = tray_zones(g, cell.gripper(g.gripper), rest.tilt @ shape.rotation, centre)
        fingers += f
        bodies += b
    foot = np.array([-half[0], -half[1], half[0], half[1]])
    far = bool(grasps) and _from_beyond(cell, shape.rotation @ grasps[0].rotation[:, 2])
    return Item(shape.part.id, foot, float(hi[2] - lo[2]), fingers, bodies, _side(cell, grasps), far)


def _from_beyond(cell: WorkcellConfig, tcp_z: Mat) -> bool:
    """True if a TCP pointing ``tcp_z`` (assembly frame) at its mate points toward the robots: the
    tool then comes from beyond the fixture, a long way round from the tray."""
    towards = np.mean([r.base.position for r in cell.robots], axis=0) - np.asarray(cell.vise.pose.position)
    towards[2] = 0.0
    world = cell.vise.pose.pose().rotation_matrix() @ tcp_z
    return float(world @ towards) > 0.5 * float(np.linalg.norm(towards))


def _side(cell: WorkcellConfig, grasps: list[Grasp]) -> float:
    """The side of the tray (-1, 0, 1) of the robot that will fetch the first grasp's gripper.

    As the built-in planner chooses: the robot nearest the gripper's rack slot, unless another
    is within ``NEAR`` of it too (then either may come, and the part goes in the middle).
    """
    if not grasps or grasps[0].gripper not in cell.rack.slots or cell.tray is None:
        return 0.0
    slot = cell.rack.pose.pose().compose(cell.rack.slots[grasps[0].gripper].pose()).position
    reach = sorted((math.dist(r.base.position[:2], slot[:2]), r.base.position[0]) for r in cell.robots)
    if len(reach) > 1 and reach[1][0] - reach[0][0] <= NEAR:
        return 0.0
    return float(np.sign(reach[0][1] - cell.tray.pose.position[0]))


def kit_layout(
    cell: WorkcellConfig,
    geo: dict[str, Shape],
    chosen: dict[str, tuple[Rest, list[Grasp]]],
    kept: dict[str, PoseSpec],
    warnings: list[str],
) -> TrayConfig:
    """The tray with a slot for every part: grown as far as needed and reachable, parts packed."""
    tray = cell.tray
    assert tray is not None
    items = [_item(geo[p], rest, grasps, cell) for p, (rest, grasps) in chosen.items() if p not in kept]
    for pid, (rest, _) in chosen.items():
        if rest.kind == "unstable" and pid not in kept:
            warnings.append(
                f"{pid} ({geo[pid].part.name}) has no face to stand on: it lies unstably in the tray"
            )
    start = _near_edge(cell)
    for size in _sizes(cell, start):
        shift = _moved(tray, size, start)
        placed, missing = pack(items, size, _kept_feet(geo, kept, shift), start)
        if not missing:
            break
    if missing:
        _report(items, missing, size, geo, warnings)
    return _tray(tray, size, geo, chosen, kept=kept, placed=placed, shift=shift)


def _robots_in_tray(cell: WorkcellConfig) -> float:
    """Where the robots stand (their mean base) along the tray's y axis, from its centre (m)."""
    assert cell.tray is not None
    inv = cell.tray.pose.pose().inverse().matrix()
    mean = np.mean([r.base.position for r in cell.robots], axis=0)
    return float((inv[:3, :3] @ mean + inv[:3, 3])[1])


def _near_edge(cell: WorkcellConfig) -> float:
    """The tray edge (-1: low y, 1: high y, tray frame) nearer the robots: rows start there."""
    return 1.0 if _robots_in_tray(cell) > 0 else -1.0


def _sizes(cell: WorkcellConfig, start: float) -> list[tuple[float, float]]:
    """Tray sizes to try, smallest first: the cell's own, then grown ones both robots reach."""
    tray = cell.tray
    assert tray is not None
    sx, sy = tray.size[0], tray.size[1]
    grown = [(sx + i * _STEP, sy + j * _STEP) for i in range(12) for j in range(12) if i or j]
    ok = [s for s in grown if _reachable(cell, s, start)]
    return [(sx, sy), *sorted(ok, key=lambda s: (s[0] * s[1], s[1]))]


def _moved(tray: TrayConfig, size: tuple[float, float], start: float) -> Mat:
    """Where the tray's centre goes when it grows to ``size``: toward the robots (``start``), its
    far edge staying where it was (tray frame)."""
    return np.array([0.0, start * (size[1] - tray.size[1]) / 2, 0.0])


def _reachable(cell: WorkcellConfig, size: tuple[float, float], start: float) -> bool:
    """True if a tray of ``size`` stays on the table, on its side of the robots, clear of their
    bases and the vise, and within :data:`REACH` of every robot."""
    tray = cell.tray
    assert tray is not None
    pose = tray.pose.pose().matrix()
    shift = _moved(tray, size, start)
    if start * (shift[1] + start * size[1] / 2 - _robots_in_tray(cell)) > -_ROBOT_LINE:
        return False
    centre = pose[:3, :3] @ shift + pose[:3, 3]
    corners = [
        centre[:2] + pose[:2, :2] @ np.array([x, y])
        for x in (-size[0] / 2, size[0] / 2)
        for y in (-size[1] / 2, size[1] / 2)
    ]
    lo, hi = np.min(corners, axis=0), np.max(corners, axis=0)
    table = np.array(cell.table.size[:2]) / 2 - 0.02
    if np.any(lo < -table) or np.any(hi > table):
        return False
    for robot in cell.robots:
        base = np.asarray(robot.base.position[:2])
        if max(float(np.linalg.norm(c - base)) for c in corners) > REACH:
            return False
        if float(np.linalg.norm(np.clip(base, lo, hi) - base)) < _BASE_CLEAR:
            return False
    vise = np.asarray(cell.vise.pose.position[:2])
    half = np.array(cell.vise.size[:2]) / 2 + _BASE_CLEAR
    return bool(np.any(hi <= vise - half) or np.any(lo >= vise + half))


def _kept_feet(geo: dict[str, Shape], kept: dict[str, PoseSpec], shift: Mat) -> list[tuple[Rect, float]]:
    """Footprints of the slots the cell already gives (in the frame of the tray moved by ``shift``)."""
    out = []
    for pid, spec in kept.items():
        s = geo[pid]
        m = spec.pose().matrix()
        pts = s.to_part(corners(s.lo, s.hi)) @ m[:3, :3].T + m[:3, 3] - shift
        out.append((np.array([*pts.min(axis=0)[:2], *pts.max(axis=0)[:2]]), float(np.ptp(pts[:, 2]))))
    return out


def _report(
    items: list[Item],
    missing: list[str],
    size: tuple[float, float],
    geo: dict[str, Shape],
    warnings: list[str],
) -> None:
    """Warn about the parts that found no room: which, how much room is missing, which never fit."""
    inner = np.array(size) - 2 * RIM
    room = 0.0
    for item in items:
        if item.part not in missing:
            continue
        span = np.array(_span(item.foot))
        label = f"{item.part} ({geo[item.part].part.name})"
        if not (np.all(span <= inner) or np.all(span[::-1] <= inner)):
            warnings.append(
                f"error: {label} is {span[0] * 1e3:.0f} x {span[1] * 1e3:.0f} mm, larger than the biggest "
                f"tray both robots reach ({size[0] * 1e3:.0f} x {size[1] * 1e3:.0f} mm); "
                "its slot is left at the tray's centre"
            )
        zones = np.array([item.foot, *item.fingers])
        room += float(np.prod(zones[:, 2:].max(axis=0) - zones[:, :2].min(axis=0)))
    warnings.append(
        f"the kit does not fit the tray ({size[0] * 1e3:.0f} x {size[1] * 1e3:.0f} mm, as big as both robots "
        f"reach): no room for {', '.join(missing)}, about {room:.3f} m² more is needed; "
        "their slots are left at the tray's centre"
    )


def _tray(
    tray: TrayConfig,
    size: tuple[float, float],
    geo: dict[str, Shape],
    chosen: dict[str, tuple[Rest, list[Grasp]]],
    *,
    kept: dict[str, PoseSpec],
    placed: dict[str, tuple[Mat, int]],
    shift: Mat,
) -> TrayConfig:
    """The tray of ``size``, its centre moved by ``shift``, with every slot."""
    pose = tray.pose.pose().matrix()
    slots: dict[str, PoseSpec] = {}
    cradles = {p: _shifted(c, shift) for p, c in tray.cradles.items() if p in kept}
    for pid, (rest, _) in chosen.items():
        if pid in kept:
            p = kept[pid]
            slots[pid] = p.model_copy(
                update={"position": tuple(round(float(v), 6) for v in np.subtract(p.position, shift))}
            )
            continue
        centre, quarter = placed.get(pid, (np.zeros(2), 0))
        slots[pid] = _slot(geo[pid], rest, centre, quarter)
        if rest.kind == CRADLED:
            cradles[pid] = cradle(geo[pid], slots[pid])
    moved = pose[:3, :3] @ shift + pose[:3, 3]
    spec = tray.pose.model_copy(update={"position": tuple(round(float(v), 6) for v in moved)})
    return tray.model_copy(
        update={
            "size": (round(size[0], 4), round(size[1], 4), tray.size[2]),
            "pose": spec,
            "slots": slots,
            "cradles": cradles,
        }
    )


def _shifted(cradle: CradleConfig, shift: Mat) -> CradleConfig:
    """A kept V-slot where its kept slot goes when the tray's centre moves by ``shift``."""
    pose = cradle.pose
    moved = tuple(round(float(v), 6) for v in np.subtract(pose.position, shift))
    return cradle.model_copy(update={"pose": pose.model_copy(update={"position": moved})})


def _slot(shape: Shape, rest: Rest, centre: Mat, quarter: int) -> PoseSpec:
    """The slot pose: the part turned to ``rest`` and ``quarter``, its box centred on ``centre``."""
    yaw = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]) if quarter else np.eye(3)
    lo, hi = _footprint(shape, rest.tilt)
    offset = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
    position = yaw @ (rest.tilt @ shape.origin - offset) + np.array([centre[0], centre[1], 0.0])
    return pose_spec(yaw @ rest.tilt @ shape.rotation, position)
