"""The one bounded attempt cycle: ask, judge, feed the failure back, at most ``limit`` times.

Every agent loop in roboasm is this cycle with its own three steps: the Task Decomposition Agent
(a plan parsed and checked), a Script Generation Agent (a script extracted, checked, run isolated
and verified), the pipeline's subtask loop (the same, recorded in the run store, with prefetched or
reused first replies) and the experiments. A failure the model caused is a judgement that did not
pass and goes back as feedback; our own bugs raise through it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, TypeVar

__all__ = ["Judged", "attempt_cycle"]


class Judged(Protocol):
    """A judgement of one reply: all the cycle needs to know is whether it passed."""

    @property
    def passed(self) -> bool:
        """True if the reply is accepted."""
        ...


R = TypeVar("R")
J = TypeVar("J", bound=Judged)


def attempt_cycle(
    first: Callable[[], R],
    judge: Callable[[R, int], J],
    again: Callable[[int, J], R],
    limit: int,
    *,
    start: int = 1,
) -> list[J]:
    """Judge ``first()``, then ``again(attempt, judgement)`` after each failed one, until a reply
    passes or ``limit`` replies were judged; every judgement in order (the last passed, or is the
    last failure). Attempts are numbered from ``start`` (a resumed subtask goes on counting)."""
    if limit < 1:
        raise ValueError(f"an attempt cycle needs a limit of at least 1, not {limit}")
    reply = first()
    judgements: list[J] = []
    for attempt in range(start, start + limit):
        judgement = judge(reply, attempt)
        judgements.append(judgement)
        if judgement.passed or attempt == start + limit - 1:
            break
        reply = again(attempt, judgement)
    return judgements
