"""The built-in planner's scripts: one template per behavior, filled from the subtask and the facts.

The failures of earlier attempts change the next one deterministically, by their kind and fields
(the failure blocks in the feedback), never by their wording. Ways around obstacles are the
simulator's to find (``move_to`` and ``home`` plan), so only two reactions are left, each for what
planning cannot do: another robot that takes the target itself, that blocks every way there
(PlanningError) or that a straight motion meets (a collision of an arm or tool with another robot
or tool) is parked first; a camera that cannot see the part looks from above the part's slot first.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from roboasm.api.errors import CollisionError, DetectionError, PlanningError
from roboasm.behaviors import behavior
from roboasm.facts import CellFacts
from roboasm.failures import Failure
from roboasm.planner.decompose import choose_tool
from roboasm.templating import strict_environment
from roboasm.types import Behavior

__all__ = ["script_for"]

COLLISION = CollisionError.__name__
PLANNING = PlanningError.__name__
DETECTION = DetectionError.__name__
MACHINES = frozenset(("robot-robot", "robot-tool", "tool-robot", "tool-tool"))
"""Collision kinds between an arm or tool and an arm or tool (maybe another robot's), not a part."""
LOOK = 0.15
"""How high above a part's slot a camera that could not see the part looks from (m)."""
TIP_CLEARANCE = 0.01
"""How far beyond the palm's old place the fingertips go when a tool backs away from a part it let
go of (m): backed off its fingers' length, the tips stand where the palm was, clear of all that lay
between the fingers; the centimetre keeps them off its top."""


@cache
def _environment() -> Any:
    return strict_environment("roboasm.planner", "templates", filters={"py": _literal})


def _literal(value: Any) -> str:
    """``value`` as Python source, a string in double quotes where ruff format would write them."""
    text = repr(value)
    if isinstance(value, str) and text.startswith("'") and '"' not in value:
        return f'"{text[1:-1]}"'
    return text


def script_for(facts: CellFacts, subtask: dict[str, Any], failures: list[Failure]) -> str:
    """The source of the script for ``subtask`` given the failures of earlier attempts."""
    values = {f: subtask.get(f) for f in ("robot", "part", "host", "tool", "target")}
    values |= _options(facts, subtask, failures)
    values["title"] = subtask.get("description") or subtask["behavior"]
    template = behavior(Behavior(subtask["behavior"])).template
    return str(_environment().get_template(template).render(**values))


def _options(facts: CellFacts, subtask: dict[str, Any], failures: list[Failure]) -> dict[str, Any]:
    robot = subtask.get("robot")
    blocked = [f for f in failures if f.kind in (COLLISION, PLANNING)]
    return {
        "park": any(f.fields.get("kind") in MACHINES or _robot_hit(facts, f) for f in blocked),
        "look": LOOK if any(f.kind == DETECTION for f in failures) else 0,
        "camera": _camera(facts, robot),
        "assorted": facts.mode == "assorted",
        "grips": next((t.grips for t in facts.tools if t.name == subtask.get("tool")), "outside"),
        "retreat": _retreat(facts, subtask.get("part")),
        "push": next((p.push for p in facts.parts if p.id == subtask.get("part")), None),
    }


def _retreat(facts: CellFacts, part: str | None) -> float:
    """How far the tool that holds ``part`` backs away along its axis after letting go (m): its
    fingers' length and :data:`TIP_CLEARANCE`, no farther in a straight line (beyond, ``home()``
    finds its way; a longer straight retreat folds an arm that reached in sideways near its base)."""
    held = next((p for p in facts.parts if p.id == part), None)
    tools = [choose_tool(facts, held)] if held is not None else facts.tools  # unknown: the longest
    return round(max(t.finger_length for t in tools) + TIP_CLEARANCE, 4)


def _camera(facts: CellFacts, robot: str | None) -> str | None:
    own = next((r.camera for r in facts.robots if r.name == robot and r.camera), None)
    return own or (facts.cameras[0] if facts.cameras else None)


def _robot_hit(facts: CellFacts, collision: Failure) -> bool:
    """The robot that moved hit a robot that did not (an arm link: ``<robot>/forearm``)."""
    owners = {str(collision.fields.get(b, "")).partition("/")[0] for b in ("body_a", "body_b")}
    still = {r.name for r in facts.robots} - {str(collision.fields.get("robot"))}
    return bool(owners & still)
