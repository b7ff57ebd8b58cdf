"""Grasps for parts pushed home: held until they stop short of a seat where no fingers fit.

A part that sits flush or sunk in its host at its mate (a headed pin through hinge knuckles, a
dowel pressed flush) has nothing left outside the host for fingers. It can still be held as it goes
in, as long as it stops short of its seat by ``push`` where the fingers clear the host; let go
there it rests on its axis, and closed fingertips push it the rest of the way
(:mod:`roboasm.workcell.pushing`). The shortest such ``push`` is searched, in :data:`PUSH_STEP`
steps, up to half the part's length along its axis: engaged over at least half its length, its
centre of mass is over its host's bore, so it rests there on its axis when let go.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from roboasm.boxes import corners
from roboasm.planning.grasps import Grasp, Mate, Rest, Shape, plan_grasp
from roboasm.workcell.config import GripperConfig

__all__ = ["PUSH_STEP", "pushed_grasps", "short_of"]

Mat = NDArray[np.float64]

PUSH_STEP = 0.002
"""Stop-short distances are tried this far apart (m): a sixth of the narrowest pad of the default
rack's outside grippers (the small gripper's 12 mm fingers), so the stop found is within 2 mm of the
shallowest one the fingers allow."""


def short_of(mate: Mate, push: float) -> Mate:
    """``mate`` with the part stopped ``push`` short of its seat: what is already there stands that
    much farther along the insertion, and the travel from the approach is that much shorter."""
    shift = push * mate.direction
    moved = [(name, lo + shift, hi + shift) for name, lo, hi in mate.obstacles]
    return dataclasses.replace(mate, obstacles=moved, travel=max(0.0, mate.travel - push))


def pushed_grasps(
    shape: Shape, rests: list[Rest], able: list[GripperConfig], mate: Mate
) -> tuple[Rest, list[Grasp]] | None:
    """The rest and grasps (each with its ``push``) that hold ``shape`` to the shallowest stop short
    of its seat, trying the grippers in order; None if none holds it within half its length."""
    if mate.host is None:
        return None
    length = float(np.ptp(corners(shape.lo, shape.hi) @ mate.direction))  # both in the assembly frame
    steps = int(0.5 * length / PUSH_STEP)
    for k in range(1, steps + 1):
        short = short_of(mate, k * PUSH_STEP)
        for rest in rests:
            found = [plan_grasp(shape, rest, g, short) for g in able]
            grasps = [
                dataclasses.replace(g, push=round(k * PUSH_STEP, 4)) for g in found if isinstance(g, Grasp)
            ]
            if grasps:
                return rest, grasps
    return None
