"""Run settings as data, and the budget every model call is charged against.

A call that would go over a limit (model calls, tokens, cost, wall time) is refused with
:class:`StopConditionError`; the pipeline stops there and says which limit, and what was verified.
"""

from __future__ import annotations

import threading
import time

from pydantic import BaseModel, ConfigDict, Field

from roboasm.errors import RoboasmError
from roboasm.llm.base import Message, Provider, Reply, Usage

__all__ = ["Budget", "MeteredProvider", "RunOptions", "StopConditionError"]


class RunOptions(BaseModel):
    """What a run may spend and how it works (stored with the run, so a resume keeps them)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    max_attempts: int = Field(default=5, ge=1, description="Replies judged per subtask.")
    max_plan_attempts: int = Field(default=3, ge=1)
    max_calls: int | None = Field(default=500, ge=1, description="Model calls in the whole run.")
    max_tokens: int | None = Field(default=None, ge=1, description="Input + output tokens.")
    max_cost_usd: float | None = Field(default=None, gt=0)
    max_seconds: float | None = Field(default=None, gt=0, description="Wall time of this process.")
    max_rollbacks: int = Field(
        default=2, ge=0, description="Earlier subtasks regenerated because of later ones."
    )
    parallel: int = Field(default=1, ge=1, le=64, description="Model calls in flight at once.")
    pictures: bool = True
    vision: bool = Field(
        default=False, description="Send a failed attempt's collision picture with its error."
    )


class StopConditionError(RoboasmError):
    """A stop condition ended the run; the message says which."""


class Budget:
    """Counts calls, tokens, cost and time; thread-safe."""

    def __init__(self, options: RunOptions, calls: int = 0, tokens: int = 0, cost: float = 0.0) -> None:
        self.options, self.calls, self.tokens, self.cost = options, calls, tokens, cost
        self.started = time.monotonic()
        self._lock = threading.Lock()

    def check(self) -> None:
        """Raise StopConditionError if one more call would break a limit."""
        o = self.options
        with self._lock:
            if o.max_calls is not None and self.calls >= o.max_calls:
                raise StopConditionError(f"model-call limit reached ({self.calls} of {o.max_calls})")
            if o.max_tokens is not None and self.tokens >= o.max_tokens:
                raise StopConditionError(f"token limit reached ({self.tokens} of {o.max_tokens})")
            if o.max_cost_usd is not None and self.cost >= o.max_cost_usd:
                raise StopConditionError(f"cost limit reached (${self.cost:.4f} of ${o.max_cost_usd:.4f})")
            elapsed = time.monotonic() - self.started
            if o.max_seconds is not None and elapsed >= o.max_seconds:
                raise StopConditionError(f"time limit reached ({elapsed:.0f} s of {o.max_seconds:.0f} s)")
            self.calls += 1

    def charge(self, usage: Usage) -> None:
        """Add one call's tokens and cost."""
        with self._lock:
            self.tokens += usage.input_tokens + usage.output_tokens
            self.cost += usage.cost_usd


class MeteredProvider:
    """A provider whose every call is checked against, and charged to, a budget."""

    def __init__(self, inner: Provider, budget: Budget) -> None:
        self.inner, self.budget = inner, budget

    @property
    def name(self) -> str:
        """The inner provider's spec."""
        return self.inner.name

    def complete(self, messages: list[Message]) -> Reply:
        """Check the budget, call, charge."""
        self.budget.check()
        reply = self.inner.complete(messages)
        self.budget.charge(reply.usage)
        return reply
