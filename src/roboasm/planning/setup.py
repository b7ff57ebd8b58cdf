"""Choose the base part and the assembly's orientation in the fixture together, by what the cell can do.

The candidates are the parts that others rest on or go into (a host in the derived sequence, or a
part touching two or more others), each as drawn (its own +z up) and turned onto its other faces.
They are tried in this order: fewest parts under the base part first (a part touching it from below
would go in from below or hold the fixture up), then as drawn before turned (a designer draws an
assembly the way up it is built more often than not), then larger bases first (a volume is exact, a
mass rests on a guessed material), then larger footprints (steadier in a vise).

Each candidate is judged by ``attempt``: the caller extracts the assembly as it would stand, derives
its sequence, generates the cell and returns the problems (a part that goes in from below, a part no
rack gripper can hold at its mate given the parts before it, a target no robot reaches). The first
candidate without a problem is chosen; if none is free of them, the one that got furthest (a sequence
from above, then every part held, then every target reached) with the fewest. At most
:data:`MOST_CANDIDATES` are tried.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from roboasm.boxes import corners
from roboasm.design.extract import upright
from roboasm.design.model import Assembly
from roboasm.planning.grasps import Shape

__all__ = [
    "FEASIBLE",
    "MOST_CANDIDATES",
    "NO_SEQUENCE",
    "UNHELD",
    "UNREACHED",
    "UPS",
    "Attempt",
    "Candidate",
    "Setup",
    "candidates",
    "choose_setup",
]

UPS = ("+z", "+x", "-x", "+y", "-y", "-z")
"""The axes of the base part's own frame that may point up in the fixture, as drawn first."""
MOST_CANDIDATES = 12
"""Each candidate costs an extraction and a generated cell (seconds for tens of parts): twelve bound
init at a few minutes where no set-up works, and are twice the six faces of one base."""

_UNDER = 1e-3
"""A touching part whose top is at most this far (m) above the base part's bottom lies under it (a
millimetre: contacts are within 0.1 mm, boxes of round parts overhang by less)."""

Attempt = Callable[[str, str], tuple[int, tuple[str, ...]]]
"""``attempt(base part id, up)``: how far building the assembly on that base, that way up, got
before problems stood in its way (:data:`FEASIBLE` ... :data:`NO_SEQUENCE`), and those problems."""

FEASIBLE, UNREACHED, UNHELD, NO_SEQUENCE = 0, 1, 2, 3
"""Stages of a candidate's judgement, each checked only once the one above is clear: a sequence
that goes in from above or the side (none: parts from below, or none found), every part held at its
mate, every target reached. A candidate that got further is better, whatever the count."""


@dataclass(frozen=True)
class Candidate:
    """One way to set the assembly up in the fixture, and what stands in its way."""

    base: str
    label: str
    up: str
    stage: int
    problems: tuple[str, ...]

    def line(self) -> str:
        """``part_02 (CH-2210-Chassis), +z up: feasible`` or its first problems."""
        head = f"{self.label}, {self.up} up"
        if not self.problems:
            return f"{head}: feasible"
        more = f" (and {len(self.problems) - 2} more)" if len(self.problems) > 2 else ""
        return f"{head}: {'; '.join(self.problems[:2])}{more}"


@dataclass(frozen=True)
class Setup:
    """The chosen base part and orientation, every candidate tried (the chosen one among them) and
    how many were left untried."""

    chosen: Candidate
    tried: tuple[Candidate, ...]
    untried: int

    def lines(self) -> list[str]:
        """The report: the choice, then the runners-up with their reasons."""
        verdict = "" if not self.chosen.problems else " (no candidate is free of problems: the furthest)"
        out = [f"base part and orientation: {self.chosen.line()}{verdict}"]
        out += [f"  tried: {c.line()}" for c in self.tried if c is not self.chosen]
        if self.untried:
            out.append(f"  not tried: {self.untried} more candidates (at most {MOST_CANDIDATES} are)")
        return out


def choose_setup(
    assembly: Assembly, geo: dict[str, Shape], attempt: Attempt, given: str | None = None
) -> Setup:
    """Try the candidates of ``assembly`` (any extraction of it; ``geo`` its shapes) in order;
    ``given`` (a part id), the engineer's base part: only its orientations are tried."""
    order = [c for c in candidates(assembly, geo) if given is None or c[0] == given]
    tried: list[Candidate] = []
    for base, up in order[:MOST_CANDIDATES]:
        part = assembly.part(base)
        found = Candidate(base, f"{base} ({part.name})", up, *attempt(base, up))
        tried.append(found)
        if not found.problems:
            break
    best = min(tried, key=lambda c: (c.stage, len(c.problems)))
    return Setup(best, tuple(tried), max(0, len(order) - len(tried)) if best.problems else 0)


def candidates(assembly: Assembly, geo: dict[str, Shape]) -> list[tuple[str, str]]:
    """Every (base part id, up) in the order they are tried: fewest parts under the base part first
    (a part under it, touching it from below, would go in from below or hold the fixture up), as
    drawn before turned, larger parts first, steadier faces first."""
    touching: dict[str, set[str]] = {p.id: set() for p in assembly.parts}
    for c in assembly.contacts:
        touching[c.a].add(c.b)
        touching[c.b].add(c.a)
    keyed = []
    for rank, base in enumerate(_bases(assembly, touching)):
        for k, up in enumerate(["+z", *_turned(geo[base])]):
            under = _under(geo, base, touching[base], up)
            keyed.append(((under, k > 0, rank, k), (base, up)))
    return [c for _, c in sorted(keyed)]


def _bases(assembly: Assembly, touching: dict[str, set[str]]) -> list[str]:
    """Parts others rest on or go into, largest first."""
    hosts = {s.host for s in assembly.sequence if s.host is not None}
    able = [
        p for p in assembly.parts if p.id in hosts or len(touching[p.id]) >= 2 or p.id == assembly.base_part
    ]
    return [p.id for p in sorted(able, key=lambda p: -p.volume)]


def _under(geo: dict[str, Shape], base: str, touching: set[str], up: str) -> int:
    """How many of the parts touching ``base`` lie under it with ``up`` (its frame) pointing up."""
    shape = geo[base]
    turn = upright(up)[:3, :3] @ shape.rotation.T  # assembly frame -> the base part upright

    def span(s: Shape) -> tuple[float, float]:
        heights = (corners(s.lo, s.hi) - shape.origin) @ turn[2]
        return float(heights.min()), float(heights.max())

    bottom = span(shape)[0]
    return sum(span(geo[p])[1] <= bottom + _UNDER for p in touching)


def _turned(shape: Shape) -> list[str]:
    """The other faces the base part may stand on, the largest footprint first (steadiest in a vise)."""
    size = shape.local[1] - shape.local[0]

    def footprint(up: str) -> float:
        k = "xyz".index(up[1])
        return float(np.prod([size[j] for j in range(3) if j != k]))

    return sorted(UPS[1:], key=lambda up: -footprint(up))
