"""A real verified run without the pipeline: the built-in planner's plan and scripts, judged on one cell.

Each subtask's script comes from an SGA answered by the built-in planner and is judged by
:func:`roboasm.pipeline.agents.script_judge` (isolated run + verification) on one
:class:`Simulation`. The judge is wrapped to note ``len(sim.log)`` right before every attempt, so
each :class:`StepRecord` carries the motion log of its passing attempt only.
"""

from __future__ import annotations

import json
from pathlib import Path

from roboasm.agents.sga import Judge, Judgement
from roboasm.pipeline.agents import make_sga, script_judge
from roboasm.pipeline.context import build_facts
from roboasm.planner import BuiltinPlanner
from roboasm.planner.decompose import decompose, numbered
from roboasm.records import RunRecord, StepRecord
from roboasm.types import Subtask
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

__all__ = ["build_plan", "build_run"]


def build_plan(layout: Layout) -> list[Subtask]:
    """The built-in planner's plan for ``layout``, with ids s01, s02, ..."""
    steps = decompose(build_facts(layout))
    return [Subtask.model_validate(d) for d in numbered(steps)]


def _marking(judge: Judge, sim: Simulation, marks: list[int]) -> Judge:
    """``judge``, noting the length of the motion log before each attempt."""

    def wrapped(reply: str, attempt: int) -> Judgement:
        marks.append(len(sim.log))
        return judge(reply, attempt)

    return wrapped


def build_run(layout: Layout, limit: int | None = None) -> tuple[RunRecord, Simulation]:
    """Verify the first ``limit`` subtasks (all by default) and record them as a run."""
    sim = Simulation(layout)
    facts = build_facts(layout)
    plan = build_plan(layout)[:limit]
    record = RunRecord(
        run_id="test-run",
        design=str(layout.folder),
        task=f"Assemble the {layout.assembly.name}",
        llm="builtin",
        plan=plan,
        initial_state=json.loads(sim.snapshot().to_json()),
    )
    for position, subtask in enumerate(plan):
        marks: list[int] = []
        judge = _marking(script_judge(subtask, sim), sim, marks)
        result = make_sga(BuiltinPlanner(), facts, subtask.behavior).generate(subtask, judge)
        if not result.passed:
            raise AssertionError(f"{subtask.id} was not verified: {result.judgements[-1].feedback}")
        step = StepRecord(
            subtask=subtask,
            position=position,
            status="verified",
            script=result.script,
            log=sim.log[marks[-1] :],
            state_after=json.loads(sim.snapshot().to_json()),
        )
        record.steps.append(step)
    record.status = "verified" if limit is None else "running"
    return record, sim


def _main() -> None:
    """Print a summary of the truck's run (a debugging aid)."""
    from roboasm.workcell.layout import load_layout

    record, _ = build_run(load_layout(Path("examples/skateboard_truck")))
    for step in record.steps:
        print(step.subtask.id, step.subtask.behavior, [e.command for e in step.log])


if __name__ == "__main__":
    _main()
