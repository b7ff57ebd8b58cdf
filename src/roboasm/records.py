"""What a run is made of, as plain data: the run store writes it, reports and exports read it.

A :class:`RunRecord` is the whole run: its settings, the plan, and per subtask a
:class:`StepRecord` with every :class:`AttemptRecord` (messages sent, reply, script, stage,
feedback, tokens, cost, timings), the verified script, the motion log of the verified attempt and
the cell state it left (the checkpoint the next subtask starts from).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from roboasm.api.types import LogEntry
from roboasm.llm.base import Message
from roboasm.types import Subtask

__all__ = ["AttemptRecord", "RunRecord", "RunStatus", "StepRecord", "StepStatus"]

RunStatus = Literal["running", "verified", "stopped"]
StepStatus = Literal["pending", "verified", "failed"]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class AttemptRecord(_Model):
    """One reply judged: what was sent, what came back, what became of it."""

    step: str
    attempt: int = Field(ge=1)
    stage: str = Field(description="extract, static, run, timeout, limit, verify or passed.")
    passed: bool
    feedback: str = ""
    failure: dict[str, Any] | None = Field(
        default=None, description="The failure as data (stage, kind, message, line, fields)."
    )
    reply: str = ""
    script: str | None = None
    messages: list[Message] = Field(default_factory=list, description="The whole history as sent.")
    log: list[LogEntry] = Field(
        default_factory=list,
        description="A failed attempt's motion log, to its failing command (a verified one's is its step's).",
    )
    model: str = ""
    input_tokens: int = 0
    output_tokens: int = 0
    cached_tokens: int = 0
    cost_usd: float = 0.0
    model_seconds: float = 0.0
    judge_seconds: float = 0.0
    created: str = ""


class StepRecord(_Model):
    """One subtask of the plan and how far it got."""

    subtask: Subtask
    position: int = Field(ge=0, description="Index in the plan.")
    status: StepStatus = "pending"
    script: str | None = Field(default=None, description="The verified script.")
    attempts: list[AttemptRecord] = Field(default_factory=list)
    log: list[LogEntry] = Field(default_factory=list, description="Motion log of the verified attempt.")
    state_after: dict[str, Any] | None = Field(default=None, description="CellState JSON after it.")
    replaced: bool = Field(default=False, description="The script was put in place by hand.")


class RunRecord(_Model):
    """A whole run."""

    run_id: str
    design: str = Field(description="The design folder.")
    task: str
    llm: str = Field(description="The provider's --llm spec (builtin: the rule-based planner).")
    status: RunStatus = "running"
    stop_reason: str = ""
    created: str = ""
    finished: str = ""
    options: dict[str, Any] = Field(default_factory=dict)
    plan: list[Subtask] = Field(default_factory=list)
    plan_attempts: int = 0
    plan_history: dict[str, Any] = Field(default_factory=dict)
    initial_state: dict[str, Any] | None = None
    steps: list[StepRecord] = Field(default_factory=list)

    def verified(self) -> list[StepRecord]:
        """The verified steps, in plan order."""
        return [s for s in self.steps if s.status == "verified"]

    def starts(self) -> list[tuple[dict[str, Any] | None, StepRecord]]:
        """Each step with the cell state (JSON) it started from: the initial state, then the end of
        the last verified step before it (None where the run recorded no initial state)."""
        out: list[tuple[dict[str, Any] | None, StepRecord]] = []
        before = self.initial_state
        for step in self.steps:
            out.append((before, step))
            if step.status == "verified" and step.state_after is not None:
                before = step.state_after
        return out

    def totals(self) -> dict[str, float]:
        """Model calls, tokens, cost and seconds over every attempt (plan attempts counted as calls)."""
        attempts = [a for s in self.steps for a in s.attempts]
        return {
            "model_calls": float(len(attempts) + self.plan_attempts),
            "input_tokens": float(sum(a.input_tokens for a in attempts)),
            "output_tokens": float(sum(a.output_tokens for a in attempts)),
            "cost_usd": float(sum(a.cost_usd for a in attempts)),
            "model_seconds": float(sum(a.model_seconds for a in attempts)),
            "judge_seconds": float(sum(a.judge_seconds for a in attempts)),
        }
