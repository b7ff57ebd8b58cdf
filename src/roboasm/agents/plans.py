"""A Task Decomposition Agent's reply becoming a plan: one ```json block, a list of subtasks.

Every way a reply can be malformed is reported as a short problem the agent is shown, never raised:
no JSON block, JSON that does not parse (with line and column), not a list, or a subtask whose
fields are wrong (with the field and what would be valid).
"""

from __future__ import annotations

import json
import re
from typing import Any

from pydantic import ValidationError

from roboasm.types import Subtask

__all__ = ["MAX_PROBLEMS", "ParsedPlan", "parse_plan", "plan_json"]

MAX_PROBLEMS = 12
"""At most this many problems are reported for one reply."""

_BLOCK = re.compile(r"```(?:json)?[ \t]*\n(.*?)\n?```", re.DOTALL)

ParsedPlan = tuple[list[Subtask] | None, list[str]]
"""The plan (None if it could not be read) and the problems found reading it."""


def parse_plan(reply: str) -> ParsedPlan:
    """Read the plan in ``reply``; problems are phrased for the agent."""
    blocks = _BLOCK.findall(reply)
    text = blocks[0] if blocks else reply.strip()
    if not text.startswith(("[", "{")):
        return None, ["no ```json block with a list of subtasks in the reply"]
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        return None, [f"the JSON does not parse: {exc.msg} at line {exc.lineno} column {exc.colno}"]
    items = data.get("subtasks") if isinstance(data, dict) else data
    if not isinstance(items, list) or not items:
        return None, ["the JSON must be a non-empty list of subtask objects"]
    return _subtasks(items)


def _subtasks(items: list[Any]) -> ParsedPlan:
    plan, problems = [], []
    for k, item in enumerate(items, start=1):
        try:
            plan.append(Subtask.model_validate(item))
        except ValidationError as exc:
            label = item.get("id", "?") if isinstance(item, dict) else "?"
            problems += [f"subtask {k} ({label}): {_where(e)}{e['msg']}" for e in exc.errors()]
    return (None, problems[:MAX_PROBLEMS]) if problems else (plan, [])


def _where(error: Any) -> str:
    loc = ".".join(str(p) for p in error.get("loc", ()))
    return f"field {loc!r}: " if loc else ""


def plan_json(plan: list[Subtask]) -> str:
    """A plan as the JSON list the agents read and write (fields that do not apply left out)."""
    return json.dumps([s.model_dump(mode="json", exclude_none=True) for s in plan], indent=1)
