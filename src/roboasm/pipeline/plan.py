"""The Task Decomposition Agent run on its own: ``roboasm plan DESIGN --task T -o plan.json``."""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from roboasm.agents.aliases import Aliases
from roboasm.agents.plans import plan_json
from roboasm.agents.tda import PlanResult, TaskDecompositionAgent
from roboasm.errors import InputError
from roboasm.llm.base import Provider
from roboasm.pipeline.agents import plan_check
from roboasm.pipeline.context import build_facts
from roboasm.planner import NOTICE
from roboasm.workcell.layout import Layout

__all__ = ["PlanReport", "decompose_task", "demonstration", "plan_to_file", "task_text", "write_plan"]


def task_text(task: str) -> str:
    """``task`` stripped; an empty or blank task is a one-line error naming ``--task``."""
    if not task.strip():
        raise InputError(
            "the task is empty", "--task", 'say what to build, e.g. --task "Assemble the skateboard truck"'
        )
    return task.strip()


def demonstration() -> tuple[str, list]:  # type: ignore[type-arg]
    """The TDA's demonstration: a task and its verified plan on the second bundled design."""
    from roboasm.agents.examples import demonstration as bundled

    return bundled()


def decompose_task(
    layout: Layout, task: str, provider: Provider, *, aliases: Aliases | None = None, max_attempts: int = 3
) -> PlanResult:
    """Decompose ``task`` for the design and cell of ``layout``; the plan is verified."""
    facts = build_facts(layout)
    agent = TaskDecompositionAgent(provider, facts, demonstration(), aliases)
    return agent.decompose(task, plan_check(layout.assembly, layout.config), max_attempts)


def write_plan(result: PlanResult, path: Path) -> None:
    """Write the verified plan as JSON (and the TDA's history beside it, ``*.history.json``)."""
    if result.plan is None:
        raise ValueError("no verified plan to write")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(plan_json(result.plan) + "\n", encoding="utf-8")
    history = path.with_suffix(".history.json")
    history.write_text(json.dumps(json.loads(result.history.to_json()), indent=1) + "\n", encoding="utf-8")


@dataclass(frozen=True)
class PlanReport:
    """What ``roboasm plan`` did: the result, the provider and where its choice came from."""

    result: PlanResult
    provider: str
    source: str
    output: Path

    def lines(self) -> list[str]:
        """The summary printed on stderr."""
        who = NOTICE if self.provider == "builtin" else self.provider
        head = [f"provider: {who} (from {self.source})"]
        r = self.result
        if r.plan is None:
            return [
                *head,
                f"no verified plan after {r.attempts} attempts:",
                *(f"  - {p}" for p in r.problems),
            ]
        counts = Counter(s.behavior.value for s in r.plan)
        tally = ", ".join(f"{n} {b}" for b, n in sorted(counts.items()))
        return [
            *head,
            f"verified plan: {len(r.plan)} subtasks ({tally}) after {r.attempts} attempt(s)",
            f"wrote {self.output}",
        ]


def plan_to_file(
    design: Path, task: str, llm: str | None, output: Path, *, max_attempts: int = 3
) -> PlanReport:
    """``roboasm plan``: decompose ``task`` for the design folder ``design`` and write the verified plan."""
    task = task_text(task)
    from roboasm.llm.config import resolve_spec
    from roboasm.llm.registry import make_provider
    from roboasm.pipeline.agents import design_aliases
    from roboasm.workcell.layout import load_layout

    spec, settings, source = resolve_spec(llm, design)
    provider = make_provider(spec, settings)
    result = decompose_task(
        load_layout(design), task, provider, aliases=design_aliases(design), max_attempts=max_attempts
    )
    if result.plan is not None:
        write_plan(result, output)
    return PlanReport(result, provider.name, source, output)
