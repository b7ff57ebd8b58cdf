"""Conservative advancement along a checked motion: skip waypoints the last clearance proves free.

At a checked waypoint, MuJoCo (with a contact margin on the moving geoms and their bodies) reports
every forbidden pair closer than the margin with its distance. A pair's distance plus the
penetration tolerance is how much it may close before it is a collision. Only one robot moves, so
every moving geom is on one kinematic chain (its links, its tool, what that carries): a pair of a
moving and a still geom closes no faster than the moving point travels, and a pair of two moving
geoms changes its distance only through the joints between them, no faster either. So the
*clearance*, how far any moving point may travel before a forbidden contact can appear, is the
smallest of those gaps, or the margin if no pair was reported.

Between consecutive waypoints no point of the arm, its tool or what it carries moves more than
``sum_i |dq_i| * reach_i`` (``reach_i`` from :func:`~roboasm.workcell.kinematics.joint_reaches`
with the carried chain's radius, plus the links' own radius). So every waypoint whose travel since
the last check is below the clearance is free without a check, and the first waypoint found
colliding is the same one a check of every waypoint finds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from roboasm.workcell import kinematics

__all__ = ["LINK_RADIUS", "MARGIN", "next_check", "travel"]

MARGIN = 0.03
"""Contact margin (m) on the moving geoms while a motion is checked: the largest clearance a check
can report, so a check in open space proves the next 3 cm of travel free (7 waypoints at the 4 mm
step of a joint move); a wider margin makes MuJoCo report, and compute, more near pairs."""
LINK_RADIUS = 0.1
"""At least the radius of the thickest cylinder of the arm's collision envelope (the base, 0.095 m in
:mod:`roboasm.workcell.ur_model`): a link's surface is this far from the kinematic chain."""


def travel(points: NDArray[np.float64], carried_radius: float) -> NDArray[np.float64]:
    """Upper bound (m) of how far any moving point has travelled at each waypoint since the first, (n,).

    ``carried_radius``: the ball around the flange origin holding the tool and what it carries.
    """
    reach = kinematics.joint_reaches(tool_length=carried_radius) + LINK_RADIUS
    steps = np.abs(np.diff(points, axis=0)) @ reach
    return np.concatenate(([0.0], np.cumsum(steps)))


def next_check(moved: NDArray[np.float64], k: int, clearance: float) -> int:
    """The next waypoint to check after a free check at ``k`` with ``clearance`` (m): the last one
    the clearance proves free (at least ``k + 1``, at most the last waypoint)."""
    last = int(np.searchsorted(moved, moved[k] + clearance, side="left")) - 1
    return min(len(moved) - 1, max(k + 1, last))
