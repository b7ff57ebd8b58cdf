"""Wiring the agents to the trusted parts: plan checks, script judges, examples and the reference.

The agents never import the workcell; here their callbacks are bound to the plan verification and
to :func:`roboasm.runner.attempt.evaluate` on a live simulation.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from roboasm.agents.agent import History
from roboasm.agents.aliases import Aliases
from roboasm.agents.sga import ExampleScript, Judge, Judgement, ScriptGenerationAgent, sga_history
from roboasm.agents.tda import PlanCheck
from roboasm.api.reference import render_reference
from roboasm.design.folder import DesignFolder, load_aliases
from roboasm.design.model import Assembly
from roboasm.facts import CellFacts
from roboasm.llm.base import Provider
from roboasm.runner.attempt import evaluate
from roboasm.types import Behavior, Subtask
from roboasm.verify.plan import verify_plan
from roboasm.workcell.config import WorkcellConfig
from roboasm.workcell.sim import Simulation

__all__ = [
    "EXAMPLES_PER_BEHAVIOR",
    "SGAFactory",
    "design_aliases",
    "examples_for",
    "make_sga",
    "plan_check",
    "script_judge",
]

EXAMPLES_PER_BEHAVIOR = 3
"""At most this many few-shot examples go into an SGA's context."""


def plan_check(assembly: Assembly, config: WorkcellConfig) -> PlanCheck:
    """The plan verification, as the TDA's check (problems as text)."""

    def check(plan: list[Subtask]) -> list[str]:
        return [f.message for f in verify_plan(plan, assembly, config)]

    return check


def script_judge(subtask: Subtask, sim: Simulation, folder: Path | None = None) -> Judge:
    """Judge replies for ``subtask`` by running them isolated against ``sim`` and verifying it."""

    def judge(reply: str, attempt: int) -> Judgement:
        verdict = evaluate(reply, subtask, sim, folder=folder, attempt=attempt)
        source = verdict.script.read_text(encoding="utf-8") if verdict.script else None
        if verdict.passed and source is None:
            from roboasm.runner.extract import extract_script

            source = extract_script(reply).source
        return Judgement(verdict.passed, verdict.stage, verdict.failure, source)

    return judge


def examples_for(behavior: Behavior) -> Sequence[ExampleScript]:
    """The bundled few-shot examples of ``behavior`` (from the second bundled design)."""
    from roboasm.agents.examples import load_examples

    return load_examples(behavior)[:EXAMPLES_PER_BEHAVIOR]


class SGAFactory:
    """Makes a fresh SGA per subtask. The guidelines and context every SGA of one behavior starts
    from follow from the facts and the behavior alone, so each is rendered once per factory."""

    def __init__(self, provider: Provider, facts: CellFacts, aliases: Aliases | None = None) -> None:
        self.provider, self.facts, self.aliases = provider, facts, aliases
        self._histories: dict[Behavior, History] = {}

    def __call__(self, behavior: Behavior) -> ScriptGenerationAgent:
        """A new SGA for ``behavior`` with the generated API reference and the bundled examples."""
        if behavior not in self._histories:
            examples = examples_for(behavior)
            self._histories[behavior] = sga_history(self.facts, behavior, render_reference(), examples)
        history = self._histories[behavior]
        return ScriptGenerationAgent(self.provider, self.facts, behavior, history, aliases=self.aliases)


def make_sga(
    provider: Provider, facts: CellFacts, behavior: Behavior, aliases: Aliases | None = None
) -> ScriptGenerationAgent:
    """An SGA for ``behavior`` with the generated API reference and the bundled examples (one
    agent; a run makes its agents with one :class:`SGAFactory`)."""
    return SGAFactory(provider, facts, aliases)(behavior)


def design_aliases(design: Path) -> Aliases:
    """The design folder's ``aliases.toml`` (none if the file is absent)."""
    path = DesignFolder(design).aliases
    return Aliases(load_aliases(path) if path.is_file() else {})
