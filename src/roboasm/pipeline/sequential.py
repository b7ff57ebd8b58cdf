"""Scripts for a verified plan, one SGA per subtask, validated in order on one simulation.

The first form of the paper's algorithm: each subtask's script runs isolated against the state the
verified subtasks before it left, and is verified; its error goes back to its SGA. It stops at the
first subtask that no attempt gets right (the pipeline adds the other stop conditions).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from roboasm.agents.aliases import Aliases
from roboasm.agents.sga import ScriptResult
from roboasm.facts import CellFacts
from roboasm.llm.base import Provider
from roboasm.pipeline.agents import SGAFactory, script_judge
from roboasm.types import Subtask
from roboasm.workcell.sim import Simulation

__all__ = ["generate_scripts"]


def generate_scripts(
    sim: Simulation,
    facts: CellFacts,
    plan: Sequence[Subtask],
    provider: Provider,
    *,
    aliases: Aliases | None = None,
    folder: Path | None = None,
    max_attempts: int = 5,
    progress: Callable[[ScriptResult], None] | None = None,
) -> list[ScriptResult]:
    """One result per subtask done, in order; the last one failed if the list is short of the plan."""
    results: list[ScriptResult] = []
    make_sga = SGAFactory(provider, facts, aliases)
    for k, subtask in enumerate(plan):
        agent = make_sga(subtask.behavior)
        result = agent.generate(subtask, script_judge(subtask, sim, folder), max_attempts, before=plan[:k])
        results.append(result)
        if progress is not None:
            progress(result)
        if not result.passed:
            break
    return results
