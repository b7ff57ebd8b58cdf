"""Handling parts honestly: grasp, release, clamp, insert, fasten. Nothing teleports.

* ``grasp`` succeeds only if the tool can hold the part (class, width, mass) and the part lies
  between the open fingers; the actual relative pose is kept (an off-centre grasp stays so).
* ``release`` lets the part fall straight down to whatever is below it (rays against the
  scene); within :data:`REST_GAP` it is placed, otherwise it is recorded as dropped.
* ``insert`` starts from the part's actual pose: beyond the lead-in tolerance (lateral offset
  or tilt against its host's joint axis) it fails; within it, the part moves along the axis.
* ``fasten`` needs a ratcheting tool and a started thread (a nut on its bolt's axis, near the tip).
* ``push`` (:mod:`~roboasm.workcell.pushing`) presses a let-go part home with closed fingertips.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import (
    FastenError,
    GraspError,
    HostError,
    InsertionError,
    NameNotFoundError,
    ToolError,
)
from roboasm.bores import Bore, bores_of
from roboasm.boxes import moved
from roboasm.constants import LEAD_IN_ANGLE_DEG, LEAD_IN_MM, REST_GAP, THREAD_START
from roboasm.design.model import THREADED_CLASSES
from roboasm.types import Pose
from roboasm.workcell.layout import able_grippers
from roboasm.workcell.state import Attachment

if TYPE_CHECKING:
    from roboasm.workcell.sim import Simulation

__all__ = ["Handler", "Mate"]

_SLACK = 1e-6
"""Rounding slack (m) in comparisons of distances along an axis."""
BIT_GAP = 5e-4
"""How far (m) a bit's tip may stand off a screw's end and still engage it: the touching tolerance."""
BIT_ENGAGE = 0.003
"""How deep (m) a bit's tip may stand in a screw's end: a hex socket's depth, about half the key
size of the smallest socket screws it drives (ISO 4762 M3: 2.5 mm key, 1.3 mm least engagement)."""

Mat = NDArray[np.float64]


@dataclass(frozen=True)
class Mate:
    """Where a part goes on its host: target pose (world), axis (world), remaining travel."""

    target: Mat
    axis: NDArray[np.float64]
    remaining: float
    lateral_mm: float
    angle_deg: float


class Handler:
    """The part-handling commands of one :class:`Simulation`."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        parts = sim.layout.assembly.parts
        self.local_box = {p.id: _local_box(p.pose, p.bbox.min, p.bbox.max) for p in parts}
        self.step = {s.part: s for s in sim.layout.assembly.sequence}
        self.bores = {p.id: bores_of(sim.layout.assembly, p.id) for p in parts}

    # --- grasp and release ------------------------------------------------------------------
    def holding(self, tool: str) -> str | None:
        """The part the fingers of ``tool`` are closed on and carry (not a mated one)."""
        return next((p for p, a in self.sim.cell.state.parts.items() if a.held_by(tool)), None)

    def open_or_close(self, robot: str, opening: float | None) -> None:
        """Set the fingers of an empty tool (``None``: fully open)."""
        tool = self.tool_of(robot)
        if self.holding(tool) is not None or tool in self.sim.cell.state.gripping:
            raise ToolError(f"{tool} holds a part; use release() to let go of it")
        state = self.sim.cell.state
        spec = self.sim.layout.config.gripper(tool)
        if spec.grips == "bit":
            raise ToolError(
                f"{tool} drives with a bit and has no fingers to open or close: bring the bit onto the "
                "screw at grasp_pose() and grasp() it"
            )
        stroke = spec.stroke
        width = stroke if opening is None else float(opening)
        if not 0.0 <= width <= stroke:
            raise ToolError(f"{tool} opens 0 to {stroke * 1e3:.0f} mm, not {width * 1e3:.1f} mm")
        self.sim.cell.apply(state.model_copy(update={"fingers": dict(state.fingers) | {tool: width}}))

    def grasp(self, robot: str, part: str) -> None:
        """Close the mounted tool on ``part`` if it can hold it and it lies between the fingers."""
        tool = self.tool_of(robot)
        self.known_part(part)
        if (held := self.holding(tool) or self.sim.cell.state.gripping.get(tool)) is not None:
            raise ToolError(f"{tool} already holds {held}; release it first")
        self._can_hold(tool, part)
        tcp = self.sim.cell.tcp(tool)
        rel = np.linalg.inv(tcp) @ self.sim.cell.part_pose(part)
        grips = self.sim.layout.config.gripper(tool).grips
        width = {
            "outside": self._width_between_fingers,
            "inside": self._bore_around_fingers,
            "bit": self._bit_on,
        }[grips](tool, part, rel)
        state = self.sim.cell.state
        parts = dict(state.parts)
        parts[part] = Attachment.held(tool, rel)
        fingers = dict(state.fingers) | {tool: width}
        self.sim.cell.apply(state.model_copy(update={"parts": parts, "fingers": fingers}))
        self.sim.note(grasped=part)

    def _can_hold(self, tool: str, part: str) -> None:
        layout = self.sim.layout
        spec, info = layout.config.gripper(tool), layout.assembly.part(part)
        if (part, tool) not in layout.grasps and info.part_class not in spec.holds.classes:
            able = able_grippers(layout.config, layout.assembly, part)
            raise GraspError(
                f"{tool} cannot hold {part} ({info.part_class}): it holds {', '.join(spec.holds.classes)} "
                f"and the cell gives it no grasp frame for {part}; "
                f"tools that can: {', '.join(able) or 'none'}"
            )
        if info.mass > spec.holds.max_mass:
            raise GraspError(
                f"{part} weighs {info.mass:.2f} kg, more than {tool}'s {spec.holds.max_mass:.2f} kg"
            )

    def _width_between_fingers(self, tool: str, part: str, rel: Mat) -> float:
        """Extent of the part across the fingers; GraspError unless it sits between them."""
        lo, hi = moved(*self.local_box[part], rel)
        spec = self.sim.layout.config.gripper(tool)
        opening = self.sim.cell.state.fingers[tool]
        width = float(hi[0] - lo[0])
        between = lo[0] >= -opening / 2 - 1e-4 and hi[0] <= opening / 2 + 1e-4
        # the fingers span TCP z from -finger_length (palm) to 0 (tips), |y| <= their half width
        reaches = (
            lo[1] <= spec.finger_size[1] / 2
            and hi[1] >= -spec.finger_size[1] / 2
            and lo[2] <= 0.0
            and hi[2] >= -spec.finger_length
        )
        if not (between and reaches):
            centre = (lo + hi) / 2 * 1e3
            raise GraspError(
                f"{part} is not between the open fingers of {tool}: its centre is at "
                f"({centre[0]:.1f}, {centre[1]:.1f}, {centre[2]:.1f}) mm in the TCP frame, "
                f"{width * 1e3:.1f} mm wide, fingers open {opening * 1e3:.1f} mm; "
                "move the TCP to grasp_pose() first"
            )
        if not spec.holds.takes(width):
            raise GraspError(
                f"{part} is {width * 1e3:.1f} mm across the fingers; {tool} grips "
                f"{spec.holds.min_width * 1e3:.0f} to {spec.holds.max_width * 1e3:.0f} mm"
            )
        return width

    def gap_at(self, tool: str, part: str, rel: Mat) -> float:
        """The finger gap of ``tool`` holding ``part`` at ``rel`` (the part in the TCP frame): the
        part's extent across the fingers, or for an inside grip the gap opened in the widest bore
        along the TCP axis (closed if there is none)."""
        spec = self.sim.layout.config.gripper(tool)
        if spec.grips == "outside":
            lo, hi = moved(*self.local_box[part], rel)
            return max(0.0, float(hi[0] - lo[0]))
        thick = spec.finger_size[0]
        bores = [
            b for b in self.bores[part] if _fingers_in(b, rel, math.hypot(thick, spec.finger_size[1] / 2))
        ]
        return max(0.0, bores[0].diameter - 2 * thick) if bores else 0.0

    def _bit_on(self, tool: str, part: str, rel: Mat) -> float:
        """A bit's grip (no finger gap): GraspError unless the bit's tip sits on the part's end, on
        the axis it is driven along, and the part's end is as wide as the tool drives."""
        spec = self.sim.layout.config.gripper(tool)
        lo, hi = moved(*self.local_box[part], rel)
        axis = self._drive_axis(part, rel)
        off_mm = float(np.hypot((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2)) * 1e3
        width = float(min(hi[0] - lo[0], hi[1] - lo[1]))
        on_end = -BIT_ENGAGE - _SLACK <= float(lo[2]) <= BIT_GAP
        if (
            axis is None
            or float(axis[2]) < math.cos(math.radians(LEAD_IN_ANGLE_DEG))
            or off_mm > LEAD_IN_MM
            or not on_end
        ):
            holds = f"-{BIT_ENGAGE * 1e3:.0f} to {BIT_GAP * 1e3:.1f} mm holds"
            raise GraspError(
                f"the bit of {tool} is not on the end of {part} along the axis it is driven in: its end is "
                f"{float(lo[2]) * 1e3:.1f} mm from the bit's tip along TCP z ({holds}), its centre "
                f"{off_mm:.1f} mm off the TCP axis; move the TCP to grasp_pose() first"
            )
        if not spec.holds.takes(width):
            drives = f"{spec.holds.min_width * 1e3:.0f} to {spec.holds.max_width * 1e3:.0f} mm"
            raise GraspError(f"{part} is {width * 1e3:.1f} mm across its end; {tool} drives {drives}")
        return 0.0

    def _drive_axis(self, part: str, rel: Mat) -> Mat | None:
        """The direction ``part`` goes in along (its insertion), in the TCP frame; None if it has none."""
        step = self.step.get(part)
        if step is None or step.direction is None:
            return None
        own = self.sim.layout.assembly.part(part).pose.rotation_matrix().T @ np.asarray(step.direction)
        return np.asarray(rel[:3, :3] @ own, dtype=float)

    def _bore_around_fingers(self, tool: str, part: str, rel: Mat) -> float:
        """The gap the fingers of an inside grip open to against a bore of the part they stand in;
        GraspError unless the closed fingers stand in one, along it, that the tool opens in."""
        spec = self.sim.layout.config.gripper(tool)
        gap, thick = self.sim.cell.state.fingers[tool], spec.finger_size[0]
        lo, hi = moved(*self.local_box[part], rel)
        tips_in = lo[2] < -_SLACK and hi[2] > _SLACK  # the tips past the part's near face, not beyond it
        corner = math.hypot(gap / 2 + thick, spec.finger_size[1] / 2)  # a finger's outer corner, off the axis
        bores = [b for b in self.bores[part] if tips_in and _fingers_in(b, rel, corner)]
        if not bores:
            raise GraspError(
                f"the fingers of {tool} (closed to {gap * 1e3:.1f} mm, {(gap + 2 * thick) * 1e3:.1f} mm "
                f"across their outsides) do not stand in a bore of {part} along the TCP z axis; its bores: "
                f"{_bores_said(self.bores[part])}; close() the fingers and move the TCP to grasp_pose() first"
            )
        diameter = bores[0].diameter
        if not spec.holds.takes(diameter):
            raise GraspError(
                f"the {diameter * 1e3:.1f} mm bore of {part} is outside what {tool} opens in "
                f"({spec.holds.min_width * 1e3:.0f} to {spec.holds.max_width * 1e3:.0f} mm)"
            )
        return max(0.0, diameter - 2 * thick)

    def release(self, robot: str) -> str | None:
        """Open the fingers; the part stays mated, rests on what is below it, or is dropped."""
        tool = self.tool_of(robot)
        part = self.holding(tool)
        state = self.sim.cell.state
        spec = self.sim.layout.config.gripper(tool)
        held = part is not None or tool in state.gripping
        opening = _let_go(spec.grips, spec.stroke, state.fingers[tool], spec.release_room if held else None)
        fingers = dict(state.fingers) | {tool: opening}
        if part is None:
            gripping = {t: p for t, p in state.gripping.items() if t != tool}
            self.sim.cell.apply(state.model_copy(update={"fingers": fingers, "gripping": gripping}))
            if tool not in state.gripping:
                return None
            self.sim.note(released=state.gripping[tool], rest="mated")
            return "mated"
        pose = self.sim.cell.part_pose(part)
        fall = self._fall(part, pose)
        pose[2, 3] -= fall
        reason: Literal["placed", "dropped"] = "placed" if fall <= REST_GAP else "dropped"
        parts = dict(state.parts) | {part: Attachment.resting(pose, reason)}
        dropped = state.dropped + ([part] if reason == "dropped" else [])
        self.sim.cell.apply(state.model_copy(update={"parts": parts, "fingers": fingers, "dropped": dropped}))
        self.sim.note(released=part, rest=reason, fell_mm=f"{fall * 1e3:.1f}")
        return reason

    def _fall(self, part: str, pose: Mat) -> float:
        """How far ``part`` falls straight down before it meets something (m)."""
        import mujoco

        cell = self.sim.cell
        corners = _lowest_face(*self.local_box[part], pose[:3, :3])
        world = (pose[:3, :3] @ corners.T).T + pose[:3, 3]
        bottom = float(world[:, 2].min())
        body = cell.model.body(f"part/{part}").id
        best = math.inf
        geomid = np.zeros(1, dtype=np.int32)
        for point in world:
            start = np.array([point[0], point[1], bottom + 1e-4])
            dist = mujoco.mj_ray(
                cell.model, cell.data, start, np.array([0.0, 0.0, -1.0]), None, 1, body, geomid
            )
            if dist >= 0:  # -1: no hit (0 is a hit exactly at the start, 0.1 mm up: measure zero)
                best = min(best, dist)
        return 0.0 if not math.isfinite(best) else max(0.0, best - 1e-4)

    # --- mating -----------------------------------------------------------------------------
    def mate(self, part: str, host: str) -> Mate:
        """Where ``part`` goes on ``host`` now, and how far off its actual pose is."""
        a = self.sim.layout.assembly
        host_design, part_design = a.part(host).pose.matrix(), a.part(part).pose.matrix()
        host_world = self.sim.cell.part_pose(host)
        target = host_world @ np.linalg.inv(host_design) @ part_design
        axis = self._axis(part, host, host_world @ np.linalg.inv(host_design))
        current = self.sim.cell.part_pose(part)
        offset = target[:3, 3] - current[:3, 3]
        along = float(offset @ axis)
        lateral = offset - along * axis
        part_axis_now = current[:3, :3] @ (np.linalg.inv(target[:3, :3]) @ axis)
        angle = math.degrees(math.acos(max(-1.0, min(1.0, float(part_axis_now @ axis)))))
        return Mate(target, axis, along, float(np.linalg.norm(lateral)) * 1e3, angle)

    def _axis(self, part: str, host: str, assembly_to_world: Mat) -> NDArray[np.float64]:
        step = self.step.get(part)
        if step is None or step.direction is None:
            raise InsertionError.because(
                part,
                host,
                "the assembly sequence gives it no insertion direction: it is placed, not inserted",
            )
        return np.asarray(assembly_to_world[:3, :3] @ np.asarray(step.direction), dtype=float)

    def insert(
        self,
        robot: str,
        host: str,
        distance: float | None,
        path: list[Sequence[float]],
        *,
        fasten: bool = False,
        stop_short: float = 0.0,
    ) -> None:
        """Move the held part along the joint axis into ``host`` (to ``stop_short`` before its seat
        at most); mate it when it arrives."""
        tool = self.tool_of(robot)
        part = self.holding(tool)
        self.known_part(host)
        if part is None:
            raise ToolError(f"{tool} holds nothing to insert")
        self.design_host(part, host)
        if fasten and not self.sim.layout.config.gripper(tool).ratcheting:
            raise FastenError(f"{tool} cannot run a nut down a thread; mount a ratcheting gripper")
        m = self.mate(part, host)
        tolerance = f"{LEAD_IN_MM:.1f} mm, {LEAD_IN_ANGLE_DEG:.1f} degrees"
        if m.lateral_mm > LEAD_IN_MM or m.angle_deg > LEAD_IN_ANGLE_DEG or m.remaining < -1e-4:
            raise InsertionError(part, host, m.lateral_mm, m.angle_deg, tolerance)
        if fasten:
            self._started(tool, part, host, m)
        # pushed, a threaded part goes no further than where its thread starts
        reach = m.remaining if fasten or not self.threaded(part) else max(0.0, m.remaining - THREAD_START)
        reach = max(0.0, reach - max(0.0, stop_short))
        travel = reach if distance is None else max(0.0, min(distance, reach))
        tcp = self.sim.cell.tcp(tool).copy()
        tcp[:3, 3] += travel * m.axis
        extra = {frozenset((f"part/{part}", f"part/{host}"))}
        extra |= {frozenset((f"part/{part}", f"part/{n}")) for n in self.sim.cell.design_contacts(part)}
        self.sim.move_linear_any_branch(robot, Pose.from_matrix(tcp), path, extra=extra)
        if travel >= m.remaining - _SLACK:
            self._seat(tool, part, host, m.target)
            self.sim.note(seated=part, host=host, by="fasten" if fasten else "insert")

    def threaded(self, part: str) -> bool:
        """True if ``part`` runs down a thread onto its host (a nut or screw with a host)."""
        step = self.step.get(part)
        info = self.sim.layout.assembly.part(part)
        return step is not None and step.host is not None and info.part_class in THREADED_CLASSES

    def design_host(self, part: str, host: str) -> None:
        """HostError unless ``host`` is the part's host in the assembly sequence."""
        step = self.step.get(part)
        want = step.host if step is not None else None
        if want != host:
            raise HostError(part, host, want)

    def _started(self, tool: str, part: str, host: str, m: Mate) -> None:
        del tool
        if m.remaining > THREAD_START + _SLACK:
            raise FastenError(
                f"no started thread: {part} is {m.remaining * 1e3:.1f} mm from its seat on {host}; "
                f"insert it onto the end of the thread first (within {THREAD_START * 1e3:.0f} mm)"
            )

    def _seat(self, tool: str, part: str, host: str, target: Mat) -> None:
        """The lead-in takes up the remaining small error: the part sits at its mate pose."""
        state = self.sim.cell.state
        rel = np.linalg.inv(self.sim.cell.part_pose(host)) @ target
        parts = dict(state.parts) | {part: Attachment.mated(host, rel)}
        gripping = dict(state.gripping) | {tool: part}
        self.sim.cell.apply(state.model_copy(update={"parts": parts, "gripping": gripping}))

    # --- the vise ---------------------------------------------------------------------------
    def clamp(self) -> str:
        """Clamp the part resting at the vise's clamp pose (the base part's configured pose)."""
        cell = self.sim.cell
        base = self.sim.layout.assembly.base_part
        want = self.sim.layout.part_mate[base].matrix()
        att = cell.state.parts[base]
        pose = cell.part_pose(base)
        off_mm = float(np.linalg.norm(pose[:3, 3] - want[:3, 3])) * 1e3
        angle = math.degrees(_angle(pose[:3, :3], want[:3, :3]))
        if att.kind != "world" or off_mm > 2.0 or angle > 2.0:
            where = (
                "held or mated" if att.kind != "world" else f"{off_mm:.1f} mm and {angle:.1f} degrees away"
            )
            raise GraspError(
                f"the base part {base} does not rest at the vise's clamp pose ({where}); place it there first"
            )
        rel = np.linalg.inv(self.sim.layout.vise_top.matrix()) @ want
        parts = dict(cell.state.parts) | {base: Attachment.clamped(rel)}
        lo, hi = moved(*self.local_box[base], rel)
        vise = self.sim.layout.config.vise
        opening = vise.jaw_opening if vise.clamp == "chuck" else min(vise.jaw_opening, float(hi[0] - lo[0]))
        cell.apply(
            cell.state.model_copy(update={"parts": parts, "vise_clamped": base, "vise_opening": opening})
        )
        return base

    def unclamp(self) -> None:
        """Open the vise; the part stays where it is, resting on the vise."""
        cell = self.sim.cell
        parts = dict(cell.state.parts)
        if (part := cell.state.vise_clamped) is not None:
            parts[part] = Attachment.resting(cell.part_pose(part))
        cell.apply(
            cell.state.model_copy(
                update={
                    "parts": parts,
                    "vise_clamped": None,
                    "vise_opening": self.sim.layout.config.vise.jaw_opening,
                }
            )
        )

    # --- helpers ----------------------------------------------------------------------------
    def tool_of(self, robot: str) -> str:
        """The tool mounted on ``robot``; ToolError if none is."""
        tool = self.sim.mounted(robot)
        if tool is None:
            raise ToolError(f"{robot} has no tool mounted; pick_tool() first")
        return tool

    def known_part(self, part: str) -> None:
        """NameNotFoundError (listing the parts) unless ``part`` is one of the cell's."""
        if part not in self.sim.cell.state.parts:
            raise NameNotFoundError("part", part, list(self.sim.cell.state.parts))


def _let_go(grips: str, stroke: float, gap: float, room: float | None) -> float:
    """The finger gap after a release: each finger backs off by ``room`` (outward, or inward for an
    inside grip); with no room (or nothing held) the fingers open fully, or close fully. A bit
    stays as it is: the tool lets go by backing off."""
    if grips == "bit":
        return 0.0
    if grips == "inside":
        return 0.0 if room is None else max(0.0, gap - 2 * room)
    return stroke if room is None else min(stroke, gap + 2 * room)


def _fingers_in(bore: Bore, rel: Mat, reach: float) -> bool:
    """Whether fingers reaching ``reach`` (m) from the TCP z axis stand inside ``bore`` along it, the
    part at ``rel`` in the TCP frame: the axes parallel within the lead-in angle and the TCP axis
    inside the bore by that reach."""
    axis = rel[:3, :3] @ bore.axis
    if abs(float(axis[2])) < math.cos(math.radians(LEAD_IN_ANGLE_DEG)):
        return False
    point = rel[:3, :3] @ bore.origin + rel[:3, 3]
    at_tcp = point - axis * (point[2] / axis[2])  # where the bore's axis crosses the TCP's xy plane
    return float(np.hypot(at_tcp[0], at_tcp[1])) + reach <= bore.diameter / 2 + _SLACK


def _bores_said(bores: tuple[Bore, ...]) -> str:
    """The bores of a part in words (diameters, mm)."""
    return ", ".join(f"{b.diameter * 1e3:.1f} mm" for b in bores) or "none"


def _angle(r0: Mat, r1: Mat) -> float:
    # the clamp to 1.0 only absorbs rounding (mutation-equivalent unless the trace rounds past 3)
    return math.acos(max(-1.0, min(1.0, (float(np.trace(r0.T @ r1)) - 1.0) / 2.0)))


def _local_box(
    pose: Pose, lo: Sequence[float], hi: Sequence[float]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A part's bounding box in its own frame (from its box in the assembly frame)."""
    return moved(lo, hi, pose.inverse().matrix())


def _lowest_face(lo: Mat, hi: Mat, rotation: Mat) -> Mat:
    """The four corners and the centre of the face of the box ``lo``..``hi`` (part frame) that faces
    down most when the part is turned by ``rotation`` (its own -z face only if it stands upright)."""
    k = int(np.argmax(np.abs(rotation[2])))
    level = lo[k] if rotation[2, k] > 0 else hi[k]
    i, j = (a for a in range(3) if a != k)
    points = []
    for u, v in [
        (lo[i], lo[j]),
        (hi[i], lo[j]),
        (lo[i], hi[j]),
        (hi[i], hi[j]),
        ((lo[i] + hi[i]) / 2, (lo[j] + hi[j]) / 2),
    ]:
        point = np.zeros(3)
        point[[i, j, k]] = (u, v, level)
        points.append(point)
    return np.array(points)
