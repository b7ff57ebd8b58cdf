"""The machine-readable part of the experiments' prompts and replies.

A question carries one JSON block under a fixed heading, so that a language model and the built-in
planner read the same thing (as the agents' facts block does). A gripper answer is the small JSON
object ``{"gripper": "<name>"}``, fenced or not.
"""

from __future__ import annotations

import json
import re
from typing import Any

from roboasm.llm.base import json_or_none

__all__ = ["GRIPPER_HEADING", "POSITIONS_HEADING", "block", "find_block", "parse_choice"]

GRIPPER_HEADING = "## Gripper question (JSON)"
"""The heading above a gripper-selection question's block."""
POSITIONS_HEADING = "## Random positions task (JSON)"
"""The heading above the debugging experiment's task block."""

_FENCED = re.compile(r"```[ \t]*(?:json)?[ \t]*\n(.*?)\n?```", re.DOTALL)
_OBJECT = re.compile(r"\{[^{}]*\}")


def block(heading: str, data: dict[str, Any]) -> str:
    """``data`` as a fenced JSON block under ``heading``."""
    return f"{heading}\n```json\n{json.dumps(data)}\n```"


def find_block(heading: str, text: str) -> dict[str, Any] | None:
    """The JSON object of the block under ``heading`` in ``text``, or None."""
    match = re.search(re.escape(heading) + r"\s*\n```json\n(.*?)\n```", text, re.DOTALL)
    if match is None:
        return None
    data = json_or_none(match.group(1))
    return data if isinstance(data, dict) else None


def parse_choice(text: str) -> str | None:
    """The gripper named by the first ``{"gripper": ...}`` object in ``text``, or None."""
    candidates = [m.group(1) for m in _FENCED.finditer(text)] + _OBJECT.findall(text)
    for candidate in candidates:
        data = json_or_none(candidate)
        if isinstance(data, dict) and isinstance(data.get("gripper"), str):
            return str(data["gripper"]).strip()
    return None
