"""A part's round holes in its own frame: where an inside grip opens, for the grasp planner that
chooses the grasp and the simulation that checks it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roboasm.design.model import Assembly

__all__ = ["Bore", "bores_of"]

Mat = NDArray[np.float64]


@dataclass(frozen=True)
class Bore:
    """A round hole through or into a part, in the part's own frame (m)."""

    origin: Mat
    """A point on its axis: the centre of its entry or of its bore (as the extractor found it)."""
    axis: Mat
    diameter: float
    depth: float | None
    filled_by: tuple[str, ...] = ()
    """The parts that stand in it when all is assembled (the extractor's ``Hole.filled_by``)."""


def bores_of(assembly: Assembly, part: str) -> tuple[Bore, ...]:
    """The holes of ``part`` (an id) in its own frame, widest first."""
    inverse = assembly.part(part).pose.inverse().matrix()
    rotation, offset = inverse[:3, :3], inverse[:3, 3]
    holes = [h for h in assembly.holes if h.part == part]
    out = [
        Bore(
            rotation @ np.asarray(h.origin) + offset,
            rotation @ np.asarray(h.direction),
            h.diameter,
            h.depth,
            (h.filled_by,) if h.filled_by else (),
        )
        for h in holes
    ]
    return tuple(sorted(out, key=lambda b: -b.diameter))
