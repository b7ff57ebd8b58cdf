"""The Task Decomposition Agent run on its own: ``roboasm plan DESIGN --task T -o plan.json``."""

from __future__ import annotations

import json
from pathlib import Path

from roboasm.agents.aliases import Aliases
from roboasm.agents.plans import plan_json
from roboasm.agents.tda import PlanResult, TaskDecompositionAgent
from roboasm.llm.base import Provider
from roboasm.pipeline.agents import plan_check
from roboasm.pipeline.context import build_facts
from roboasm.workcell.layout import Layout

__all__ = ["decompose_task", "demonstration", "write_plan"]


def demonstration() -> tuple[str, list]:  # type: ignore[type-arg]
    """The TDA's demonstration: a task and its verified plan on the second bundled design."""
    from roboasm.agents.examples import demonstration as bundled

    return bundled()


def decompose_task(
    layout: Layout, task: str, provider: Provider, *, aliases: Aliases | None = None, max_attempts: int = 3
) -> PlanResult:
    """Decompose ``task`` for the design and cell of ``layout``; the plan is verified."""
    facts = build_facts(layout.assembly, layout.config)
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
