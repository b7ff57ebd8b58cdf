"""The built-in planner's scripts: one template per behavior, filled from the subtask and the facts.

The failures of earlier attempts change the next one deterministically, by their kind and fields
(the failure blocks in the feedback), never by their wording: a collision with another robot (or an
arm or tool colliding with a tool) parks the other robots first, and a second one sends a move through
the robot's home pose; any other collision toggles coming in from above; a camera that cannot see
the part looks from above the part's slot first.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from roboasm.api.errors import CollisionError, DetectionError
from roboasm.behaviors import behavior
from roboasm.facts import CellFacts
from roboasm.failures import Failure
from roboasm.templating import strict_environment
from roboasm.types import Behavior

__all__ = ["script_for"]

COLLISION = CollisionError.__name__
DETECTION = DetectionError.__name__
MACHINES = frozenset(("robot-robot", "robot-tool", "tool-robot", "tool-tool"))
"""Collision kinds between an arm or tool and an arm or tool (maybe another robot's), not a part."""
VIA = 0.15
"""Height of the via-point above a target when a move comes in from above (m)."""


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
    collided = [f for f in failures if f.kind == COLLISION]
    hits = [f for f in collided if f.fields.get("kind") in MACHINES or _robot_hit(facts, f)]
    with_robot = bool(hits)
    return {
        "park": with_robot,
        "home_first": len(hits) >= 2,
        "collided": bool(collided),
        "via": VIA if _from_above(facts, subtask) != bool(collided and not with_robot) else 0,
        "along": _along(facts, subtask, collided),
        "look": VIA if any(f.kind == DETECTION for f in failures) else 0,
        "camera": _camera(facts, robot),
        "assorted": facts.mode == "assorted",
    }


def _along(facts: CellFacts, subtask: dict[str, Any], collided: list[Failure]) -> list[float] | None:
    """After two collisions on the way to a sideways approach, the via point backed off along the
    insertion axis instead of above (a horizontal tool coming down brings the wrist near the table)."""
    part = subtask.get("part")
    if len(collided) < 2 or part is None or not str(subtask.get("target") or "").startswith("approach:"):
        return None
    axis = facts.part(str(part)).insert_axis
    if axis is None or abs(axis[2]) > 0.5:
        return None
    return [round(-VIA * float(a), 4) for a in axis]


def _from_above(facts: CellFacts, subtask: dict[str, Any]) -> bool:
    """Approach frames of parts not inserted downwards are reached through a point above them."""
    target, part = str(subtask.get("target") or ""), subtask.get("part")
    if not target.startswith("approach:") or part is None:
        return False
    axis = facts.part(str(part)).insert_axis
    return axis is not None and axis[2] > -0.5


def _camera(facts: CellFacts, robot: str | None) -> str | None:
    own = next((r.camera for r in facts.robots if r.name == robot and r.camera), None)
    return own or (facts.cameras[0] if facts.cameras else None)


def _robot_hit(facts: CellFacts, collision: Failure) -> bool:
    """The robot that moved hit a robot that did not (an arm link: ``<robot>/forearm``)."""
    owners = {str(collision.fields.get(b, "")).partition("/")[0] for b in ("body_a", "body_b")}
    still = {r.name for r in facts.robots} - {str(collision.fields.get("robot"))}
    return bool(owners & still)
