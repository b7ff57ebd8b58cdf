"""Convex collision pieces of machined parts, cut along their own features (the ``fast`` profile).

Plates with holes and pockets, blocks with bores, brackets and turned parts are made of planes and
cylinders whose axes and normals are axes of the part's own frame. Such a part is cut into a grid of
boxes by the planes of its concave planar faces (a pocket floor, the inside of an L) and the two
planes through the axis of each concave cylinder (a hole, a bore). Each box's piece is the convex
hull of the part inside it, taken from the mesh clipped to the box. A hole's axis then runs along box
corners, so no piece reaches it: the hull of each quarter of a bore is bounded by the chord at
``r / sqrt(2)`` from the axis (it reaches ``0.29 r`` into the bore, which the cell tolerates as a
design overlap). Neighbouring boxes are then merged while the merged hull adds no volume and covers
no void sample (points in the holes and in front of the concave faces), along the most-cut axis
first. Last, while the part has pieces to spare (a budget, 32 in :mod:`roboasm.design.meshes`), the
quarters around each hole, largest first, are halved by the plane bisecting them: eighths reach only
``0.08 r`` into the bore (nuts, washers, wheels, blocks).

Exact where the part is prismatic (a hex pocket's slanted sides too, as its flats are cut),
deterministic, a few milliseconds per box: 0.01-1 s per part of the generated designs, 6 s for a
base plate with 51 stations (148 pieces). Holes whose axis is not a frame axis cannot be opened this
way (:attr:`Features.aligned` is False), nor concave faces that are neither planes nor cylinders.

The steps live in their own modules: :mod:`~roboasm.design.pieces_features` (cut planes and void
samples), :mod:`~roboasm.design.pieces_grid` (cells, clipping, merging),
:mod:`~roboasm.design.pieces_sectors` (quarters halved around holes) and
:mod:`~roboasm.design.pieces_hulls` (hulls and inside tests); this module puts them together.
"""

from __future__ import annotations

import logging

import numpy as np

from roboasm.design.pieces_features import VOID_DEPTH, Features, Hole, features
from roboasm.design.pieces_grid import (
    MERGE_TOLERANCE,
    box_bounds,
    grid_cells,
    merge_exact,
    merge_forced,
    uncovered_voids,
)
from roboasm.design.pieces_hulls import Mesh, convex_hull, inside_mesh, tolerance, volume
from roboasm.design.pieces_sectors import Region, sectors

__all__ = [
    "CUT_VERSION",
    "MERGE_TOLERANCE",
    "VOID_DEPTH",
    "Features",
    "Hole",
    "Mesh",
    "convex_hull",
    "cut_pieces",
    "features",
    "inside_mesh",
    "volume",
]

_log = logging.getLogger(__name__)

CUT_VERSION = 1
"""Version of the cutting method, recorded with the collision parameters (a change recomputes)."""


def cut_pieces(mesh: Mesh, feats: Features, cap: int, budget: int) -> list[Mesh]:
    """Convex pieces (hulls, mm) covering ``mesh``, cut along ``feats`` and merged where exact;
    past ``cap`` pieces, neighbours merge regardless (least added volume first). Then, while the
    part has fewer than ``budget`` pieces, the quarters around its holes are halved (largest hole
    first): they reach ``r (1 - cos 22.5°) = 0.08 r`` into a bore instead of ``0.29 r``."""
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    grid = [np.array([lo[k], *feats.cuts[k], hi[k]]) for k in range(3)]
    tol = tolerance(mesh)
    cells = grid_cells(mesh, grid, tol)
    voids = uncovered_voids(feats.voids, cells.values(), grid, tol)
    merged = merge_exact(cells, grid, voids, tol)
    count = sum(p.hull is not None for p in merged.values())
    if count > cap:
        _log.warning("%d pieces, more than %d: merging over holes and pockets", count, cap)
        merged = merge_forced(merged, grid, cap)
    regions = [Region(*box_bounds(box, grid), None, merged[box].hull) for box in sorted(merged)]
    kept = [r for r in regions if r.hull is not None]
    return [r.hull for r in sectors(kept, feats.holes, mesh, tol, budget) if r.hull is not None]
