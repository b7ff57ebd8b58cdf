"""Which targets the job needs, and the cell as it is at each.

Targets: each part's tray slot (the TCP at the slot composed with the grasp, once per tool that
has a grasp for the part), the point :data:`CLEARANCE` above it, its mate pose (for the base part
its place in the vise, target ``vise``) and its ``approach:<part>`` frame, the last three with the
part held; and each tool's rack slot, where the bare flange's mount frame docks as in
``pick_tool``.

The cell at a target's moment of the job: fixtures, tools in the rack, parts at rest in their
slots, the parts assembled before this one in place at the vise, the other robots at their home
poses; the robot that is tested carries the tool (and the part, fingers closed on it, or open
over its slot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roboasm.planning.reach.report import Kind
from roboasm.types import Pose
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import Attachment, CellState, ToolPlace

__all__ = ["CLEARANCE", "OPEN_MARGIN", "Mat", "Target", "Targets"]

CLEARANCE = 0.1
"""Height (m) above a slot that the TCP passes through with the part, as the planner's pick does."""
OPEN_MARGIN = 0.012
"""The fingers open this much (m) wider than the part before a pick, as the planner's pick does."""

Mat = NDArray[np.float64]
_PARKED = Pose(position=(0.0, 0.0, -10.0))
"""Where a tool without a rack slot is put when it is not on a robot: far out of the scene."""


@dataclass(frozen=True)
class Target:
    """One pose to reach: the TCP (for a rack slot: the mount frame) in the world, and its moment."""

    name: str
    kind: Kind
    part: str | None
    tool: str | None
    tcp: Mat
    held: bool
    extra: frozenset[frozenset[str]]
    grasp: Mat | None = None


class Targets:
    """The targets of the job on one simulated cell, and the cell's state at each."""

    def __init__(self, layout: Layout, sim: Simulation) -> None:
        self.layout = layout
        self.sim = sim
        self.start = self.sim.snapshot()
        self.homes = {r.name: r.home for r in layout.config.robots}
        self.built = self._built()

    # --- targets ----------------------------------------------------------------------------
    def collect(self) -> tuple[list[Target], list[str]]:
        """Every target of the job, and a note for each part without any grasp."""
        out: list[Target] = []
        notes: list[str] = []
        for part in self._part_order():
            tools = [t for (p, t) in self.layout.grasps if p == part]
            if not tools:
                name = self.layout.assembly.part(part).name
                notes.append(f"{part} ({name}) has no grasp for any tool in workcell.toml: not checked")
            for tool in tools:
                out += self._part_targets(part, tool)
        for tool, slot in self.layout.tool_slots.items():
            out.append(Target(f"rack:{tool}", "rack", None, tool, slot.matrix(), False, frozenset()))
        return out, notes

    def _part_order(self) -> list[str]:
        """Parts in assembly-sequence order, then any the sequence leaves out."""
        order = [s.part for s in self.layout.assembly.sequence]
        return order + [p.id for p in self.layout.assembly.parts if p.id not in order]

    def _part_targets(self, part: str, tool: str) -> list[Target]:
        """The slot, the point above it, the mate pose and the approach frame of ``part``."""
        grasp = self.layout.grasps[(part, tool)].matrix()
        slot = self.layout.part_start[part].matrix() @ grasp
        above = slot.copy()
        above[2, 3] += CLEARANCE
        mate = self.layout.part_mate[part].matrix() @ grasp
        approach = self.sim.frame(f"approach:{part}").matrix() @ grasp
        push = self.layout.pushes.get(part, 0.0)
        if push > 0:  # held, a part pushed home goes no farther than this short of its seat
            inward = mate[:3, 3] - approach[:3, 3]
            mate[:3, 3] -= push * inward / max(float(np.linalg.norm(inward)), 1e-9)
        base = part == self.layout.assembly.base_part
        mate_kind: Kind = "vise" if base else "mate"
        mate_name = "vise" if base else f"mate:{part}"
        none: frozenset[frozenset[str]] = frozenset()
        specs: list[tuple[str, Kind, Mat, bool, frozenset[frozenset[str]]]] = [
            (f"slot:{part}", "slot", slot, False, none),
            (f"above:{part}", "above", above, True, none),
            (mate_name, mate_kind, mate, True, self._mate_contacts(part)),
            (f"approach:{part}", "approach", approach, True, none),
        ]
        return [Target(n, k, part, tool, tcp, held, extra, grasp) for n, k, tcp, held, extra in specs]

    def _mate_contacts(self, part: str) -> frozenset[frozenset[str]]:
        """Contacts a part at its mate pose may make: its design neighbours, the vise for the base."""
        me = f"part/{part}"
        neighbours = self.sim.cell.design_contacts(part)
        pairs = {frozenset((me, f"part/{n}")) for n in neighbours}
        if part == self.layout.assembly.base_part:
            pairs.add(frozenset((me, "vise")))
        return frozenset(pairs)

    def fixture(self, kind: Kind) -> str:
        """The fixture that carries a target of ``kind`` (the one a suggestion moves)."""
        if kind in ("slot", "above"):
            return "tray" if self.layout.config.tray is not None else "bin"
        return "rack" if kind == "rack" else "vise"

    # --- states -----------------------------------------------------------------------------
    def _built(self) -> dict[str, CellState]:
        """Per part, the cell when it is picked: the parts before it in sequence at the vise."""
        out: dict[str, CellState] = {}
        state = self.start
        for step in self.layout.assembly.sequence:
            out[step.part] = state
            state = self._placed(state, step.part)
        return out

    def _placed(self, state: CellState, part: str) -> CellState:
        """``state`` with ``part`` at its mate pose (the base part clamped in the vise)."""
        mate = self.layout.part_mate[part]
        parts = dict(state.parts) | {part: Attachment(parent="world", pose=mate, reason="mated")}
        placed = state.model_copy(update={"parts": parts})
        if part != self.layout.assembly.base_part:
            return placed
        self.sim.cell.apply(placed)
        self.sim.handler.clamp()
        return self.sim.snapshot()

    def state(self, target: Target, robot: str) -> CellState:
        """The cell at the target's moment with ``robot`` carrying what the target needs."""
        base = self.built.get(target.part, self.start) if target.part else self.start
        mount = None if target.kind == "rack" else target.tool
        tools = dict(base.tools)
        for name, place in base.tools.items():
            if place.robot == robot or name == target.tool:
                tools[name] = ToolPlace(pose=self.layout.tool_slots.get(name, _PARKED))
        if mount is not None:
            tools[mount] = ToolPlace(robot=robot)
        update = {"tools": tools, "joints": dict(self.homes)}
        if mount is not None and target.part is not None:
            update |= self._hand(base, target, mount)
        return base.model_copy(update=update)

    def _hand(self, base: CellState, target: Target, tool: str) -> dict[str, object]:
        """Fingers (and the held part) for a part target: open over the slot, closed on the part."""
        assert target.part is not None
        part, spec = target.part, self.layout.config.gripper(tool)
        lo, hi = self.sim.handler.local_box[part]
        if not target.held:  # an inside grip comes down closed
            wide = min(spec.stroke, float(max(hi[0] - lo[0], hi[1] - lo[1])) + OPEN_MARGIN)
            return {"fingers": dict(base.fingers) | {tool: 0.0 if spec.grips == "inside" else wide}}
        assert target.grasp is not None
        rel = np.asarray(np.linalg.inv(target.grasp), dtype=np.float64)
        held = Attachment.held(tool, rel)
        width = min(spec.stroke, self.sim.handler.gap_at(tool, part, rel))
        return {"parts": dict(base.parts) | {part: held}, "fingers": dict(base.fingers) | {tool: width}}

    # --- the tool on the flange -------------------------------------------------------------
    def flange_to_tcp(self, robot: str, target: Target) -> Mat:
        """Flange -> the target's frame: the tool changer, then the tool's TCP (not for the rack)."""
        cfg = self.layout.config
        length = next(r.tool_changer_length for r in cfg.robots if r.name == robot)
        m = np.eye(4)
        m[2, 3] = length
        if target.kind == "rack" or target.tool is None:
            return m
        return m @ cfg.gripper(target.tool).tcp.pose().matrix()
