"""Sectors around holes for the ``fast`` collision profile: quarters halved into eighths.

A hole's axis runs along an edge of each box around it (the cuts go through the axis), so the hull
of each such quarter reaches ``r (1 - cos 45°) = 0.29 r`` into the hole. The plane through the axis
bisecting the box's right angle there halves it: each half's hull reaches only
``r (1 - cos 22.5°) = 0.08 r`` into the hole, and lies within the box's hull.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import product

import numpy as np

from roboasm.design.pieces_features import Hole
from roboasm.design.pieces_grid import box_polygons, clip_plane, make_piece, polygon_area
from roboasm.design.pieces_hulls import Array, Mesh, inside_mesh

__all__ = ["Region", "sectors"]

_CORNERS = np.array(list(product((0, 1), repeat=3)), dtype=np.float64)
_EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if np.sum(_CORNERS[a] != _CORNERS[b]) == 1]


@dataclass(frozen=True)
class Region:
    """A piece's box, the half-space ``n . x <= d`` that halves it (if any), and its hull."""

    lo: Array
    hi: Array
    half: tuple[Array, float] | None
    hull: Mesh | None


def sectors(
    regions: list[Region], holes: tuple[Hole, ...], mesh: Mesh, tol: float, budget: int
) -> list[Region]:
    """Halve the boxes with a hole's axis on an edge by the plane bisecting them there, largest
    hole first, while fewer than ``budget`` pieces (a half's hull lies within the box's hull)."""
    triangles = _triangles(mesh)
    for hole in sorted(holes, key=lambda h: (-h.radius, h.k, *h.point.tolist())):
        out: list[Region] = []
        for n, region in enumerate(regions):
            plane = _bisector(region, hole, tol) if len(out) + len(regions) - n < budget else None
            halves = _halves(region, plane, mesh, triangles, tol) if plane is not None else None
            out += halves if halves is not None else [region]
        regions = out
    return regions


def _triangles(mesh: Mesh) -> tuple[Array, Array]:
    """(m, 3, 3) triangles and (m, 3) unit normals of ``mesh``."""
    tri = mesh.vertices[mesh.faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return tri, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _bisector(region: Region, hole: Hole, tol: float) -> tuple[Array, float] | None:
    """The plane through the hole's axis halving the right angle of the box there, if the axis
    runs along an edge of the (not yet halved) box."""
    k = hole.k
    if region.half is not None or not (
        region.lo[k] < hole.extent[1] - tol and hole.extent[0] + tol < region.hi[k]
    ):
        return None
    normal = np.zeros(3)
    for j, sign in zip((x for x in range(3) if x != k), (1.0, -1.0), strict=True):
        c = float(hole.point[j])
        if abs(c - region.lo[j]) <= tol:
            normal[j] = sign
        elif abs(c - region.hi[j]) <= tol:
            normal[j] = -sign
        else:
            return None
    normal /= math.sqrt(2.0)
    return normal, float(normal @ hole.point)


def _halves(
    region: Region, plane: tuple[Array, float], mesh: Mesh, triangles: tuple[Array, Array], tol: float
) -> list[Region] | None:
    """The two halves of ``region`` on either side of ``plane``; None if one is empty or flat."""
    whole, polygons = box_polygons(*triangles, region.lo, region.hi, tol)
    shapes = [*zip(whole[0], whole[1], strict=True), *polygons]
    out = []
    for sign in (1.0, -1.0):
        half = (sign * plane[0], sign * plane[1])
        points = [_half_polygon(p, n, half, tol) for p, n in shapes]
        corners = _half_corners(mesh, region.lo, region.hi, half, tol)
        hull = make_piece(((0, 0), (0, 0), (0, 0)), np.concatenate([*points, corners])).hull
        if hull is None:
            return None
        out.append(Region(region.lo, region.hi, half, hull))
    return out


def _half_polygon(polygon: Array, normal: Array, half: tuple[Array, float], tol: float) -> Array:
    """The part of a (convex) polygon in the half-space; one in its plane counts only if the part is
    on the half-space's side of it."""
    dist = polygon @ half[0] - half[1]
    if np.all(np.abs(dist) <= tol):
        return polygon if float(normal @ half[0]) > 0 else np.zeros((0, 3))
    clipped = clip_plane(polygon, dist, None, 0.0, tol)
    return clipped if len(clipped) >= 3 and polygon_area(clipped) > tol * tol else np.zeros((0, 3))


def _half_corners(mesh: Mesh, lo: Array, hi: Array, half: tuple[Array, float], tol: float) -> Array:
    """Vertices of the box [lo, hi] cut by the half-space at which the part fills it."""
    corners = lo + _CORNERS * (hi - lo)
    dist = corners @ half[0] - half[1]
    vertices = [corners[dist <= tol]]
    for a, b in _EDGES:
        if (dist[a] < -tol and dist[b] > tol) or (dist[a] > tol and dist[b] < -tol):
            vertices.append((corners[a] + dist[a] / (dist[a] - dist[b]) * (corners[b] - corners[a]))[None])
    points = np.concatenate(vertices)
    towards = points.mean(axis=0) - points
    length = np.maximum(np.linalg.norm(towards, axis=1, keepdims=True), 1e-300)
    probes = points + towards / length * np.minimum(1e-3, 0.01 * length)
    return np.asarray(points[inside_mesh(mesh, probes)])
