"""The Task Decomposition Agent: a task in plain words becomes a verified list of subtasks.

Its history is the paper's: system (R role, L formatting rules), context (S sequence, P part names,
B behavior primitives, E a demonstration on another design), then the task T. Each reply is parsed
and then checked by the caller's plan check; any problem goes back to the agent for another attempt.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from roboasm.agents.agent import Agent, History
from roboasm.agents.aliases import Aliases
from roboasm.agents.cycle import attempt_cycle
from roboasm.agents.plans import parse_plan, plan_json
from roboasm.agents.prompts import render
from roboasm.behaviors import BEHAVIORS
from roboasm.facts import CellFacts
from roboasm.llm.base import Message, Provider, Reply, Usage
from roboasm.types import Subtask

__all__ = ["PlanCheck", "PlanResult", "TaskDecompositionAgent", "tda_history"]

PlanCheck = Callable[[list[Subtask]], list[str]]
"""The caller's verification of a parsed plan: its problems, empty if it is sound."""


@dataclass(frozen=True)
class PlanResult:
    """What decomposition produced: the plan (None if every attempt failed) and how it went."""

    plan: list[Subtask] | None
    attempts: int
    problems: list[str]
    history: History
    usage: list[Usage] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """True if a plan was parsed and passed the check."""
        return self.plan is not None


def tda_history(facts: CellFacts, demonstration: tuple[str, Sequence[Subtask]]) -> History:
    """The TDA's system guidelines and task context (no runtime history yet)."""
    robots = [r.name for r in facts.robots]
    task, plan = demonstration
    system = render("tda_role.j2", robots=robots) + "\n" + render("tda_rules.j2")
    return History(
        system=[Message(role="system", content=system)],
        context=[
            Message(
                role="user", content=render("tda_context.j2", facts=facts, behaviors=list(BEHAVIORS.values()))
            ),
            Message(
                role="user", content=render("tda_examples.j2", task=task, plan_json=plan_json(list(plan)))
            ),
        ],
    )


class TaskDecompositionAgent:
    """Decomposes a task for one design and cell; keeps its whole history."""

    def __init__(
        self,
        provider: Provider,
        facts: CellFacts,
        demonstration: tuple[str, Sequence[Subtask]],
        aliases: Aliases | None = None,
    ) -> None:
        self.agent = Agent(provider, tda_history(facts, demonstration), aliases)

    @property
    def history(self) -> History:
        """The history so far (system, context, runtime)."""
        return self.agent.history

    def decompose(self, task: str, check: PlanCheck, max_attempts: int = 3) -> PlanResult:
        """Ask for a plan for ``task`` until it parses and passes ``check`` (``max_attempts`` at most)."""

        def judge(reply: Reply, attempt: int) -> _PlanJudgement:
            plan, problems = parse_plan(reply.text)
            return _PlanJudgement(plan, check(plan) if plan is not None else problems)

        def again(attempt: int, judged: _PlanJudgement) -> Reply:
            return self.agent.ask(render("tda_feedback.j2", attempt=attempt, problems=judged.problems))

        first = render("tda_task.j2", task=task)
        judgements = attempt_cycle(lambda: self.agent.ask(first), judge, again, max_attempts)
        last = judgements[-1]
        plan = last.plan if last.passed else None
        return PlanResult(
            plan, len(judgements), [] if last.passed else last.problems, self.history, list(self.agent.usage)
        )


@dataclass(frozen=True)
class _PlanJudgement:
    """One reply's plan (None if it did not parse) and its problems."""

    plan: list[Subtask] | None
    problems: list[str]

    @property
    def passed(self) -> bool:
        """A plan that parsed with no problem."""
        return self.plan is not None and not self.problems
