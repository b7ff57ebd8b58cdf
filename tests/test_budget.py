"""The budget refuses the call that would go over a limit, and names the limit."""

from __future__ import annotations

import pytest

from roboasm.llm.base import Message, Reply, Usage
from roboasm.pipeline.budget import Budget, MeteredProvider, RunOptions, StopConditionError


class _Priced:
    name = "priced"

    def complete(self, messages: list[Message]) -> Reply:
        del messages
        return Reply(text="ok", model="m", usage=Usage(input_tokens=600, output_tokens=400, cost_usd=0.25))


def _spend(options: RunOptions) -> tuple[int, str]:
    provider = MeteredProvider(_Priced(), Budget(options))
    calls = 0
    with pytest.raises(StopConditionError) as stop:
        for _ in range(100):
            provider.complete([Message(role="user", content="x")])
            calls += 1
    return calls, str(stop.value)


def test_each_limit_stops_at_the_right_call() -> None:
    assert _spend(RunOptions(max_calls=3)) == (3, "model-call limit reached (3 of 3)")
    assert _spend(RunOptions(max_calls=None, max_tokens=2500)) == (3, "token limit reached (3000 of 2500)")
    calls, why = _spend(RunOptions(max_calls=None, max_cost_usd=0.6))
    assert calls == 3 and why == "cost limit reached ($0.7500 of $0.6000)"
    calls, why = _spend(RunOptions(max_calls=None, max_seconds=1e-9))
    assert calls == 0 and why.startswith("time limit reached")


def test_options_are_data_with_clear_errors() -> None:
    with pytest.raises(ValueError, match="parallel"):
        RunOptions(parallel=0)
    assert RunOptions().model_dump()["max_attempts"] == 5
