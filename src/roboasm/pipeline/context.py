"""The facts the agents are told, built from the assembly information and the workcell configuration.

This is the one place that reads both the design and the cell on the agents' behalf; the agents
themselves never import the workcell.
"""

from __future__ import annotations

from roboasm.design.model import THREADED_CLASSES, Assembly, Part
from roboasm.facts import CellFacts, PartFact, RobotFact, ToolFact
from roboasm.workcell.config import GripperConfig, WorkcellConfig

__all__ = ["build_facts"]


def build_facts(assembly: Assembly, config: WorkcellConfig) -> CellFacts:
    """The agents' view of ``assembly`` in the cell ``config`` (parts in sequence order)."""
    steps = {s.part: s for s in assembly.sequence}
    order = [s.part for s in sorted(assembly.sequence, key=lambda s: s.index)]
    order += [p.id for p in assembly.parts if p.id not in steps]
    return CellFacts(
        design=assembly.name,
        base_part=assembly.base_part,
        mode=config.mode,
        parts=tuple(_part(assembly.part(p), steps.get(p)) for p in order),
        tools=tuple(_tool(g, config) for g in config.grippers),
        robots=tuple(
            RobotFact(
                name=r.name,
                mounted=config.mounted.get(r.name),
                camera=r.camera.name if r.camera else None,
                base_position=_rounded(r.base.pose().position),
            )
            for r in config.robots
        ),
        cameras=tuple(r.camera.name for r in config.robots if r.camera),
    )


def _part(part: Part, step: object) -> PartFact:
    host = getattr(step, "host", None)
    size = tuple(round(float(v), 4) for v in _local_size(part))
    return PartFact(
        id=part.id,
        name=part.name,
        description=part.description or part.name,
        part_class=part.part_class,
        mass=round(part.mass, 4),
        size=(size[0], size[1], size[2]),
        host=host,
        relation=getattr(step, "relation", "base" if host is None else "onto"),
        insert_axis=getattr(step, "direction", None),
        threaded=part.part_class in THREADED_CLASSES and host is not None,
    )


def _local_size(part: Part) -> tuple[float, float, float]:
    """Extents of the part's box along its own axes (the box is stored in the assembly frame)."""
    lo, hi = part.bbox.min, part.bbox.max
    r = part.pose.rotation_matrix()
    extents = [abs(hi[k] - lo[k]) for k in range(3)]
    local = [sum(abs(r[k][j]) * extents[k] for k in range(3)) for j in range(3)]
    return (local[0], local[1], local[2])


def _rounded(v: tuple[float, float, float]) -> tuple[float, float, float]:
    return (round(v[0], 4), round(v[1], 4), round(v[2], 4))


def _tool(g: GripperConfig, config: WorkcellConfig) -> ToolFact:
    slot = config.rack.slots.get(g.name)
    where = config.rack.pose.pose().compose(slot.pose()).position if slot is not None else None
    return ToolFact(
        rack_position=_rounded(where) if where is not None else None,
        name=g.name,
        title=g.title,
        description=g.description,
        holds=tuple(g.holds.classes),
        min_width=g.holds.min_width,
        max_width=g.holds.max_width,
        max_mass=g.holds.max_mass,
        stroke=g.stroke,
        ratcheting=g.ratcheting,
    )
