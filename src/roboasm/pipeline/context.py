"""The facts the agents are told, built from the design and the workcell as the layout resolves them.

This is the one place that reads both the design and the cell on the agents' behalf; the agents
themselves never import the workcell. The named frames' numbers are worked out here from the
:class:`~roboasm.workcell.layout.Layout` (and the arm's forward kinematics for ``home:<robot>``),
exactly as the simulation's ``frame(name)`` gives them at the start of a run, without building one.
"""

from __future__ import annotations

import numpy as np

from roboasm.boxes import moved
from roboasm.design.model import THREADED_CLASSES, Assembly, Part
from roboasm.facts import CellFacts, FrameFact, PartFact, RobotFact, ToolFact
from roboasm.types import Pose, Vec3
from roboasm.workcell import kinematics
from roboasm.workcell.config import GripperConfig, RobotConfig, WorkcellConfig
from roboasm.workcell.layout import Layout

__all__ = ["build_facts"]

SAME_SIDE = 0.05
"""Rack slots whose distances from two robots' bases differ by less than this (m) are on neither's side."""


def build_facts(layout: Layout) -> CellFacts:
    """The agents' view of the design and cell of ``layout`` (parts in sequence order)."""
    assembly, config = layout.assembly, layout.config
    steps = {s.part: s for s in assembly.sequence}
    order = [s.part for s in sorted(assembly.sequence, key=lambda s: s.index)]
    order += [p.id for p in assembly.parts if p.id not in steps]
    return CellFacts(
        design=assembly.name,
        base_part=assembly.base_part,
        mode=config.mode,
        parts=tuple(
            _part(
                assembly.part(p),
                steps.get(p),
                _grasp_tools(layout, p),
                _bores(assembly, p),
                layout.pushes.get(p),
            )
            for p in order
        ),
        tools=tuple(_tool(g, layout) for g in config.grippers),
        robots=tuple(_robot(r, config) for r in config.robots),
        cameras=tuple(r.camera.name for r in config.robots if r.camera),
        frames=_frames(layout),
    )


def _robot(r: RobotConfig, config: WorkcellConfig) -> RobotFact:
    base = r.base.pose()
    camera = r.camera
    return RobotFact(
        name=r.name,
        mounted=config.mounted.get(r.name),
        camera=camera.name if camera else None,
        base_position=_rounded(base.position),
        base_quaternion=_quaternion(base.quaternion),
        reach=round(kinematics.UR10E.wrist_reach, 3),
        shoulder_height=round(kinematics.UR10E.d1, 3),
        camera_noise_position=camera.noise_position if camera else None,
        camera_noise_angle_deg=camera.noise_angle_deg if camera else None,
        camera_fov_deg=camera.fov_deg if camera else None,
    )


def _frames(layout: Layout) -> tuple[FrameFact, ...]:
    """``slot:<part>`` (kitted mode only: bin poses are for the cameras to find), ``vise``,
    ``mate:<part>`` and ``approach:<part>`` (in sequence order), ``rack:<tool>`` and ``home:<robot>``,
    in the world frame at the start of a run."""
    config = layout.config
    named: list[tuple[str, Pose]] = []
    if config.mode == "kitted":
        named += [(f"slot:{p}", layout.part_start[p]) for p in _in_order(layout) if p in layout.part_start]
    named.append(("vise", layout.vise_top))
    order = [s.part for s in sorted(layout.assembly.sequence, key=lambda s: s.index)]
    named += [(f"mate:{p}", layout.part_mate[p]) for p in order if p in layout.part_mate]
    named += [(f"approach:{p}", layout.approach(p)) for p in order if p in layout.part_mate]
    named += [
        (f"rack:{g.name}", layout.tool_slots[g.name]) for g in config.grippers if g.name in layout.tool_slots
    ]
    named += [(f"home:{r.name}", _home_tcp(r, config)) for r in config.robots]
    return tuple(
        FrameFact(name=name, position=_rounded(pose.position), quaternion=_quaternion(pose.quaternion))
        for name, pose in named
    )


def _in_order(layout: Layout) -> list[str]:
    order = [s.part for s in sorted(layout.assembly.sequence, key=lambda s: s.index)]
    return order + [p.id for p in layout.assembly.parts if p.id not in order]


def _home_tcp(robot: RobotConfig, config: WorkcellConfig) -> Pose:
    """The TCP at the home joints with the tool mounted at the start (the bare flange without one)."""
    flange = robot.base.pose().matrix() @ kinematics.forward(np.asarray(robot.home, dtype=float))
    tool = config.mounted.get(robot.name)
    if tool is not None:
        changer = np.eye(4)
        changer[2, 3] = robot.tool_changer_length
        flange = flange @ changer @ config.gripper(tool).tcp.pose().matrix()
    return Pose.from_matrix(flange)


def _grasp_tools(layout: Layout, part: str) -> tuple[str, ...]:
    return tuple(g.name for g in layout.config.grippers if (part, g.name) in layout.grasps)


def _bores(assembly: Assembly, part: str) -> tuple[float, ...]:
    """The diameters of the part's round holes (m, rounded), widest first, each once."""
    return tuple(sorted({_round(h.diameter, 5) for h in assembly.holes if h.part == part}, reverse=True))


def _part(
    part: Part, step: object, grasps: tuple[str, ...], bores: tuple[float, ...], push: float | None
) -> PartFact:
    host = getattr(step, "host", None)
    size = tuple(round(float(v), 4) for v in _local_size(part))
    lo, hi = _local_box(part)
    return PartFact(
        id=part.id,
        name=part.name,
        description=part.description or part.name,
        part_class=part.part_class,
        mass=round(part.mass, 4),
        size=(size[0], size[1], size[2]),
        centre=_rounded(((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2)),
        host=host,
        relation=getattr(step, "relation", "base" if host is None else "onto"),
        insert_axis=getattr(step, "direction", None),
        threaded=part.part_class in THREADED_CLASSES and host is not None,
        grasp_tools=grasps,
        bores=bores,
        push=push,
    )


def _local_size(part: Part) -> tuple[float, float, float]:
    """Extents of the part's box along its own axes (the box is stored in the assembly frame)."""
    lo, hi = part.bbox.min, part.bbox.max
    r = part.pose.rotation_matrix()
    extents = [abs(hi[k] - lo[k]) for k in range(3)]
    local = [sum(abs(r[k][j]) * extents[k] for k in range(3)) for j in range(3)]
    return (local[0], local[1], local[2])


def _local_box(part: Part) -> tuple[Vec3, Vec3]:
    """The part's box in its own frame (it is stored in the assembly frame), as the workcell takes it."""
    lo, hi = part.bbox.min, part.bbox.max
    inverse = part.pose.inverse().matrix()
    a, b = moved(lo, hi, inverse)
    return (float(a[0]), float(a[1]), float(a[2])), (float(b[0]), float(b[1]), float(b[2]))


def _rounded(v: tuple[float, float, float]) -> tuple[float, float, float]:
    return (_round(v[0]), _round(v[1]), _round(v[2]))


def _round(x: float, digits: int = 4) -> float:
    return round(float(x), digits) + 0.0  # + 0.0: no "-0.0" in the prompts


def _quaternion(q: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    return (_round(q[0]), _round(q[1]), _round(q[2]), _round(q[3]))


def _tool(g: GripperConfig, layout: Layout) -> ToolFact:
    slot = layout.tool_slots.get(g.name)
    return ToolFact(
        rack_position=_rounded(slot.position) if slot is not None else None,
        rack_side=_side(slot.position, layout.config) if slot is not None else None,
        name=g.name,
        title=g.title,
        description=g.description,
        holds=tuple(g.holds.classes),
        min_width=g.holds.min_width,
        max_width=g.holds.max_width,
        max_mass=g.holds.max_mass,
        stroke=g.stroke,
        ratcheting=g.ratcheting,
        grips=g.grips,
        finger_length=g.finger_length,
        finger_size=g.finger_size,
        wrist_to_tcp=_wrist_to_tcp(g, layout.config),
    )


def _wrist_to_tcp(g: GripperConfig, config: WorkcellConfig) -> float:
    """Wrist centre -> flange (the UR's d6) -> tool plate (the longest changer) -> TCP."""
    changer = max((r.tool_changer_length for r in config.robots), default=0.0)
    tcp = float(np.linalg.norm(g.tcp.pose().position))
    return round(kinematics.UR10E.d6 + changer + tcp, 3)


def _side(where: Vec3, config: WorkcellConfig) -> str | None:
    """The robot whose base is nearest the rack slot ``where`` (in the table plane); None for a tie."""
    far = {
        r.name: float(np.hypot(where[0] - r.base.position[0], where[1] - r.base.position[1]))
        for r in config.robots
    }
    ranked = sorted(far, key=far.__getitem__)
    if len(ranked) > 1 and far[ranked[1]] - far[ranked[0]] < SAME_SIDE:
        return None
    return ranked[0]
