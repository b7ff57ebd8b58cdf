"""Which geom pairs MuJoCo tests while one robot moves.

MuJoCo tests two geoms when the ``contype`` of one shares a bit with the ``conaffinity`` of the
other. :func:`filter_bits` sets them so that still geoms never meet each other and objects allowed
to touch (a tool on its flange, a part in its fingers) are never tested at all; which forbidden
contacts a check finds does not change.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["filter_bits"]

_FILTER_BITS = 31
"""Bits of MuJoCo's ``contype``/``conaffinity`` masks (int32) that keep them positive."""


def filter_bits(
    geom_object: NDArray[np.int64],
    moving: NDArray[np.bool_],
    colliding: NDArray[np.bool_],
    allowed: NDArray[np.bool_],
) -> tuple[NDArray[np.int64], NDArray[np.int64]] | None:
    """``contype`` and ``conaffinity`` per geom so that MuJoCo tests exactly the moving-moving and
    moving-still geom pairs whose objects are not ``allowed`` to touch (None if the objects that need
    a bit of their own do not fit in the mask; then only still-still pairs are dropped).

    Bit 0 is shared by every still object allowed with no moving one; each moving object, and each
    still object allowed with some moving one, gets a bit of its own. A moving geom's affinity is
    the bits of every object it may not touch; a still geom has none.
    """
    movers = np.unique(geom_object[moving & colliding])
    partners = np.flatnonzero(allowed[movers].any(axis=0))
    own = np.union1d(movers, partners)
    if len(own) + 1 > _FILTER_BITS:
        return None
    bit = np.ones(len(allowed), dtype=np.int64)
    bit[own] = np.left_shift(1, np.arange(1, len(own) + 1))
    meets = 1 | np.bitwise_or.reduce(np.where(allowed[movers][:, own], 0, bit[own]), axis=1)
    affinity = np.zeros(len(allowed), dtype=np.int64)
    affinity[movers] = meets
    contype = np.where(colliding, bit[geom_object], 0)
    conaffinity = np.where(colliding & moving, affinity[geom_object], 0)
    return contype, conaffinity
