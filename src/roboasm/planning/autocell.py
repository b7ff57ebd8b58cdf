"""Generate a design's ``workcell.toml``: kit-tray slots, vise set-up and grasp frames.

:func:`auto_workcell` takes the assembly information and a cell -- the user's, or the default cell
(:func:`load_default_cell`: two UR-10e, a rack of six generic tools, tray, vise) -- and fills in
what is design-specific; slots and grasps the cell already has are kept.

* Vise: the base part stands in its assembly orientation, its lowest point on the vise top, so the
  assembly frame is the world's turned about nothing; ``jaws`` close on a boxy base part, a
  ``chuck`` holds anything else from below; a pocket takes parts that hang below the base part, a
  riser lifts it where parts beside it would come lower than the jaws' top (wheels beside a block).
* Grasps: every (part, gripper) pair where the gripper holds the class, the mass and the width
  gets a grasp frame (:mod:`roboasm.planning.grasps`); parts nobody can hold are ``unholdable``.
* Kit: one slot per part, each in a stable rest, packed into the tray (:mod:`roboasm.planning.kitting`),
  which grows as far as both robots reach.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w
from numpy.typing import NDArray

from roboasm.constants import SLENDER
from roboasm.design.model import THREADED_CLASSES, Assembly
from roboasm.errors import ConfigError
from roboasm.planning.grasps import Grasp, Mate, Rest, Shape, plan_grasp, pose_spec, shapes, standoff
from roboasm.planning.holding import candidate_grippers, from_below
from roboasm.planning.kitting import kit_layout, rests
from roboasm.planning.pushing import pushed_grasps
from roboasm.types import Pose
from roboasm.workcell.config import GraspConfig, PoseSpec, ViseConfig, WorkcellConfig
from roboasm.workcell.layout import matching_parts

__all__ = ["AutoCell", "auto_workcell", "load_default_cell", "workcell_toml"]

Mat = NDArray[np.float64]
_JAW = (0.02, 0.05, 0.012)
"""A vise jaw: thickness along x, half its length along y, height above the vise top (m)."""
_JAW_ROOM = 0.04
"""The open jaws stand this much wider than the part they clamp (room for the fingers, m)."""
_MAX_JAW_OPENING = 0.25
_BOXY = 0.5
_FOOTPRINT_SLACK = 1e-3
"""A part is within the base part's footprint if its box is, give or take a millimetre (m)."""
_PALM = 0.005
"""How far (m) a tool's body reaches past the root of its fingers toward the tips (the scene's)."""
_RISER_CLEAR = 0.01
"""Parts beside the base part clear the jaws' top by this much, on a riser if need be (m)."""
_SIDEWAYS_HEIGHT = 0.15
"""Parts going in sideways over the vise do so at least this high above the table (m): lower, the
gripper round a wheel meets the vise; at 0.2 the arm folds (link3 meets link6) backing away from
the seat. 0.15 assembles the generated shaft designs of seeds 0-3."""
"""A base part filling this fraction of its box (and standing on its face) is clamped by jaws."""


@dataclass(frozen=True)
class AutoCell:
    """The generated cell, what to look at, and the parts no gripper can hold (id -> why)."""

    config: WorkcellConfig
    warnings: list[str] = field(default_factory=list)
    unholdable: dict[str, str] = field(default_factory=dict)
    upward: list[str] = field(default_factory=list)
    """Parts that go in from below their host: the cell cannot do that step."""
    pushed: list[str] = field(default_factory=list)
    """Parts held only to a stop short of their seat, then pushed home (no grasp holds them there)."""


def load_default_cell() -> WorkcellConfig:
    """The default cell shipped with roboasm (``default_cell.toml``)."""
    text = resources.files("roboasm.workcell").joinpath("default_cell.toml").read_text(encoding="utf-8")
    return WorkcellConfig.model_validate(tomllib.loads(text))


def auto_workcell(
    assembly: Assembly, base: WorkcellConfig | None = None, *, folder: Path | None = None
) -> AutoCell:
    """The cell ``base`` (default: :func:`load_default_cell`) completed for ``assembly``.

    ``folder`` is the design folder: with it the parts' meshes decide which faces are flat.
    """
    cell = base or load_default_cell()
    geo = shapes(assembly, folder)
    warnings: list[str] = []
    vise = _vise(assembly, geo, cell, warnings)
    slots = _kept_slots(assembly, cell)
    mates = _mates(assembly, geo, vise)
    kept = _kept_grasps(assembly, cell)
    chosen, unholdable = _assign(cell, geo, mates, slots=slots, kept=kept, warnings=warnings)
    update: dict[str, Any] = {"vise": vise, "grasps": list(cell.grasps) + _grasp_configs(chosen)}
    if cell.mode == "kitted" and cell.tray is not None:
        tray = kit_layout(cell, geo, chosen, {p: spec for p, (_, spec) in slots.items()}, warnings)
        names = {p: ref for p, (ref, _) in slots.items()}  # kept slots keep the cell's keys
        update["tray"] = tray.model_copy(
            update={"slots": {names.get(k, k): v for k, v in tray.slots.items()}}
        )
    config = WorkcellConfig.model_validate(cell.model_copy(update=update).model_dump())
    upward = [pid for pid, mate in mates.items() if mate.host is not None and from_below(mate.direction)]
    pushed = [pid for pid, (_, grasps) in chosen.items() if grasps and all(g.push > 0 for g in grasps)]
    return AutoCell(config, warnings, unholdable, upward, pushed)


def _assign(
    cell: WorkcellConfig,
    geo: dict[str, Shape],
    mates: dict[str, Mate],
    *,
    slots: dict[str, tuple[str, PoseSpec]],
    kept: set[tuple[str, str]],
    warnings: list[str],
) -> tuple[dict[str, tuple[Rest, list[Grasp]]], dict[str, str]]:
    """Each part's rest and grasps, in assembly order; the parts nobody can hold, with why."""
    chosen: dict[str, tuple[Rest, list[Grasp]]] = {}
    unholdable: dict[str, str] = {}
    for pid, mate in mates.items():
        if mate.host is not None and from_below(mate.direction):
            warnings.append(
                f"{_label(geo[pid])} goes in upward, from below {mate.host}: the robots reach the assembly "
                "from above and from the sides only (choose another base part in design.toml, or, where "
                "parts go in from both sides of a plate, pre-assemble one side)"
            )
        slot = slots[pid][1] if pid in slots else None
        rest, grasps, why = _hold(cell, geo[pid], mate, slot=slot, kept=kept)
        chosen[pid] = (rest, grasps)
        if why:
            unholdable[pid] = why
            warnings.append(f"{_label(geo[pid])} cannot be held: {why}")
    return chosen, unholdable


def _label(shape: Shape) -> str:
    """``part_03 (hanger)``: how warnings name a part."""
    return f"{shape.part.id} ({shape.part.description or shape.part.name})"


def _sequence(assembly: Assembly) -> list[str]:
    """Part ids in assembly order (as the agents are told them)."""
    order = [s.part for s in sorted(assembly.sequence, key=lambda s: s.index)]
    return order + [p.id for p in assembly.parts if p.id not in order]


# --- the vise -----------------------------------------------------------------------------------
def _vise(assembly: Assembly, geo: dict[str, Shape], cell: WorkcellConfig, warnings: list[str]) -> ViseConfig:
    """The base part's pose on the vise, the clamp, the jaw opening and any pocket."""
    vise = cell.vise
    base = geo[assembly.base_part]
    centre = (base.lo + base.hi) / 2
    offset = np.array([centre[0], centre[1], base.lo[2]])  # the vise top's centre, assembly frame
    others = [s for pid, s in geo.items() if pid != base.part.id]
    pocket = _pocket(base, others, offset, warnings)
    sideways = _sideways(assembly, others)
    swept = _swept(assembly, geo, sideways) + [_tool_behind(assembly, cell, s) for s in sideways]
    riser = _riser(base, swept, offset, vise.size) if pocket is None else None
    if riser is not None:
        offset[2] -= riser[2]
    pose = pose_spec(base.rotation, base.origin - offset)
    size = np.array(vise.size, dtype=float)
    if pocket is not None:
        size = np.maximum(size, [pocket[0] + 0.04, pocket[1] + 0.04, pocket[2] + 0.02])
    jaws = _jaw_width(base, others, offset) if riser is None else None
    if jaws is not None:
        clamp, opening = "jaws", jaws + _JAW_ROOM
    else:
        room = float(base.hi[0] - base.lo[0]) + 2 * _JAW_ROOM  # the base part's gripper lets go in between
        clamp, opening = "chuck", max(vise.jaw_opening, _clear_opening(geo.values(), offset), room)
    size[0] = max(size[0], opening + 2 * _JAW[0] + 0.02)
    for s in others:
        if s.lo[2] < offset[2] - size[2] - 1e-4:
            warnings.append(f"{_label(s)} reaches below the table when assembled")
    return vise.model_copy(
        update={
            "base_part_pose": pose,
            "clamp": clamp,
            "jaw_opening": round(opening, 4),
            "pocket": pocket,
            "riser": riser,
            "size": (round(size[0], 4), round(size[1], 4), round(size[2], 4)),
        }
    )


def _pocket(
    base: Shape, others: list[Shape], offset: Mat, warnings: list[str]
) -> tuple[float, float, float] | None:
    """A pocket under the parts that hang below the base part's lowest point within its footprint
    (a pin through a plate), if any do; parts hanging below beside it (wheels on an axle through a
    chassis) are lifted clear by a riser instead: a pocket in the vise top would not follow them
    along their insertion."""
    lo, hi = base.lo[:2] - _FOOTPRINT_SLACK, base.hi[:2] + _FOOTPRINT_SLACK
    hanging = [
        s
        for s in others
        if s.lo[2] < base.lo[2] - 5e-4 and bool(np.all(s.lo[:2] >= lo) and np.all(s.hi[:2] <= hi))
    ]
    if not hanging:
        return None
    reach = np.max(
        [np.maximum(np.abs(s.lo[:2] - offset[:2]), np.abs(s.hi[:2] - offset[:2])) for s in hanging], 0
    )
    depth = float(base.lo[2] - min(s.lo[2] for s in hanging)) + 0.005
    px, py = (round(2 * float(r) + 0.01, 4) for r in reach)
    if px >= base.hi[0] - base.lo[0] and py >= base.hi[1] - base.lo[1]:
        warnings.append(
            f"the vise pocket for {', '.join(s.part.id for s in hanging)} "
            f"({px * 1e3:.0f} x {py * 1e3:.0f} mm) is wider than the base part {_label(base)}: "
            "it would not rest on the vise"
        )
    return (px, py, round(depth, 4))


def _sideways(assembly: Assembly, shapes: list[Shape]) -> list[Shape]:
    """The parts that go in sideways (their insertion mostly horizontal): they sweep across the vise."""
    steps = {s.part: s.direction for s in assembly.sequence}
    return [s for s in shapes if (d := steps.get(s.part.id)) is not None and abs(d[2]) < 0.7]


def _swept(assembly: Assembly, geo: dict[str, Shape], shapes: list[Shape]) -> list[tuple[Mat, Mat]]:
    """The boxes the parts sweep through from their approach to their mate (assembly frame): a part
    that goes in sideways crosses the vise top beside the base part even where its mate is over it."""
    steps = {s.part: s for s in assembly.sequence}
    out = []
    for s in shapes:
        step = steps[s.part.id]
        direction = np.asarray(step.direction, dtype=float)
        host = geo[step.host] if step.host is not None else None
        back = standoff((s.lo, s.hi), None if host is None else (host.lo, host.hi), direction) * direction
        out.append((np.minimum(s.lo, s.lo - back), np.maximum(s.hi, s.hi - back)))
    return out


def _tool_behind(assembly: Assembly, cell: WorkcellConfig, shape: Shape) -> tuple[Mat, Mat]:
    """The box the body of the slimmest tool that may hold a part going in sideways fills behind it
    at its mate (assembly frame): the tool reaches in along the insertion, so a part low beside the
    base part can be clear of the jaws while the tool holding it is not (a driver on a set screw)."""
    step = next(s for s in assembly.sequence if s.part == shape.part.id)
    direction = np.asarray(step.direction, dtype=float)
    able, _ = candidate_grippers(cell, shape, shape.part.part_class in THREADED_CLASSES)
    tool = min(able or cell.grippers, key=lambda g: min(g.body[:2]))
    half = min(tool.body[:2]) / 2
    centre = (shape.lo + shape.hi) / 2
    trailing = centre - direction * float(np.abs(direction) @ (shape.hi - shape.lo)) / 2
    near = trailing - direction * (tool.finger_length - _PALM)
    far = near - direction * tool.body[2]
    lateral = half * (1.0 - np.abs(direction))
    return np.minimum(near, far) - lateral, np.maximum(near, far) + lateral


def _riser(
    base: Shape, boxes: list[tuple[Mat, Mat]], offset: Mat, vise: tuple[float, float, float]
) -> tuple[float, float, float] | None:
    """A block under the base part if parts going in sideways over the vise top (``boxes``: what
    they sweep), beside the base part, come lower than the jaws' top plus a margin (wheels on a shaft
    just above the base's foot; a bar slid in along a plate); high enough that they then go in at
    least ``_SIDEWAYS_HEIGHT`` above the table; its footprint the base's, less 2 mm a side."""
    lo, hi = base.lo[:2] - 1e-3, base.hi[:2] + 1e-3
    top_lo, top_hi = offset[:2] - np.array(vise[:2]) / 2, offset[:2] + np.array(vise[:2]) / 2
    beside = [
        (a, b)
        for a, b in boxes
        if (np.any(a[:2] < lo) or np.any(b[:2] > hi)) and np.all(a[:2] < top_hi) and np.all(b[:2] > top_lo)
    ]
    if not beside:
        return None
    low = min(float(a[2]) for a, _ in beside)
    centre = min(float(a[2] + b[2]) / 2 for a, b in beside)
    clear = offset[2] + _JAW[2] + _RISER_CLEAR - low
    if clear <= 0:
        return None
    need = max(clear, _SIDEWAYS_HEIGHT - vise[2] - (centre - offset[2]))
    if need <= 0:
        return None
    fx, fy = (float(v) - 0.004 for v in base.hi[:2] - base.lo[:2])
    return (round(fx, 4), round(fy, 4), round(float(math.ceil(need * 200) / 200), 4))  # 5 mm steps


def _jaw_width(base: Shape, others: list[Shape], offset: Mat) -> float | None:
    """The base part's width between the jaws if jaws can clamp it (boxy, stable, jaws unobstructed)."""
    size = base.hi - base.lo
    width = float(size[0])
    boxy = base.part.volume >= _BOXY * float(np.prod(size)) and size[2] >= _JAW[2]
    standing = rests(base, None)[0].kind == "assembly orientation"
    if not (boxy and standing and width + _JAW_ROOM <= _MAX_JAW_OPENING):
        return None
    for side in (-1, 1):
        x = sorted((offset[0] + side * width / 2, offset[0] + side * (width / 2 + _JAW[0])))
        jaw_lo = np.array([x[0], offset[1] - _JAW[1], offset[2]])
        jaw_hi = np.array([x[1], offset[1] + _JAW[1], offset[2] + _JAW[2]])
        if any(np.all(s.lo < jaw_hi - 5e-4) and np.all(jaw_lo < s.hi - 5e-4) for s in others):
            return None
    return width


def _clear_opening(all_shapes: Any, offset: Mat) -> float:
    """How wide open jaws must stand to clear every part near the vise top."""
    near = [
        s
        for s in all_shapes
        if s.lo[2] < offset[2] + _JAW[2] + 0.005
        and s.lo[1] < offset[1] + _JAW[1]
        and s.hi[1] > offset[1] - _JAW[1]
    ]
    half = max((max(abs(s.lo[0] - offset[0]), abs(s.hi[0] - offset[0])) for s in near), default=0.0)
    return round(2 * float(half) + 0.02, 4)


def _vise_boxes(vise: ViseConfig, offset: Mat, opening: float) -> list[tuple[str, Mat, Mat]]:
    """The vise block, its jaws at ``opening`` and the table, as boxes in the assembly frame."""
    vx, vy, vz = vise.size
    boxes = [
        ("the vise", (-vx / 2, -vy / 2, -vz), (vx / 2, vy / 2, 0.0)),
        ("the table", (-2.0, -2.0, -vz - 0.05), (2.0, 2.0, -vz)),
    ]
    for side in (-1, 1):
        x = sorted((side * opening / 2, side * (opening / 2 + _JAW[0])))
        boxes.append(("the vise's jaws", (x[0], -_JAW[1], 0.0), (x[1], _JAW[1], _JAW[2])))
    if vise.riser is not None:
        rx, ry, rz = vise.riser
        boxes.append(("the vise's riser", (-rx / 2, -ry / 2, 0.0), (rx / 2, ry / 2, rz)))
    return [
        (n, offset + np.asarray(lo, dtype=float), offset + np.asarray(hi, dtype=float)) for n, lo, hi in boxes
    ]


# --- who holds what ---------------------------------------------------------------------------------
def _mates(assembly: Assembly, geo: dict[str, Shape], vise: ViseConfig) -> dict[str, Mate]:
    """For each part in assembly order: its insertion and what is already there when it goes in."""
    base = geo[assembly.base_part]
    raised = vise.riser[2] if vise.riser is not None else 0.0
    offset = np.array([(base.lo[0] + base.hi[0]) / 2, (base.lo[1] + base.hi[1]) / 2, base.lo[2] - raised])
    closed = (
        min(vise.jaw_opening, float(base.hi[0] - base.lo[0])) if vise.clamp == "jaws" else vise.jaw_opening
    )
    steps = {s.part: s for s in assembly.sequence}
    done: list[tuple[str, Mat, Mat]] = []
    out: dict[str, Mate] = {}
    for pid in _sequence(assembly):
        shape, step = geo[pid], steps.get(pid)
        host = geo[step.host] if step is not None and step.host is not None else None
        direction = np.asarray(step.direction if step and step.direction else (0.0, 0.0, -1.0), dtype=float)
        size = shape.local[1] - shape.local[0]
        jaws = vise.jaw_opening if pid == assembly.base_part else closed
        out[pid] = Mate(
            host=step.host if step is not None else None,
            direction=direction,
            travel=standoff((shape.lo, shape.hi), None if host is None else (host.lo, host.hi), direction),
            obstacles=done + _vise_boxes(vise, offset, jaws),
            slender=host is not None and float(size.max()) >= SLENDER * float(size.min()),
        )
        done = [*done, *((pid, lo, hi) for lo, hi in shape.boxes())]
    return out


def _one_tier(grasps: list[Grasp], cell: WorkcellConfig, part_class: str) -> list[Grasp]:
    """The grasps by grippers that hold the part's class where there are any, else the first (of
    the gripper best suited by width): a gripper of another class is written only where none of its
    own class can hold it, and one is enough to say how."""
    own = [g for g in grasps if part_class in cell.gripper(g.gripper).holds.classes]
    return own or grasps[:1]


def _hold(
    cell: WorkcellConfig, shape: Shape, mate: Mate, *, slot: PoseSpec | None, kept: set[tuple[str, str]]
) -> tuple[Rest, list[Grasp], str]:
    """The rest and grasps for one part; a reason if no gripper can hold it."""
    threaded = shape.part.part_class in THREADED_CLASSES and mate.host is not None
    able, why = candidate_grippers(cell, shape, threaded)
    if cell.mode == "assorted":
        options = [_bin_rest(shape)]
    else:
        options = rests(shape, mate.direction) if slot is None else [_slot_rest(shape, slot)]
    if not able:
        return options[0], [], why
    best: tuple[Rest, list[Grasp]] | None = None
    reasons: list[str] = []
    for rest in options:
        found = [plan_grasp(shape, rest, g, mate) for g in able]
        reasons += [f for f in found if isinstance(f, str)]
        grasps = [f for f in found if isinstance(f, Grasp)]
        if grasps and grasps[0].gripper == able[0].name:
            return rest, _new(_one_tier(grasps, cell, shape.part.part_class), kept), ""
        best = best or ((rest, grasps) if grasps else None)
    if not threaded:  # a thread is driven to its seat, never pushed
        best = best or pushed_grasps(shape, options, able, mate)
    if best is not None:
        return best[0], _new(_one_tier(best[1], cell, shape.part.part_class), kept), ""
    held = any(p == shape.part.id for p, _ in kept)  # the cell's own grasps hold it
    return options[0], [], "" if held else reasons[0]


def _new(grasps: list[Grasp], kept: set[tuple[str, str]]) -> list[Grasp]:
    """The grasps the cell does not give already."""
    return [g for g in grasps if (g.part, g.gripper) not in kept]


def _bin_rest(shape: Shape) -> Rest:
    """How the part lies in the bin (assorted mode): its shortest own axis vertical, as ``layout``
    drops it."""
    axis = int(np.argmin(shape.local[1] - shape.local[0]))
    flat = {0: ((0.0, 1.0, 0.0), -np.pi / 2), 1: ((1.0, 0.0, 0.0), np.pi / 2), 2: ((0.0, 0.0, 1.0), 0.0)}
    about, angle = flat[axis]
    turn = Pose.from_axis_angle((0.0, 0.0, 0.0), about, angle).rotation_matrix()
    tilt = turn @ shape.rotation.T
    return Rest(tilt.T @ np.array([0.0, 0.0, -1.0]), tilt, "in the bin")


def _slot_rest(shape: Shape, slot: PoseSpec) -> Rest:
    """The rest of a part whose tray slot the cell already gives."""
    tilt = slot.pose().rotation_matrix() @ shape.rotation.T
    return Rest(tilt.T @ np.array([0.0, 0.0, -1.0]), tilt, "given")


def _kept_grasps(assembly: Assembly, cell: WorkcellConfig) -> set[tuple[str, str]]:
    """The (part id, gripper) pairs the cell gives a grasp for already."""
    return {(pid, g.gripper) for g in cell.grasps for pid in matching_parts(assembly, g.part, "grasps")}


def _kept_slots(assembly: Assembly, cell: WorkcellConfig) -> dict[str, tuple[str, PoseSpec]]:
    """The cell's own tray slots: part id -> (its key in the cell, pose)."""
    if cell.tray is None:
        return {}
    out: dict[str, tuple[str, PoseSpec]] = {}
    for ref, spec in cell.tray.slots.items():
        ids = matching_parts(assembly, ref, "tray.slots")
        if len(ids) != 1:
            raise ConfigError(
                f"tray slot {ref!r} names {len(ids)} parts", "tray.slots", "write name[k] or a part id"
            )
        out[ids[0]] = (ref, spec)
    return out


def _grasp_configs(chosen: dict[str, tuple[Rest, list[Grasp]]]) -> list[GraspConfig]:
    """The generated grasps as ``[[grasps]]`` entries."""
    return [
        GraspConfig(part=g.part, gripper=g.gripper, pose=pose_spec(g.rotation, g.position), push=g.push)
        for _, grasps in chosen.values()
        for g in grasps
    ]


# --- poses and TOML -----------------------------------------------------------------------------------
def workcell_toml(config: WorkcellConfig, header: str = "") -> str:
    """``config`` as an editable ``workcell.toml`` (poses inline, as written by hand), ``header`` on top."""
    data = config.model_dump(mode="json", exclude_none=True)
    data["robots"] = [
        r.model_dump(mode="json", exclude_none=True, exclude_defaults=True) for r in config.robots
    ]
    data["grasps"] = [
        g.model_dump(mode="json", exclude_none=True, exclude_defaults=True) for g in config.grasps
    ]
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    lines += [f"{_key(k)} = {_inline(v)}" for k, v in data.items() if not isinstance(v, (dict, list))]
    for key, value in data.items():
        if isinstance(value, dict):
            lines += _section(key, value)
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            for entry in value:
                lines += ["", f"[[{_key(key)}]]"] + [f"{_key(k)} = {_inline(v)}" for k, v in entry.items()]
    return "\n".join(lines).lstrip("\n") + "\n"


def _section(name: str, table: dict[str, Any]) -> list[str]:
    """``[name]`` with its values inline; a table of tables (slots) becomes ``[name.key]``."""
    nested = {
        k: v
        for k, v in table.items()
        if isinstance(v, dict) and v and all(isinstance(x, dict) for x in v.values())
    }
    out = ["", f"[{_key(name)}]"] + [f"{_key(k)} = {_inline(v)}" for k, v in table.items() if k not in nested]
    for key, value in nested.items():
        out += ["", f"[{_key(name)}.{_key(key)}]"] + [f"{_key(k)} = {_inline(v)}" for k, v in value.items()]
    return out


def _inline(value: Any) -> str:
    """A TOML value on one line (tables inline)."""
    if isinstance(value, dict):
        return (
            "{ " + ", ".join(f"{_key(k)} = {_inline(v)}" for k, v in value.items()) + " }" if value else "{}"
        )
    if isinstance(value, list):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return tomli_w.dumps({"v": value})[4:].rstrip("\n")


def _key(key: str) -> str:
    """A TOML key, quoted if it must be."""
    return tomli_w.dumps({key: 0})[: -len(" = 0\n")]
