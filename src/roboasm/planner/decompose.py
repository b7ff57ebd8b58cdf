"""The built-in planner's decomposition rules: facts in, a plan in the agents' format out.

Rules, in assembly-sequence order: for each part choose the tool (one that holds its class, its
mass and its width; a ratcheting one if it runs down a thread), then the robot (the one that has
that tool mounted, else, of the robots nearest its rack slot, the one whose mounted tool is needed
again latest; a part that goes in sideways is fetched by a robot on the side it comes from unless
only the other robot is near its tool's slot, and a robot holding the tool another needs changes to
a free one on its side of the rack first); then ChangeTool if needed, Pick, Move to the part's
approach frame, Insert / Fasten / Place, Release; Clamp after the base part; Home for every robot at
the end. No design, part or tool name appears here: everything comes from the facts the prompt
carries.
"""

from __future__ import annotations

import math

from roboasm.behaviors import Planned, behavior
from roboasm.constants import NEAR
from roboasm.facts import CellFacts, PartFact, ToolFact
from roboasm.types import Behavior, Subtask

__all__ = ["choose_tool", "decompose", "numbered"]

_SIDEWAYS = 0.7
"""An insertion axis whose horizontal part is at least this long goes in sideways."""


def decompose(facts: CellFacts) -> list[Subtask]:
    """The plan for assembling every part in ``facts`` in sequence order, numbered s01, s02, ..."""
    tools = [choose_tool(facts, p) for p in facts.parts]
    mounted = {r.name: r.mounted for r in facts.robots}
    steps: list[Subtask] = []
    for k, (part, tool) in enumerate(zip(facts.parts, tools, strict=True)):
        later = [t.name for t in tools[k + 1 :]]
        robot = _choose_robot(facts, mounted, tool, later, _on_the_approach_side(facts, part))
        steps += _hand_over(facts, mounted, tool, robot, later)
        if mounted[robot] != tool.name:
            steps.append(_plan(Behavior.CHANGE_TOOL, Planned(robot, tool=tool)))
            mounted[robot] = tool.name
        steps += _part_steps(facts, part, robot, tool)
    steps += [_plan(Behavior.HOME, Planned(r.name)) for r in facts.robots]
    return [s.model_copy(update={"id": f"s{k:02d}"}) for k, s in enumerate(steps, start=1)]


def numbered(steps: list[Subtask]) -> list[dict[str, str]]:
    """The steps as the agents' JSON objects (fields that do not apply left out)."""
    return [step.model_dump(mode="json", exclude_none=True) for step in steps]


def _plan(label: Behavior, step: Planned) -> Subtask:
    rule = behavior(label).plan
    assert rule is not None, f"the built-in planner has no rule for {label.value}"
    return rule(step)


def choose_tool(facts: CellFacts, part: PartFact) -> ToolFact:
    """The first tool that can hold ``part``: of those the cell gives a grasp frame for it, if any
    (the grasp planner found where their fingers fit), else of those that hold its class; within
    its mass and width, ratcheting first if threaded."""
    framed = [t for t in facts.tools if t.name in part.grasp_tools]
    able = framed or [t for t in facts.tools if part.part_class in t.holds]
    able = [t for t in able if part.mass <= t.max_mass]
    fits = [t for t in able if t.min_width <= min(part.size) and min(part.size) <= t.max_width] or able
    if not fits:
        fits = list(facts.tools[:1])  # nothing fits: the plan check will say so, naming the tools
    if part.threaded:
        fits = sorted(fits, key=lambda t: not t.ratcheting)
    return fits[0]


def _choose_robot(
    facts: CellFacts, mounted: dict[str, str | None], tool: ToolFact, later: list[str], side: list[str]
) -> str:
    """Of the robots on the approach's ``side``: who has ``tool`` already; else, of those near its rack
    slot (all near it if none of the side's is), whose tool is needed latest."""
    for robot in side:
        if mounted[robot] == tool.name:
            return robot
    # a slot near none of the side's robots is out of their reach: the robots near it come from the
    # far side instead (a longer way round the fixture, where the side's cannot fetch the tool at all)
    slot_near = _near_the_rack_slot(facts, tool)
    near = [r for r in slot_near if r in side] or slot_near

    def next_use(robot: str) -> int:
        name = mounted[robot]
        return later.index(name) if name in later else len(later) + (1 if name is None else 0)

    return max(near, key=next_use)


def _on_the_approach_side(facts: CellFacts, part: PartFact) -> list[str]:
    """For a part that goes in sideways, the robots on the side it comes from (within ``NEAR`` of the
    farthest that way): reaching across the fixture to the far side meets the other robot. All
    robots for a part that goes in from above."""
    axis = part.insert_axis
    if axis is None or math.hypot(axis[0], axis[1]) < _SIDEWAYS:
        return [r.name for r in facts.robots]
    away = {r.name: -(r.base_position[0] * axis[0] + r.base_position[1] * axis[1]) for r in facts.robots}
    best = max(away.values())
    return [name for name, d in away.items() if d >= best - NEAR]


def _hand_over(
    facts: CellFacts, mounted: dict[str, str | None], tool: ToolFact, robot: str, later: list[str]
) -> list[Subtask]:
    """If another robot has ``tool`` mounted, it first changes to a free tool on its side of the rack:
    the one it needs soonest, else the nearest."""
    holder = next((r for r, name in mounted.items() if name == tool.name and r != robot), None)
    if holder is None:
        return []
    base = next(r.base_position for r in facts.robots if r.name == holder)

    def rank(t: ToolFact) -> tuple[bool, int, float]:
        slot = t.rack_position or base
        soon = later.index(t.name) if t.name in later else len(later)
        return holder not in _near_the_rack_slot(facts, t), soon, math.dist(base[:2], slot[:2])

    spare = min((t for t in facts.tools if t.name not in mounted.values()), key=rank)
    mounted[holder] = spare.name
    return [_plan(Behavior.CHANGE_TOOL, Planned(holder, tool=spare, freeing=tool))]


def _near_the_rack_slot(facts: CellFacts, tool: ToolFact) -> list[str]:
    """Robots whose base is within ``NEAR`` of the closest one to the tool's slot (all if unknown)."""
    if tool.rack_position is None:
        return [r.name for r in facts.robots]
    slot = tool.rack_position

    def reach(base: tuple[float, float, float]) -> float:
        return math.hypot(base[0] - slot[0], base[1] - slot[1])

    closest = min(reach(r.base_position) for r in facts.robots)
    return [r.name for r in facts.robots if reach(r.base_position) <= closest + NEAR]


def _part_steps(facts: CellFacts, part: PartFact, robot: str, tool: ToolFact) -> list[Subtask]:
    """Pick, Move to the approach, Place (the base part) / Insert / Fasten (threaded), Release; then
    Clamp after the base part. A part pushed home is let go and pushed within its Insert."""
    put = Behavior.PLACE if part.host is None else Behavior.FASTEN if part.threaded else Behavior.INSERT
    step = Planned(robot, part, tool)
    pushed = put == Behavior.INSERT and part.push is not None
    labels = [Behavior.PICK, Behavior.MOVE, put] + ([] if pushed else [Behavior.RELEASE])
    steps = [_plan(label, step) for label in labels]
    if part.id == facts.base_part:
        steps.append(_plan(Behavior.CLAMP, Planned(part=part)))
    return steps
