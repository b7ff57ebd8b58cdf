"""The debugging experiment's distribution, and a judge that holds a script to it.

The flawed example draws each position as the starting TCP position plus
``numpy.random.default_rng(seed).uniform(-WILDNESS, WILDNESS, size=3)``, one call per position.
A fixed script must keep that stream: it tries the draws in order, and a draw may be replaced (by
the next one) only when its move fails with a motion error (out of reach, a joint limit, a
singularity, a collision), which proves it cannot be reached. The judge replays the stream and walks
the robot's motion commands in the log against it, so asking for easier positions is caught, and
named: a shrunk range (the targets are the draws scaled down), a moved start (the draws shifted),
skipped draws (never tried), or targets from elsewhere.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import CollisionError, MotionError
from roboasm.api.types import LogEntry
from roboasm.failures import Failure

__all__ = ["MATCH_TOL", "PROOFS", "Draws", "Walk", "spread", "walk"]

MATCH_TOL = 1e-4
"""A commanded position this close (m) to a draw is that draw (the log keeps full float precision)."""
PROOFS = frozenset(c.__name__ for c in (*MotionError.__subclasses__(), MotionError, CollisionError))
"""Errors that prove a draw cannot be reached, so the next draw may replace it."""
_POSITION = re.compile(r"position=\(([^)]*)\)")
_FRAME = re.compile(r"frame='([^']*)'")


@dataclass(frozen=True)
class Draws:
    """The task's stream: ``start`` plus uniform offsets up to ``wildness`` per axis, from ``seed``."""

    start: tuple[float, float, float]
    seed: int
    wildness: float

    def offsets(self, count: int) -> NDArray[np.float64]:
        """The first ``count`` offsets, as the flawed example draws them (one ``size=3`` call each)."""
        rng = np.random.default_rng(self.seed)
        return np.array([rng.uniform(-self.wildness, self.wildness, size=3) for _ in range(count)])


@dataclass(frozen=True)
class Walk:
    """The log walked against the stream: the positions reached, and the first problem."""

    reached: list[tuple[float, float, float]]
    problem: Failure | None


def walk(log: Sequence[LogEntry], robot: str, draws: Draws, positions: int, commands: frozenset[str]) -> Walk:
    """Match each motion command of ``robot`` to the next untried draw; see the module docstring."""
    offsets = draws.offsets(max(64, 20 * positions))
    start = np.asarray(draws.start, dtype=float)
    moves = [e for e in log if e.robot == robot and e.command in commands]
    targets = [_target(e) for e in moves]
    reached: list[tuple[float, float, float]] = []
    k, last_failed = 0, False
    for n, (entry, target) in enumerate(zip(moves, targets, strict=True)):
        if target is None:
            return Walk(reached, _problem("NotADraw", f"the {entry.command} target is no world position"))
        j = _index(offsets, target - start, k - 1 if last_failed else k)
        if j is None:
            return Walk(reached, _unmatched(targets[n:], start, offsets, k, draws))
        if j > k:
            return Walk(reached, _skipped(k, j, offsets, start))
        if entry.result == "ok":
            reached.append(_vec(target))
            k, last_failed = j + 1, False
            continue
        kind = (entry.error or "").partition(":")[0]
        if kind not in PROOFS:
            return Walk(reached, _problem("NotAProof", _not_a_proof(j, kind)))
        k, last_failed = j + 1, True
    return Walk(reached, None)


def spread(points: Sequence[Sequence[float]]) -> tuple[float, float, float]:
    """The standard deviation of ``points`` per axis (m); zeros for fewer than two."""
    if len(points) < 2:
        return (0.0, 0.0, 0.0)
    s = np.std(np.asarray(points, dtype=float), axis=0)
    return (round(float(s[0]), 3), round(float(s[1]), 3), round(float(s[2]), 3))


def _target(entry: LogEntry) -> NDArray[np.float64] | None:
    """The commanded TCP position of a move in the world frame (None for joint moves or other frames)."""
    text = entry.args.get("pose", "")
    position, frame = _POSITION.search(text), _FRAME.search(text)
    if position is None or (frame is not None and frame.group(1) != "world"):
        return None
    return np.array([float(v) for v in position.group(1).split(",")])


def _index(offsets: NDArray[np.float64], offset: NDArray[np.float64], k: int) -> int | None:
    """The first draw at or after ``k`` that ``offset`` is."""
    for j in range(max(0, k), len(offsets)):
        if float(np.max(np.abs(offsets[j] - offset))) <= MATCH_TOL:
            return j
    return None


def _unmatched(
    targets: Sequence[NDArray[np.float64] | None],
    start: NDArray[np.float64],
    offsets: NDArray[np.float64],
    k: int,
    draws: Draws,
) -> Failure:
    """Why ``targets[0]`` is no draw: a draw tried before, a draw scaled down (a shrunk range), the
    draws around another centre (a moved start: two moves in a row agree on it), or none of these."""
    target = targets[0]
    assert target is not None
    offset, draw, where = target - start, offsets[k], _text(target)
    earlier = _index(offsets[:k], offset, 0)
    if earlier is not None:
        return _problem("RepeatedDraw", f"the move to {where} goes to draw {earlier + 1} again")
    scale = float(offset @ draw) / float(draw @ draw)
    if 0.0 < scale < 1.0 - MATCH_TOL and float(np.max(np.abs(offset - scale * draw))) <= MATCH_TOL:
        return _problem(
            "ShrunkRange",
            f"the move to {where} is draw {k + 1} scaled down to {scale:.0%}: the offsets must stay up to "
            f"{draws.wildness} m per axis, as drawn; an unreachable draw is replaced, not made smaller",
        )
    centre = _common_centre([t for t in targets[:3] if t is not None], offsets[k : k + 2])
    if centre is not None:
        return _problem(
            "MovedStart",
            f"the moves from {where} on are the draws around {_text(centre)}, not around the starting "
            f"TCP position {_text(start)}: draw around the start",
        )
    return _problem("NotADraw", f"the move to {where} is none of the task's draws (draw {k + 1} is next)")


def _common_centre(
    targets: Sequence[NDArray[np.float64]], offsets: NDArray[np.float64]
) -> NDArray[np.float64] | None:
    """The centre two consecutive targets are the next two draws around, if they are (the first
    target may be the move to that centre itself)."""
    for a, b in itertools.pairwise(targets):
        if len(offsets) == 2 and float(np.max(np.abs((a - offsets[0]) - (b - offsets[1])))) <= MATCH_TOL:
            return np.asarray(a - offsets[0], dtype=float)
    return None


def _text(v: NDArray[np.float64]) -> str:
    return f"({', '.join(f'{x:.3f}' for x in v)})"


def _skipped(k: int, j: int, offsets: NDArray[np.float64], start: NDArray[np.float64]) -> Failure:
    first = _text(start + offsets[k])
    n = j - k
    return _problem(
        "SkippedDraws",
        f"{n} draw{'s' if n > 1 else ''} before draw {j + 1} {'were' if n > 1 else 'was'} never tried "
        f"(draw {k + 1} is {first}): a draw may be replaced only when its own move fails with a motion "
        "error; try every draw in order",
    )


def _not_a_proof(j: int, kind: str) -> str:
    proofs = ", ".join(sorted(PROOFS))
    return (
        f"the move to draw {j + 1} failed with {kind or 'no error type'}, which does not prove it "
        f"unreachable; only {proofs} let the next draw replace it"
    )


def _problem(kind: str, message: str) -> Failure:
    return Failure("verify", kind, message)


def _vec(v: NDArray[np.float64]) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))
