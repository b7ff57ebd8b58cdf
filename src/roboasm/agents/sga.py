"""The Script Generation Agent: one per subtask, writing ``main(workcell)`` until it is verified.

Its history is the paper's (R, L, A, W, D, E, S1, X1, ..., Sn): the role and scripting rules, the
assembly information and workcell constants, the API reference, the examples of its behavior, then
each script it wrote and the error that script met. The system guidelines and the first two
context messages do not depend on the behavior, so every SGA of a run shares them byte for byte
(the prefix a provider can cache).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from roboasm.agents.agent import Agent, History
from roboasm.agents.aliases import Aliases
from roboasm.agents.cycle import attempt_cycle
from roboasm.agents.prompts import render
from roboasm.agents.situation import situation
from roboasm.facts import CellFacts
from roboasm.failures import Failure
from roboasm.llm.base import Message, Provider, Reply, Usage
from roboasm.types import Behavior, Subtask

__all__ = [
    "ExampleScript",
    "Judge",
    "Judgement",
    "ScriptGenerationAgent",
    "ScriptResult",
    "sga_history",
]


class ExampleScript(Protocol):
    """A few-shot example: a title, the subtask it solves and its source."""

    @property
    def title(self) -> str: ...
    @property
    def subtask(self) -> Subtask: ...
    @property
    def source(self) -> str: ...


@dataclass(frozen=True)
class Judgement:
    """The caller's verdict on one reply: passed, the stage reached, the failure, the script."""

    passed: bool
    stage: str
    failure: Failure | None = None
    script: str | None = None
    picture: str | None = None
    """The failure as a picture (base64 PNG), for a model that can see (``--vision``)."""

    @property
    def feedback(self) -> str:
        """The failure in words (empty if it passed)."""
        return "" if self.failure is None else self.failure.feedback()


Judge = Callable[[str, int], Judgement]
"""Judges a reply (its text and the attempt number): extraction, checks, isolated run, verification."""


@dataclass(frozen=True)
class ScriptResult:
    """The outcome for one subtask: the verified script (or None), every judgement, the history."""

    subtask: Subtask
    script: str | None
    judgements: list[Judgement]
    history: History
    usage: list[Usage] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """True if a script was verified."""
        return self.script is not None

    @property
    def attempts(self) -> int:
        """How many replies were judged."""
        return len(self.judgements)


def sga_history(
    facts: CellFacts, behavior: Behavior, reference: str, examples: Sequence[ExampleScript]
) -> History:
    """An SGA's system guidelines and task context; only the last context message depends on ``behavior``."""
    system = render("sga_role.j2", robots=[r.name for r in facts.robots]) + "\n" + render("sga_rules.j2")
    shown = [
        {
            "title": e.title,
            "subtask_json": e.subtask.model_dump_json(exclude_none=True),
            "source": e.source if e.source.endswith("\n") else e.source + "\n",
        }
        for e in examples
    ]
    return History(
        system=[Message(role="system", content=system)],
        context=[
            Message(role="user", content=render("sga_context.j2", facts=facts)),
            Message(role="user", content=render("sga_reference.j2", reference=reference)),
            Message(role="user", content=render("sga_examples.j2", behavior=behavior.value, examples=shown)),
        ],
    )


class ScriptGenerationAgent:
    """Writes the script of one subtask; every attempt and its error stay in the history."""

    def __init__(
        self,
        provider: Provider,
        facts: CellFacts,
        behavior: Behavior,
        history: History,
        *,
        aliases: Aliases | None = None,
    ) -> None:
        """``history``: the guidelines and context it starts from (:func:`sga_history`; its own copy)."""
        self.behavior, self.facts = behavior, facts
        self.agent = Agent(provider, history.copy(), aliases)

    @property
    def history(self) -> History:
        """The history so far (system, context, runtime)."""
        return self.agent.history

    def start(self, subtask: Subtask, note: str = "", before: Sequence[Subtask] = ()) -> Reply:
        """Ask for the first script for ``subtask`` (``note``: extra words, e.g. after a rollback;
        ``before``: the plan's earlier subtasks, which tell where each robot stands)."""
        if subtask.behavior != self.behavior:
            raise ValueError(f"this agent writes {self.behavior.value} scripts, not {subtask.behavior.value}")
        prompt = render(
            "sga_task.j2",
            subtask_json=subtask.model_dump_json(exclude_none=True),
            description=subtask.description,
            situation=situation(self.facts, before),
        )
        return self.agent.ask(prompt + (f"\n{note}\n" if note else ""))

    def revise(self, attempt: int, verdict: Judgement) -> Reply:
        """Show the error of ``attempt`` (and its picture, if the verdict has one) and ask for the
        whole corrected script."""
        pictures = (verdict.picture,) if verdict.picture else ()
        return self.agent.ask(render("sga_feedback.j2", attempt=attempt, failure=verdict.failure), pictures)

    def generate(
        self, subtask: Subtask, judge: Judge, max_attempts: int = 5, before: Sequence[Subtask] = ()
    ) -> ScriptResult:
        """Ask for a script for ``subtask`` until ``judge`` passes one, at most ``max_attempts`` times
        (``before``: the plan's earlier subtasks)."""
        judgements = attempt_cycle(
            lambda: self.start(subtask, before=before),
            lambda reply, k: judge(reply.text, k),
            self.revise,
            max_attempts,
        )
        script = judgements[-1].script if judgements[-1].passed else None
        return ScriptResult(subtask, script, judgements, self.history, list(self.agent.usage))
