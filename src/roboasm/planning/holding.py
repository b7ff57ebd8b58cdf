"""Who may hold a part, and whether some rack gripper can hold it where it goes in.

:func:`candidate_grippers` orders a rack's grippers for a part by what they can take: mass is a
gate, a part's class (a guess from its name) only a hint. :func:`holdable_in` answers, for the
disassembly search, whether a part could be held at its mate with given parts already in place:
some way of lying in the tray and some candidate gripper for which the grasp planner
(:func:`~roboasm.planning.grasps.plan_grasp`) finds fingers that clear those parts over the whole
insertion.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from roboasm.constants import SLENDER
from roboasm.design.disassembly import Holdable
from roboasm.design.model import THREADED_CLASSES, Assembly
from roboasm.planning.grasps import Grasp, Mate, Shape, plan_grasp, shapes
from roboasm.planning.kitting import rests
from roboasm.planning.pushing import pushed_grasps
from roboasm.workcell.config import GripperConfig, WorkcellConfig
from roboasm.workcell.layout import standoff

__all__ = ["FROM_BELOW", "candidate_grippers", "from_below", "holdable_in"]

Mat = NDArray[np.float64]
_TOUCH = 1e-4
"""Boxes this close (m) touch: the extractor's 0.1 mm contact tolerance."""
FROM_BELOW = 0.5
"""An insertion this much upward (z of its unit direction) goes in from below: the robots reach the
assembly from above and from the sides only."""


def from_below(direction: Sequence[float] | Mat) -> bool:
    """Whether an insertion along the unit ``direction`` (z up) goes in from below."""
    return float(direction[2]) > FROM_BELOW


def candidate_grippers(cell: WorkcellConfig, shape: Shape, threaded: bool) -> tuple[list[GripperConfig], str]:
    """The grippers that may hold the part, best first; why none may.

    Mass is a gate (each gripper's limit), and so is a ratchet for a part that runs down a thread
    (``threaded``): only a ratcheting tool can fasten it, where the rack has one. The rest only
    orders them: those whose classes name the part's class first (a class is a guess from a name, a
    hint), then those whose width range takes the part's narrowest extent. Whether one holds it is
    the grasp planner's question: the width across its fingers at the grasp, the finger length,
    what is already there.
    """
    part = shape.part
    able = [g for g in cell.grippers if part.mass <= g.holds.max_mass]
    if not able:
        most = max(g.holds.max_mass for g in cell.grippers)
        return [], f"too heavy: {part.mass:.2f} kg, the grippers hold up to {most:.2f} kg"
    if threaded and any(g.ratcheting for g in able):
        able = [g for g in able if g.ratcheting]
    smallest = float((shape.local[1] - shape.local[0]).min())
    able.sort(
        key=lambda g: (
            part.part_class not in g.holds.classes,
            not g.holds.takes(smallest),
        )
    )
    return able, ""


def holdable_in(assembly: Assembly, folder: Path | None, cell: WorkcellConfig) -> Holdable:
    """A :data:`~roboasm.design.disassembly.Holdable` for ``assembly`` (its extraction's frame and
    part order) in ``cell``: answers are remembered, the search asks the same question often."""
    geo = shapes(assembly, folder)
    ids = [p.id for p in assembly.parts]
    memo: dict[tuple[int, tuple[float, ...], frozenset[int]], int] = {}

    def holdable(part: int, direction: Mat, present: frozenset[int]) -> int:
        if from_below(direction):
            return 0
        key = (part, tuple(np.round(direction, 6)), present)
        if key not in memo:
            placed = [geo[ids[j]] for j in sorted(present)]
            memo[key] = _can_hold(cell, geo[ids[part]], np.asarray(direction, dtype=float), placed)
        return memo[key]

    return holdable


HELD, PUSHED = 2, 1
"""Grades of holding: to its seat; to a stop short of it, then pushed home (worse: one more motion,
and a push the cell must have room for). 0: not held."""


def _can_hold(cell: WorkcellConfig, shape: Shape, direction: Mat, placed: list[Shape]) -> int:
    """How some tray rest and candidate gripper hold the part clear of ``placed`` along
    ``direction``: :data:`HELD` to its seat, :data:`PUSHED` (no thread) to a stop short of it, 0."""
    threaded = shape.part.part_class in THREADED_CLASSES
    able, _ = candidate_grippers(cell, shape, threaded=threaded)
    mate, lying = _mate(shape, direction, placed), rests(shape, direction)
    if any(isinstance(plan_grasp(shape, rest, g, mate), Grasp) for rest in lying for g in able):
        return HELD
    return PUSHED if not threaded and pushed_grasps(shape, lying, able, mate) is not None else 0


def _mate(shape: Shape, direction: Mat, placed: list[Shape]) -> Mate:
    """The part's mate among ``placed``: its host the nearest placed part ahead of it."""
    host = _host(shape, direction, placed)
    size = shape.local[1] - shape.local[0]
    return Mate(
        host=None if host is None else host.part.id,
        direction=direction,
        travel=standoff((shape.lo, shape.hi), None if host is None else (host.lo, host.hi), direction),
        obstacles=[(s.part.id, lo, hi) for s in placed for lo, hi in s.boxes()],
        slender=host is not None and float(size.max()) >= SLENDER * float(size.min()),
    )


def _host(shape: Shape, direction: Mat, placed: list[Shape]) -> Shape | None:
    """Of the placed parts whose boxes touch the part's, the one farthest along ``direction`` from it
    (what it goes onto or into); None if none touches."""
    touching = [
        s for s in placed if bool(np.all(s.lo <= shape.hi + _TOUCH) and np.all(shape.lo <= s.hi + _TOUCH))
    ]
    centre = (shape.lo + shape.hi) / 2
    return max(touching, key=lambda s: float(((s.lo + s.hi) / 2 - centre) @ direction), default=None)
