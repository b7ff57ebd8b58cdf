"""Axis-aligned boxes, the one place their corners are computed.

A box is its two corners ``lo`` and ``hi`` (any unit). Used by the design readers (a body's box in
the assembly frame), disassembly (how far a box travels before it meets another) and the workcell
(a part's box in its own frame, in the world, along an insertion axis).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["Box", "Point", "corners", "extent", "moved"]

Mat = NDArray[np.float64]
Box = tuple[Mat, Mat]
"""A box as its ``lo`` and ``hi`` corners."""
Point = Sequence[float] | Mat
"""A corner or a direction: three numbers."""


def corners(lo: Point, hi: Point) -> Mat:
    """The eight corners of the box ``lo``..``hi`` (8 x 3, x slowest, z fastest)."""
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])], dtype=float
    )


def extent(lo: Point, hi: Point, axis: Point) -> tuple[float, float]:
    """The least and greatest projection of the box ``lo``..``hi`` on ``axis``."""
    along = corners(lo, hi) @ np.asarray(axis, dtype=float)
    return float(along.min()), float(along.max())


def moved(lo: Point, hi: Point, transform: Mat) -> Box:
    """The axis-aligned bounds of the box ``lo``..``hi`` after the 4 x 4 ``transform``."""
    m = np.asarray(transform, dtype=float)
    points = corners(lo, hi) @ m[:3, :3].T + m[:3, 3]
    return points.min(axis=0), points.max(axis=0)
