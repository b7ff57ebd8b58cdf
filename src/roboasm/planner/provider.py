"""The built-in planner as a provider: it reads the prompt a model would read and answers it.

It is not a language model and says so in every reply. It answers the Task Decomposition Agent
with a plan and a Script Generation Agent with a script, both built by rules from the facts block
the prompts carry; its replies go through the same parsing, checks, runner and verification.
"""

from __future__ import annotations

import json
import re
from typing import Any

from roboasm.facts import CellFacts, facts_from_text
from roboasm.failures import Failure, failures_in
from roboasm.llm.base import Message, ProviderError, Reply, Usage, json_or_none
from roboasm.planner.decompose import decompose, numbered
from roboasm.planner.questions import answer_question
from roboasm.planner.scripts import script_for

__all__ = ["NOTICE", "BuiltinPlanner"]

NOTICE = "built-in planner (rule-based, not a language model)"
"""How the built-in planner names itself wherever it shows."""

_JSON = re.compile(r"```json\s*\n(.*?)\n```", re.DOTALL)


class BuiltinPlanner:
    """``--llm builtin``: deterministic answers for both agents, offline."""

    @property
    def name(self) -> str:
        """The ``--llm`` spec."""
        return "builtin"

    def complete(self, messages: list[Message]) -> Reply:
        """A plan (for the TDA) or a script (for an SGA) for ``messages``."""
        if (answer := answer_question(messages)) is not None:  # an experiment's question
            return Reply(text=answer, model=NOTICE, usage=Usage())
        facts = facts_from_text("\n".join(m.content for m in messages if m.role != "assistant"))
        if facts is None:
            raise ProviderError(
                f"{NOTICE}: the prompt carries no design facts block; it answers roboasm's agents only"
            )
        found = _subtask(messages)
        text = _plan_reply(facts) if found is None else _script_reply(facts, *found)
        return Reply(text=text, model=NOTICE, usage=Usage())


def _subtask(messages: list[Message]) -> tuple[dict[str, Any], list[Failure]] | None:
    """The subtask an SGA asks about, and the failures reported since; None for the TDA."""
    for k, message in enumerate(messages):
        if message.role != "user":
            continue
        for match in _JSON.finditer(message.content):
            if '"behavior"' not in match.group(1):  # e.g. the facts block: not worth parsing
                continue
            data = json_or_none(match.group(1))
            if isinstance(data, dict) and "behavior" in data:
                note = message.content[match.end() :]  # e.g. why an earlier verified script is redone
                later = [m.content for m in messages[k + 1 :] if m.role == "user"]
                return data, [f for text in (note, *later) for f in failures_in(text)]
    return None


def _plan_reply(facts: CellFacts) -> str:
    steps = numbered(decompose(facts))
    return f"Plan by the {NOTICE}.\n```json\n{json.dumps(steps, indent=1)}\n```\n"


def _script_reply(facts: CellFacts, subtask: dict[str, Any], failures: list[Failure]) -> str:
    source = script_for(facts, subtask, failures)
    return f"Script by the {NOTICE}.\n```python\n{source}```\n"
