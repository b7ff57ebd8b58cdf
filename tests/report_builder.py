"""Realistic run records for the report tests, built without the pipeline.

The pulley block's plan comes from the built-in planner's rules; each subtask's script is written
by the built-in planner through a real Script Generation Agent and judged by the isolated runner
and the verifier on one live simulation. Every judged reply becomes an :class:`AttemptRecord`
(reply, stage, feedback, script, timings), every verified subtask a :class:`StepRecord` with the
motion log of its passing attempt and the cell state it left. :data:`BROKEN_REPLY` can be judged
first (a failed attempt whose feedback quotes ``<``), and :func:`stopped_run` adds a subtask no
attempt got right and a pending one after it.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roboasm.agents.sga import Judge, Judgement
from roboasm.llm.base import Message, Reply, Usage
from roboasm.llm.pricing import estimate_cost
from roboasm.pipeline.agents import make_sga, script_judge
from roboasm.pipeline.context import build_facts
from roboasm.planner import BuiltinPlanner
from roboasm.planner.decompose import decompose, numbered
from roboasm.records import AttemptRecord, RunRecord, StepRecord
from roboasm.types import Subtask
from roboasm.workcell.layout import Layout, load_layout
from roboasm.workcell.sim import Simulation

__all__ = [
    "BROKEN_REPLY",
    "PULLEY",
    "STOP_REASON",
    "Built",
    "build_steps",
    "plan_of",
    "priced",
    "stopped_run",
    "verified_run",
]

PULLEY = Path(__file__).resolve().parents[1] / "examples" / "pulley_block"
STOP_REASON = "s{id}: no attempt of 2 passed (max_attempts reached)"

BROKEN_REPLY = (
    "A first try.\n```python\nfrom roboasm.api import Workcell\n\n\n"
    "def main(workcell: Workcell) -> None:\n    workcell.no_such_command(1 < 2, '<b>')\n```\n"
)
"""A reply whose script fails when it runs; its feedback quotes the line, ``<`` included."""


class _TimedPlanner:
    """The built-in planner, remembering the messages, reply and seconds of its last call."""

    def __init__(self) -> None:
        self.inner = BuiltinPlanner()
        self.messages: list[Message] = []
        self.reply = Reply(text="", model="")
        self.seconds = 0.0

    @property
    def name(self) -> str:
        """The ``--llm`` spec."""
        return self.inner.name

    def complete(self, messages: list[Message]) -> Reply:
        """Answer like the built-in planner, timing the call."""
        start = time.perf_counter()
        self.reply = self.inner.complete(messages)
        self.seconds = time.perf_counter() - start
        self.messages = list(messages)
        return self.reply

    def forget(self) -> None:
        """No call since: a reply judged without asking shows no model, messages or time."""
        self.messages, self.reply, self.seconds = [], Reply(text="", model=""), 0.0


@dataclass
class Built:
    """The layout, the plan, the live simulation and the step records built so far."""

    layout: Layout
    plan: list[Subtask]
    sim: Simulation
    initial_state: dict[str, Any]
    steps: list[StepRecord] = field(default_factory=list)


def plan_of(layout: Layout) -> list[Subtask]:
    """The built-in planner's plan for ``layout`` as subtasks s01, s02, ..."""
    steps = decompose(build_facts(layout))
    return [Subtask.model_validate(d) for d in numbered(steps)]


class _Recorder:
    """Wraps a subtask's judge: one AttemptRecord per judged reply, and the log mark before it."""

    def __init__(self, built: Built, subtask: Subtask, planner: _TimedPlanner) -> None:
        self.sim, self.subtask, self.planner = built.sim, subtask, planner
        self.inner: Judge = script_judge(subtask, built.sim)
        self.attempts: list[AttemptRecord] = []
        self.marks: list[int] = []

    def __call__(self, reply: str, number: int) -> Judgement:
        """Judge ``reply`` as the next attempt (numbers continue past replies judged by hand)."""
        number = len(self.attempts) + 1
        self.marks.append(len(self.sim.log))
        start = time.perf_counter()
        verdict = self.inner(reply, number)
        self.attempts.append(self._record(number, verdict, reply, time.perf_counter() - start))
        self.planner.forget()
        return verdict

    def _record(self, number: int, verdict: Judgement, reply: str, seconds: float) -> AttemptRecord:
        return AttemptRecord(
            step=self.subtask.id,
            attempt=number,
            stage=verdict.stage,
            passed=verdict.passed,
            feedback=verdict.feedback,
            failure=None if verdict.failure is None else verdict.failure.data(),
            reply=reply,
            script=verdict.script,
            messages=self.planner.messages,
            model=self.planner.reply.model,
            model_seconds=self.planner.seconds,
            judge_seconds=seconds,
            created=time.strftime("%Y-%m-%dT%H:%M:%S+00:00", time.gmtime()),
        )

    def step(self, position: int, script: str | None) -> StepRecord:
        """The step record: verified with ``script`` (the log of its last attempt), else failed."""
        passed = script is not None
        return StepRecord(
            subtask=self.subtask,
            position=position,
            status="verified" if passed else "failed",
            script=script,
            attempts=self.attempts,
            log=list(self.sim.log[self.marks[-1] :]) if passed else [],
            state_after=json.loads(self.sim.snapshot().to_json()) if passed else None,
        )


def _verify(built: Built, subtask: Subtask, position: int, broken: bool) -> StepRecord:
    """Generate and judge ``subtask``'s script; ``broken`` judges :data:`BROKEN_REPLY` first."""
    planner = _TimedPlanner()
    recorder = _Recorder(built, subtask, planner)
    if broken:
        recorder(BROKEN_REPLY, 1)
    facts = build_facts(built.layout)
    result = make_sga(planner, facts, subtask.behavior).generate(subtask, recorder)
    return recorder.step(position, result.script)


def build_steps(count: int | None = None, broken: tuple[str, ...] = ("s02",)) -> Built:
    """The first ``count`` subtasks (all by default) of the pulley block's plan, generated and verified."""
    layout = load_layout(PULLEY)
    sim = Simulation(layout)
    built = Built(layout, plan_of(layout), sim, json.loads(sim.snapshot().to_json()))
    for position, subtask in enumerate(built.plan[:count]):
        built.steps.append(_verify(built, subtask, position, subtask.id in broken))
    return built


def _record(built: Built, steps: list[StepRecord], **fields: Any) -> RunRecord:
    values: dict[str, Any] = {
        "run_id": "run-test",
        "design": str(PULLEY),
        "task": "Assemble the pulley block",
        "llm": "builtin",
        "status": "verified",
        "created": "2025-01-01T10:00:00+00:00",
        "finished": "2025-01-01T10:01:00+00:00",
        "options": {"max_attempts": 5},
        "plan": [s.subtask for s in steps],
        "plan_attempts": 1,
        "initial_state": built.initial_state,
        "steps": steps,
    }
    return RunRecord.model_validate(values | fields)


def verified_run(built: Built, **fields: Any) -> RunRecord:
    """Every step built, verified (the plan is cut to them); ``fields`` override the record's."""
    assert all(s.status == "verified" for s in built.steps)
    return _record(built, list(built.steps), **fields)


def stopped_run(built: Built, replies: int = 2, **fields: Any) -> RunRecord:
    """The steps built, then the next subtask failed after ``replies`` broken replies, one pending after it.

    The failed step is judged on ``built.sim`` in the state the built steps left (it changes nothing).
    """
    position = len(built.steps)
    failing, pending = built.plan[position], built.plan[position + 1]
    recorder = _Recorder(built, failing, _TimedPlanner())
    for _ in range(replies):
        recorder(BROKEN_REPLY, 0)
    steps = [*built.steps, recorder.step(position, None), StepRecord(subtask=pending, position=position + 1)]
    values = {"status": "stopped", "stop_reason": STOP_REASON.format(id=failing.id[1:])} | fields
    return _record(built, steps, finished="2025-01-01T10:00:30+00:00", **values)


def priced(record: RunRecord, model: str) -> RunRecord:
    """``record`` as if ``model`` had written it: made-up tokens per attempt, costed at list prices."""
    steps = []
    for step in record.steps:
        attempts = []
        for a in step.attempts:
            usage = Usage(
                input_tokens=1000 + 7 * a.attempt, output_tokens=len(a.reply) // 4, cached_tokens=512
            )
            cost = estimate_cost(model, usage)
            attempts.append(a.model_copy(update=usage.model_dump() | {"cost_usd": cost, "model": model}))
        steps.append(step.model_copy(update={"attempts": attempts}))
    return record.model_copy(update={"steps": steps, "llm": f"openai:{model}"})
