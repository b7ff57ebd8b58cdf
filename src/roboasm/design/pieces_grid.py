"""The box grid of the ``fast`` collision profile: cells of the part, and their merging.

The cut planes split the part's bounds into a grid of cells; each cell's piece is the hull of the
mesh clipped to it plus the cell corners the part fills. Neighbouring boxes of cells merge while
the merged hull adds (almost) no volume and covers no void sample, along the most-cut axis first;
past a cap on the pieces, they merge regardless, least added volume first.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass
from itertools import product
from typing import Any

import numpy as np

from roboasm.design.pieces_hulls import Array, Mesh, clean_hull, hull_planes, inside_hull, inside_mesh, volume

__all__ = [
    "MERGE_TOLERANCE",
    "Box",
    "Piece",
    "box_bounds",
    "box_polygons",
    "clip_plane",
    "grid_cells",
    "make_piece",
    "merge_exact",
    "merge_forced",
    "polygon_area",
    "uncovered_voids",
]

MERGE_TOLERANCE = 1e-3
"""Two boxes merge if the hull of their union exceeds their two hulls by at most this fraction."""

Box = tuple[tuple[int, int], tuple[int, int], tuple[int, int]]
"""A box of grid cells: per frame axis, its first and one-past-last grid plane."""


@dataclass(frozen=True)
class Piece:
    """A box of grid cells, the part's points inside it, and their hull."""

    box: Box
    points: Array
    hull: Mesh | None
    volume: float


def grid_cells(mesh: Mesh, grid: list[Array], tol: float) -> dict[Box, Piece]:
    """Every grid cell with the part's points inside it (possibly none)."""
    tri = mesh.vertices[mesh.faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    index = list(product(*(range(len(g) - 1) for g in grid)))
    lows = np.array([[grid[k][i[k]] for k in range(3)] for i in index])
    highs = np.array([[grid[k][i[k] + 1] for k in range(3)] for i in index])
    corners = _inside_corners(mesh, lows, highs)
    cells = {}
    for n, (i, j, k) in enumerate(index):
        clipped = _clip_to_box(tri, normals, lows[n], highs[n], tol)
        points = np.concatenate([clipped, corners[n]])
        box: Box = ((i, i + 1), (j, j + 1), (k, k + 1))
        cells[box] = make_piece(box, points)
    return cells


def make_piece(box: Box, points: Array) -> Piece:
    """A piece of ``points`` (rounded to 1e-7 mm so near-equal points are one)."""
    points = np.unique(np.round(points, 7), axis=0) if len(points) else np.zeros((0, 3))
    hull = clean_hull(points) if len(points) >= 4 else None
    return Piece(box, points, hull, volume(hull) if hull is not None else 0.0)


def _inside_corners(mesh: Mesh, lows: Array, highs: Array) -> list[Array]:
    """Per cell, its corners at which the part fills the cell (tested just inside the cell)."""
    signs = np.array(list(product((0, 1), repeat=3)), dtype=np.float64)
    corners = lows[:, None, :] + signs[None] * (highs - lows)[:, None, :]
    step = np.minimum(1e-3, 0.01 * (highs - lows))[:, None, :]
    probes = corners + step * (1 - 2 * signs[None])
    inside = inside_mesh(mesh, probes.reshape(-1, 3)).reshape(len(lows), 8)
    return [c[m] for c, m in zip(corners, inside, strict=True)]


def _clip_to_box(tri: Array, normals: Array, lo: Array, hi: Array, tol: float) -> Array:
    """Vertices of the mesh triangles clipped to the box [lo, hi]."""
    whole, polygons = box_polygons(tri, normals, lo, hi, tol)
    return np.concatenate([whole[0].reshape(-1, 3), *(p for p, _ in polygons)])


def box_polygons(
    tri: Array, normals: Array, lo: Array, hi: Array, tol: float
) -> tuple[tuple[Array, Array], list[tuple[Array, Array]]]:
    """The mesh triangles inside the box [lo, hi] (and their normals), and the clipped polygons
    (with normals) of those crossing it. A triangle in a box face counts only if the part is on
    the box's side of it (its normal points out of the box)."""
    near = np.all(tri.min(axis=1) <= hi + tol, axis=1) & np.all(tri.max(axis=1) >= lo - tol, axis=1)
    tri, normals = tri[near], normals[near]
    flat_lo = np.all(np.abs(tri - lo) <= tol, axis=1)  # (m, 3): triangle lies in the face x_k = lo_k
    flat_hi = np.all(np.abs(tri - hi) <= tol, axis=1)
    right = ~(np.any(flat_lo & (normals > 0), axis=1) | np.any(flat_hi & (normals < 0), axis=1))
    tri, normals = tri[right], normals[right]
    inside = np.all(tri >= lo - tol, axis=(1, 2)) & np.all(tri <= hi + tol, axis=(1, 2))
    polygons = []
    for t, n in zip(tri[~inside], normals[~inside], strict=True):
        polygon = _clip_polygon(t, lo, hi, tol)
        if len(polygon) >= 3 and polygon_area(polygon) > tol * tol:
            polygons.append((polygon, n))
    return (tri[inside], normals[inside]), polygons


def _clip_polygon(polygon: Array, lo: Array, hi: Array, tol: float) -> Array:
    """Sutherland-Hodgman clipping of a convex polygon to the box [lo, hi]."""
    for k in range(3):
        for limit, sign in ((float(lo[k]), -1.0), (float(hi[k]), 1.0)):
            dist = sign * (polygon[:, k] - limit)
            if np.all(dist <= tol):
                continue
            polygon = clip_plane(polygon, dist, k, limit, tol)
            if len(polygon) < 3:
                return polygon
    return polygon


def clip_plane(polygon: Array, dist: Array, k: int | None, limit: float, tol: float) -> Array:
    """Keep the part of ``polygon`` with ``dist <= 0``; new points lie exactly on ``x_k = limit``
    (if ``k`` is given: an axis-aligned plane)."""
    out = []
    for i in range(len(polygon)):
        j = (i + 1) % len(polygon)
        if dist[i] <= tol:
            out.append(polygon[i])
        if (dist[i] < -tol and dist[j] > tol) or (dist[i] > tol and dist[j] < -tol):
            p = polygon[i] + dist[i] / (dist[i] - dist[j]) * (polygon[j] - polygon[i])
            if k is not None:
                p[k] = limit
            out.append(p)
    return np.array(out) if out else np.zeros((0, 3))


def polygon_area(polygon: Array) -> float:
    """Area of a planar polygon (3-D)."""
    rel = polygon - polygon[0]
    return float(np.linalg.norm(np.cross(rel[1:-1], rel[2:]).sum(axis=0)) / 2)


def uncovered_voids(voids: Array, cells: Any, grid: list[Array], tol: float) -> Array:
    """The void samples no cell's hull already covers (those a merge must not cover)."""
    keep = np.ones(len(voids), dtype=bool)
    for cell in cells:
        if cell.hull is None or not keep.any():
            continue
        lo, hi = box_bounds(cell.box, grid)
        near = keep & np.all((voids >= lo - tol) & (voids <= hi + tol), axis=1)
        if near.any():
            keep[np.flatnonzero(near)[inside_hull(hull_planes(cell.hull), voids[near], tol)]] = False
    return voids[keep]


def box_bounds(box: Box, grid: list[Array]) -> tuple[Array, Array]:
    """Corners (mm) of a box of cells."""
    return (
        np.array([grid[k][box[k][0]] for k in range(3)]),
        np.array([grid[k][box[k][1]] for k in range(3)]),
    )


def merge_exact(cells: dict[Box, Piece], grid: list[Array], voids: Array, tol: float) -> dict[Box, Piece]:
    """Greedily merge neighbouring boxes whose union is a box, along the most-cut axis first (the
    plane of a plate before its thickness), each merge checked when it comes up."""
    rank = {k: r for r, k in enumerate(sorted(range(3), key=lambda k: (-len(grid[k]), k)))}
    alive = dict(cells)
    heap: list[tuple[int, Box, Box]] = []
    for box in cells:
        heap.extend((rank[k], box, other) for k, other in _neighbours(box, alive, forward_only=True))
    heapq.heapify(heap)
    while heap:
        _, a, b = heapq.heappop(heap)
        if a not in alive or b not in alive:
            continue
        merged = _merged(alive[a], alive[b], grid, voids, tol)
        if merged is None:
            continue
        del alive[a], alive[b]
        alive[merged.box] = merged
        for k, other in _neighbours(merged.box, alive, forward_only=False):
            heapq.heappush(heap, (rank[k], merged.box, other))
    return alive


def merge_forced(alive: dict[Box, Piece], grid: list[Array], cap: int) -> dict[Box, Piece]:
    """Merge neighbouring boxes, least added volume first, until at most ``cap`` have a hull."""
    alive = dict(alive)
    heap: list[tuple[float, Box, Box, Piece]] = []
    for box in sorted(alive):
        for _, other in _neighbours(box, alive, forward_only=True):
            heapq.heappush(heap, _candidate(alive[box], alive[other]))
    while heap and sum(p.hull is not None for p in alive.values()) > cap:
        _, a, b, merged = heapq.heappop(heap)
        if a in alive and b in alive:
            del alive[a], alive[b]
            alive[merged.box] = merged
            for _, other in _neighbours(merged.box, alive, forward_only=False):
                heapq.heappush(heap, _candidate(merged, alive[other]))
    return alive


def _candidate(a: Piece, b: Piece) -> tuple[float, Box, Box, Piece]:
    """(added volume, boxes, merged piece) of merging ``a`` and ``b``."""
    merged = make_piece(_union(a.box, b.box), np.concatenate([a.points, b.points]))
    return merged.volume - a.volume - b.volume, a.box, b.box, merged


def _union(a: Box, b: Box) -> Box:
    """The box spanning boxes ``a`` and ``b``."""
    x, y, z = ((min(a[k][0], b[k][0]), max(a[k][1], b[k][1])) for k in range(3))
    return (x, y, z)


def _neighbours(box: Box, alive: dict[Box, Piece], forward_only: bool) -> list[tuple[int, Box]]:
    """(axis, box) of the alive boxes sharing a whole face with ``box`` (+axis side only if
    ``forward_only``)."""
    out: list[tuple[int, Box]] = []
    for k in range(3):
        for side in (1,) if forward_only else (1, 0):
            out.extend((k, other) for other in alive if other != box and _face_to_face(box, other, k, side))
    return out


def _face_to_face(a: Box, b: Box, k: int, side: int) -> bool:
    """True if ``b`` continues ``a`` along axis ``k`` (after it if ``side``) with the same face."""
    touch = b[k][0] == a[k][1] if side else b[k][1] == a[k][0]
    return touch and all(a[j] == b[j] for j in range(3) if j != k)


def _merged(a: Piece, b: Piece, grid: list[Array], voids: Array, tol: float) -> Piece | None:
    """The merge of ``a`` and ``b``, or None if its hull adds volume or covers a void sample."""
    merged = make_piece(_union(a.box, b.box), np.concatenate([a.points, b.points]))
    base = a.volume + b.volume
    if merged.volume - base > MERGE_TOLERANCE * base + tol**3:
        return None
    if merged.hull is not None and len(voids):
        lo, hi = box_bounds(merged.box, grid)
        near = voids[np.all((voids >= lo - tol) & (voids <= hi + tol), axis=1)]
        if inside_hull(hull_planes(merged.hull), near, tol).any():
            return None
    return merged
