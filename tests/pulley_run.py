"""The pulley block built step by step by its bundled example scripts, with every step's states and log.

Tests of the verifier start from these real states: the state before a subtask (where a wrong
script for it starts), the state after it, and the motion log of the script that passed.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from roboasm.agents.examples import load_examples
from roboasm.api.types import LogEntry
from roboasm.runner.attempt import evaluate
from roboasm.types import Subtask
from roboasm.workcell.layout import load_layout
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import CellState

from .conftest import ROOT

PULLEY = ROOT / "examples" / "pulley_block"


@dataclass
class Run:
    """One simulation after a run, and the state before and after each subtask it verified."""

    sim: Simulation
    subtasks: dict[str, Subtask]
    before: dict[str, CellState]
    after: dict[str, CellState]
    logs: dict[str, list[LogEntry]]
    sources: dict[str, str]

    def at(self, step: str) -> tuple[Subtask, CellState]:
        """Make the state right after ``step`` current; its subtask and the state before it."""
        self.sim.restore(self.after[step])
        return self.subtasks[step], self.before[step]


def run_scripts(folder: Path, scripts: list[tuple[Subtask, str]]) -> Run:
    """Judge each (subtask, script) in order on one simulation of ``folder``; each must pass."""
    run = Run(Simulation(load_layout(folder)), {}, {}, {}, {}, {})
    for subtask, source in scripts:
        run.before[subtask.id], mark = run.sim.snapshot(), len(run.sim.log)
        verdict = evaluate(f"```python\n{source}```\n", subtask, run.sim)
        assert verdict.passed, verdict.feedback()
        run.subtasks[subtask.id], run.after[subtask.id] = subtask, run.sim.snapshot()
        run.logs[subtask.id], run.sources[subtask.id] = run.sim.log[mark:], source
    return run


def pulley_run() -> Run:
    """The pulley block assembled by its bundled example scripts (s01 ... s33)."""
    return run_scripts(PULLEY, [(e.subtask, e.source) for e in load_examples() if e.main_line])
