"""The built-in planner's answers to the experiments' questions: gripper selection and random positions.

Recognised by the JSON blocks of :mod:`roboasm.experiments.blocks`; anything else is None, for the
planner's usual plan and script answers. Everything comes from the block, by rules:

* gripper: the first gripper (not yet said to be wrong) that holds the part's class, which is
  given (GLD) or guessed from the CAD name by :func:`roboasm.design.guess.guess_entry` (DLD);
  else one for general parts; else the one whose name and description share most words with the
  part's; else the first one left;
* random positions: the task's draws tried in order, a draw whose move fails with a motion error
  replaced by the next one.
"""

from __future__ import annotations

import json
from typing import Any

from roboasm.design.guess import guess_entry, words
from roboasm.experiments.blocks import GRIPPER_HEADING, POSITIONS_HEADING, find_block, parse_choice
from roboasm.llm.base import Message

__all__ = ["GENERIC_CLASS", "answer_question", "choose_gripper"]

GENERIC_CLASS = "part"
"""The class a gripper for general parts lists."""
GENERIC_WORD = "general"
"""The word a gripper for general parts is described with."""
SHORT_WORD = 3
"""Words this short (``the``, ``for``, ``M8``) say nothing about what a gripper is for."""


def answer_question(messages: list[Message]) -> str | None:
    """The reply to an experiment's question in ``messages``, or None if they hold none."""
    found = _question(messages, GRIPPER_HEADING)
    if found is not None:
        return _gripper_reply(*found)
    found = _question(messages, POSITIONS_HEADING)
    if found is not None:
        return _positions_reply(*found)
    return None


def _question(messages: list[Message], heading: str) -> tuple[dict[str, Any], list[Message]] | None:
    """The block under ``heading`` in a user message, and the messages after that one."""
    for k, message in enumerate(messages):
        if message.role == "user" and (data := find_block(heading, message.content)) is not None:
            return data, messages[k + 1 :]
    return None


def _notice() -> str:
    from roboasm.planner.provider import NOTICE  # imported late: provider imports this module

    return NOTICE


def choose_gripper(part: dict[str, Any], tools: list[dict[str, Any]], rejected: set[str]) -> str:
    """The gripper for ``part`` (``class`` given, or guessed from ``name``), avoiding ``rejected``.

    Where the tools list the classes they hold, the class decides; where they are described in words
    only, the words do (the part's, and its guessed class), then a tool for general parts."""
    left = [t for t in tools if t["name"] not in rejected] or tools
    text = str(part.get("name") or part.get("description") or "")
    klass = str(part.get("class") or guess_entry(text).part_class)
    for able in (
        _holding(left, klass),
        _holding(left, GENERIC_CLASS),
        _by_words(left, [*words(text), *([klass] if klass != GENERIC_CLASS else [])]),
        _by_words(left, [GENERIC_WORD]),
    ):
        if able:
            return str(able[0]["name"])
    return str(left[0]["name"])


def _holding(tools: list[dict[str, Any]], klass: str) -> list[dict[str, Any]]:
    return [t for t in tools if klass in t.get("holds", [])]


def _stem(word: str) -> str:
    """``gears`` -> ``gear``: plural and singular name the same thing."""
    return word[:-1] if word.endswith("s") and len(word) > SHORT_WORD else word


def _by_words(tools: list[dict[str, Any]], mine: list[str]) -> list[dict[str, Any]]:
    """Tools whose name, title or description shares words with ``mine``, most shared first; a word
    of ours also matches a longer word it begins (``gear`` in ``gearbox``)."""
    ours = {_stem(w) for w in mine if len(w) >= SHORT_WORD}

    def shared(tool: dict[str, Any]) -> int:
        theirs = {
            _stem(w) for w in words(" ".join(str(tool.get(k, "")) for k in ("name", "title", "description")))
        }
        return sum(any(t == w or (t.startswith(w) and len(w) > SHORT_WORD) for t in theirs) for w in ours)

    return sorted((t for t in tools if shared(t) > 0), key=shared, reverse=True)


def _gripper_reply(data: dict[str, Any], later: list[Message]) -> str:
    rejected = {c for m in later if m.role == "assistant" and (c := parse_choice(m.content))}
    name = choose_gripper(dict(data.get("part", {})), list(data.get("tools", [])), rejected)
    return f"Gripper chosen by the {_notice()}.\n```json\n{json.dumps({'gripper': name})}\n```\n"


def _positions_reply(data: dict[str, Any], later: list[Message]) -> str:
    """A script that tries the task's draws in order and replaces an unreachable one by the next."""
    from roboasm.experiments.templates import render

    source = render(
        "builtin_positions.py.j2",
        robot=str(data["robot"]),
        positions=int(data["positions"]),
        seed=int(data["seed"]),
        wildness=float(data["wildness"]),
    )
    return f"Script by the {_notice()}.\n```python\n{source}```\n"
