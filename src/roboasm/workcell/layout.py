"""Where everything starts: a workcell configuration and an assembly become world poses.

Pure data (no MuJoCo): fixture poses, rack slots, tray slots per part id, the mate frame of
every part (its design pose with the base part clamped in the vise), and grasp frames resolved
to part ids. Conventions: the tray and vise poses are their bottom centres on the table; tray
slots are relative to the tray's top surface, the base part's pose relative to the vise's top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from random import Random
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.boxes import Box, corners, extent, moved
from roboasm.constants import APPROACH, APPROACH_CLEARANCE
from roboasm.design.folder import DesignFolder
from roboasm.design.model import Assembly, BoundingBox, load_assembly
from roboasm.design.sequence import PartIndex
from roboasm.errors import ConfigError, valid_names
from roboasm.types import Pose
from roboasm.workcell.config import WorkcellConfig, load_workcell_config

__all__ = ["Layout", "able_grippers", "load_layout", "matching_parts", "standoff"]

_BIN_FLOOR, _BIN_WALL, _BIN_GAP = 0.01, 0.01, 0.004


@dataclass(frozen=True)
class Layout:
    """The resolved starting state of a cell, in the world frame."""

    config: WorkcellConfig
    assembly: Assembly
    folder: Path
    tray_top: Pose | None
    vise_top: Pose
    tool_slots: dict[str, Pose]
    part_start: dict[str, Pose]
    part_mate: dict[str, Pose]
    grasps: dict[tuple[str, str], Pose]
    pushes: dict[str, float] = field(default_factory=dict)
    """Parts pushed home, each with how far short of its seat its grasp lets go (m)."""
    pushers: dict[str, str] = field(default_factory=dict)
    """Parts pushed home, each with the gripper of its pushed grasp (the one that pushes it)."""

    def frame(self, name: str) -> Pose:
        """A named frame (``slot:<part>``, ``mate:<part>``, ``approach:<part>``, ``rack:<tool>``,
        ``vise``, ``assembly``: the frame of the assembly information with the base part at its
        vise pose) in the world."""
        kind, _, ref = name.partition(":")
        tables = {"slot": self.part_start, "mate": self.part_mate, "rack": self.tool_slots}
        if name == "vise":
            return self.vise_top
        if name == "assembly":
            return _world(Pose.from_matrix(self.assembly_to_world()))
        if kind == "approach" and ref in self.part_mate:
            return self.approach(ref)
        if kind in tables and ref in tables[kind]:
            return tables[kind][ref]
        valid = ["vise", "assembly"] + [f"{k}:{r}" for k, t in tables.items() for r in t]
        valid += [f"approach:{r}" for r in self.part_mate]
        raise ConfigError(f"unknown frame {name!r}", "workcell", valid_names(valid))

    def approach(self, part: str) -> Pose:
        """The part's mate frame backed off against its insertion direction until it clears its host
        (at least ``APPROACH``; straight up for the base part)."""
        step = next((s for s in self.assembly.sequence if s.part == part), None)
        direction = np.asarray(step.direction if step and step.direction else (0.0, 0.0, -1.0), dtype=float)
        host = None if step is None or step.host is None else _box(self.assembly.part(step.host).bbox)
        back = standoff(_box(self.assembly.part(part).bbox), host, direction)
        out = self.part_mate[part].matrix()
        out[:3, 3] -= back * (self.assembly_to_world()[:3, :3] @ direction)
        return Pose.from_matrix(out)

    def assembly_to_world(self) -> NDArray[np.float64]:
        """The 4 x 4 transform of assembly-frame coordinates (the base part turned upright by
        ``design.toml``'s ``up``) into the world, with the base part at its vise pose."""
        base = self.assembly.part(self.assembly.base_part).pose.matrix()
        return np.asarray(self.part_mate[self.assembly.base_part].matrix() @ np.linalg.inv(base), dtype=float)


def _box(bbox: BoundingBox) -> Box:
    """A part's assembly-frame box as two arrays."""
    return np.asarray(bbox.min, dtype=float), np.asarray(bbox.max, dtype=float)


def _world(pose: Pose) -> Pose:
    return Pose(position=pose.position, quaternion=pose.quaternion, frame="world")


def matching_parts(assembly: Assembly, ref: str, where: str) -> list[str]:
    """Ids of the parts ``ref`` names: an id, ``name[k]``, a path, or a CAD name (all its instances)."""
    same_name = [p.id for p in assembly.parts if ref in (p.name, p.product)]
    if len(same_name) > 1:
        return same_name
    index = PartIndex(
        [p.id for p in assembly.parts], [p.name for p in assembly.parts], [p.path for p in assembly.parts]
    )
    return [index.ids[index.resolve(ref, where)]]


def able_grippers(config: WorkcellConfig, assembly: Assembly, part: str) -> list[str]:
    """The grippers that may hold ``part``: those whose classes name its class, and those the cell
    gives a grasp frame for it (``roboasm init`` writes one where a gripper's fingers fit the part,
    whatever its class: a class is a guess from a name)."""
    klass = assembly.part(part).part_class
    framed = {g.gripper for g in config.grasps if part in _quiet_matches(assembly, g.part)}
    return [g.name for g in config.grippers if klass in g.holds.classes or g.name in framed]


def _quiet_matches(assembly: Assembly, ref: str) -> list[str]:
    """:func:`matching_parts`, or none where ``ref`` names no part (the layout reports that)."""
    try:
        return matching_parts(assembly, ref, "workcell.toml")
    except ConfigError:
        return []


def load_layout(design: Path) -> Layout:
    """Read the design folder's ``assembly.json`` and ``workcell.toml`` and resolve the layout."""
    folder = DesignFolder(design)
    if not folder.assembly.is_file():
        raise ConfigError("no assembly.json", str(design), f"run: roboasm extract {design}")
    assembly = load_assembly(folder.assembly)
    config = load_workcell_config(folder.workcell)
    where = str(folder.workcell)
    vise = config.vise
    vise_top = _world(vise.pose.pose().compose(Pose(position=(0.0, 0.0, vise.size[2]))))
    tray_top = None
    if config.tray is not None:
        tray_top = _world(config.tray.pose.pose().compose(Pose(position=(0.0, 0.0, config.tray.size[2]))))
    pushes, pushers = _pushed(config, assembly, where)
    return Layout(
        config=config,
        assembly=assembly,
        folder=design,
        tray_top=tray_top,
        vise_top=vise_top,
        tool_slots=_tool_slots(config),
        part_start=_bin_rests(config, assembly, where)
        if config.mode == "assorted"
        else _tray_slots(config, assembly, tray_top, where),
        part_mate=_mates(assembly, vise_top.compose(vise.base_part_pose.pose())),
        grasps=_grasps(config, assembly, where),
        pushes=pushes,
        pushers=pushers,
    )


def _tool_slots(config: WorkcellConfig) -> dict[str, Pose]:
    rack = config.rack.pose.pose()
    return {tool: _world(rack.compose(slot.pose())) for tool, slot in config.rack.slots.items()}


def _tray_slots(config: WorkcellConfig, assembly: Assembly, top: Pose | None, where: str) -> dict[str, Pose]:
    if config.tray is None or top is None:
        return {}
    slots: dict[str, Pose] = {}
    for ref, spec in config.tray.slots.items():
        ids = matching_parts(assembly, ref, f"{where}: tray.slots")
        if len(ids) != 1:
            raise ConfigError(
                f"tray slot {ref!r} names {len(ids)} parts", where, "write name[k] or a part id"
            )
        slots[ids[0]] = _world(top.compose(spec.pose()))
    missing = [p.id for p in assembly.parts if p.id not in slots]
    if missing and config.mode == "kitted":
        raise ConfigError(
            f"parts without a tray slot: {', '.join(missing)}", where, "kitted mode needs one per part"
        )
    return slots


@dataclass
class _Bin:
    """Placing parts in the bin: its free half-extents, the footprints taken, the seeded draw."""

    half: NDArray[np.float64]
    rng: Random
    where: str
    placed: list[tuple[NDArray[np.float64], NDArray[np.float64]]]

    def free(self, footprint: tuple[NDArray[np.float64], NDArray[np.float64]]) -> bool:
        inside = np.all(footprint[0] >= -self.half - _BIN_GAP) and np.all(
            footprint[1] <= self.half + _BIN_GAP
        )
        clear = not any(np.all(footprint[0] <= q[1]) and np.all(q[0] <= footprint[1]) for q in self.placed)
        return bool(inside and clear)


def _bin_rests(config: WorkcellConfig, assembly: Assembly, where: str) -> dict[str, Pose]:
    """Seeded random rest poses in the bin: each part on its flattest side, footprints apart."""
    assert config.bin is not None
    floor = config.bin.pose.pose().compose(Pose(position=(0.0, 0.0, _BIN_FLOOR)))
    state = _Bin(np.array(config.bin.size[:2]) / 2 - _BIN_WALL, Random(config.bin.seed), where, [])
    return {p.id: _world(floor.compose(_drop(p, state))) for p in assembly.parts}


def _local_bounds(part: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    inv = part.pose.inverse().matrix()
    lo, hi = part.bbox.min, part.bbox.max
    return moved(lo, hi, inv)


def _flattest(lo: NDArray[np.float64], hi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation putting the part's shortest local axis vertical (its most stable rest)."""
    axis = int(np.argmin(hi - lo))
    turns = {0: ((0.0, 1.0, 0.0), -math.pi / 2), 1: ((1.0, 0.0, 0.0), math.pi / 2), 2: ((0.0, 0.0, 1.0), 0.0)}
    about, angle = turns[axis]
    return Pose.from_axis_angle((0.0, 0.0, 0.0), about, angle).matrix()


def _drop(part: Any, state: _Bin) -> Pose:
    """A random free place and yaw for ``part`` on the bin floor (400 tries)."""
    lo, hi = _local_bounds(part)
    rest = _flattest(lo, hi)
    points = corners(lo, hi)
    for _ in range(400):
        yaw = Pose.from_axis_angle((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), state.rng.uniform(-math.pi, math.pi))
        m = yaw.matrix() @ rest
        pts = (m[:3, :3] @ points.T).T
        box_lo, box_hi = pts.min(axis=0)[:2], pts.max(axis=0)[:2]
        x = state.rng.uniform(-state.half[0] - box_lo[0], state.half[0] - box_hi[0])
        y = state.rng.uniform(-state.half[1] - box_lo[1], state.half[1] - box_hi[1])
        footprint = (np.array([x, y]) + box_lo - _BIN_GAP, np.array([x, y]) + box_hi + _BIN_GAP)
        if state.free(footprint):
            state.placed.append(footprint)
            m[:3, 3] = (x, y, -float(pts[:, 2].min()))
            return Pose.from_matrix(m)
    raise ConfigError(
        f"the bin is too small: no free place for {part.id} ({part.name})", state.where, "enlarge [bin] size"
    )


def _mates(assembly: Assembly, base_world: Pose) -> dict[str, Pose]:
    """Design poses carried into the world with the base part at its vise pose."""
    base = assembly.part(assembly.base_part).pose
    origin = base_world.compose(base.inverse(frame="assembly"))
    return {p.id: _world(origin.compose(p.pose)) for p in assembly.parts}


def _grasps(config: WorkcellConfig, assembly: Assembly, where: str) -> dict[tuple[str, str], Pose]:
    out: dict[tuple[str, str], Pose] = {}
    for g in config.grasps:
        for pid in matching_parts(assembly, g.part, f"{where}: grasps"):
            out[(pid, g.gripper)] = g.pose.pose(frame=f"part:{pid}")
    return out


def _pushed(
    config: WorkcellConfig, assembly: Assembly, where: str
) -> tuple[dict[str, float], dict[str, str]]:
    """Parts pushed home: how far short of its seat each one's grasp lets go (the most any does),
    and the gripper of its first such grasp (the one that pushes it)."""
    pushes: dict[str, float] = {}
    pushers: dict[str, str] = {}
    for g in config.grasps:
        for pid in matching_parts(assembly, g.part, f"{where}: grasps") if g.push > 0 else []:
            pushes[pid] = max(pushes.get(pid, 0.0), g.push)
            pushers.setdefault(pid, g.gripper)
    return pushes, pushers


def standoff(part: Box, host: Box | None, direction: NDArray[np.float64]) -> float:
    """How far the approach frame stands off the mate along ``direction``: the part's leading face
    clear of the host's near face by ``APPROACH_CLEARANCE``, at least ``APPROACH``; boxes and
    direction in one frame."""
    if host is None:
        return APPROACH
    lead, start = extent(*part, direction)[1], extent(*host, direction)[0]
    return max(APPROACH, lead - start + APPROACH_CLEARANCE)
