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
"""

from __future__ import annotations

import heapq
import logging
import math
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import product
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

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

MERGE_TOLERANCE = 1e-3
"""Two boxes merge if the hull of their union exceeds their two hulls by at most this fraction."""

VOID_DEPTH = 0.2
"""Distance (mm) in front of a concave planar face of the void samples that no merge may cover."""

_HOLE_ANGLES = 8  # void samples per full turn of a hole, at half its radius and on its axis
_HOLE_HEIGHTS = (0.1, 0.5, 0.9)  # ... and at these fractions of its length
_AXIS_COS = 1.0 - 1e-9  # a direction this close to a frame axis is that axis
_CUT_MERGE_MM = 1e-3  # cut planes closer than this are one plane

Array = NDArray[np.float64]
Box = tuple[tuple[int, int], tuple[int, int], tuple[int, int]]


class Mesh(NamedTuple):
    """Indexed triangle mesh: (n, 3) vertices and (m, 3) outward-wound faces."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]


class Hole(NamedTuple):
    """A concave cylinder (a hole, a bore) whose axis is the frame axis ``k``."""

    point: Array
    """A point on the axis (mm)."""
    k: int
    radius: float
    extent: tuple[float, float]
    """Where it starts and ends along axis ``k`` (mm)."""


@dataclass(frozen=True)
class Features:
    """What the cutting needs from a part (mm, part frame)."""

    cuts: tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]
    """Per frame axis, the sorted coordinates of the cut planes strictly inside the part's bounds."""
    axes: Array
    """(k, 3) points on the axes of the concave cylinders (holes, bores), along their length."""
    voids: Array
    """(k, 3) points in the holes (on and around their axes) and just in front of concave faces."""
    aligned: bool
    """True if every concave cylinder's axis is a frame axis (so the cuts keep every hole open)."""
    holes: tuple[Hole, ...] = ()
    """The concave cylinders whose axis is a frame axis."""


# --- hulls ------------------------------------------------------------------------------


def volume(mesh: Mesh) -> float:
    """Signed volume of a closed mesh (divergence theorem), in the mesh's units cubed."""
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def convex_hull(points: Array) -> Mesh | None:
    """Convex hull of ``points`` by MuJoCo's qhull, outward wound; None if flat or degenerate."""
    import mujoco

    unique = np.unique(points, axis=0)
    spec = mujoco.MjSpec()
    spec.add_mesh(name="hull", uservert=unique.ravel().tolist())
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="hull")
    try:
        model = spec.compile()
    except ValueError:
        return None
    if model.mesh_vertnum[0] != len(unique):  # faces index our points only if none were merged
        raise RuntimeError("MuJoCo changed the vertex list of a convex hull")
    return _compact(unique, np.asarray(model.mesh_face, dtype=np.int64))


def _clean_hull(points: Array) -> Mesh | None:
    """:func:`convex_hull` without the zero-area faces qhull leaves where points are collinear on a
    hull edge: the middle point of each such face is dropped and the hull taken again."""
    hull = convex_hull(points)
    while hull is not None:
        tri = hull.vertices[hull.faces]
        area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        flat = area <= 1e-9 * float(np.ptp(hull.vertices, axis=0).max()) ** 2
        if not flat.any():
            break
        opposite = np.stack([np.linalg.norm(tri[flat, i - 1] - tri[flat, i - 2], axis=1) for i in range(3)])
        middle = hull.faces[flat][np.arange(int(flat.sum())), np.argmax(opposite, axis=0)]
        hull = convex_hull(np.delete(hull.vertices, np.unique(middle), axis=0))
    return hull


def _compact(vertices: Array, faces: NDArray[np.int64]) -> Mesh:
    """Drop vertices no face uses (interior points of a hull)."""
    used, inverse = np.unique(faces, return_inverse=True)
    return Mesh(vertices[used], inverse.reshape(faces.shape))


def _planes(hull: Mesh) -> Array:
    """(f, 4) outward unit normals and offsets of a hull's faces: inside is ``n . x - d <= 0``."""
    a, b, c = (hull.vertices[hull.faces[:, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    length = np.linalg.norm(n, axis=1)
    keep = length > 0  # qhull may leave a sliver face
    n = n[keep] / length[keep, None]
    return np.column_stack([n, np.einsum("ij,ij->i", n, a[keep])])


def _inside_hull(planes: Array, points: Array, margin: float) -> NDArray[np.bool_]:
    """Which ``points`` lie inside the hull by more than ``margin``."""
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    offsets = points @ planes[:, :3].T - planes[:, 3]
    return np.asarray(np.all(offsets < -margin, axis=1))


def inside_mesh(mesh: Mesh, points: Array) -> NDArray[np.bool_]:
    """Which ``points`` are inside the closed ``mesh``: parity of a ray's crossings along a fixed
    direction that no axis-aligned feature lies along (``points`` on the surface may go either way)."""
    d = _RAY / np.linalg.norm(_RAY)
    e1 = np.cross(d, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    basis = np.stack([e1, np.cross(d, e1)])
    tri = mesh.vertices[mesh.faces]
    flat = tri @ basis.T  # (m, 3, 2): the triangles seen along the ray
    lo, hi = flat.min(axis=1), flat.max(axis=1)
    probes = points @ basis.T
    count = np.zeros(len(points), dtype=np.int64)
    for start in range(0, len(points), 256):
        p = probes[start : start + 256]
        hit = np.all((p[:, None, :] >= lo[None]) & (p[:, None, :] <= hi[None]), axis=2)
        rows, cols = np.nonzero(hit)
        crossing = _crosses(flat[cols], tri[cols], p[rows], points[start + rows], d)
        np.add.at(count, start + rows[crossing], 1)
    return np.asarray(count % 2 == 1)


_RAY = np.array([0.3141592653589793, 0.5772156649015329, 0.7548776662466927])


def _crosses(flat: Array, tri: Array, p2: Array, p3: Array, d: Array) -> NDArray[np.bool_]:
    """Per pair, whether the ray from ``p3`` along ``d`` passes through the triangle."""
    a, b, c = flat[:, 0], flat[:, 1], flat[:, 2]
    w0, w1, w2 = (_cross2(b - a, p2 - a), _cross2(c - b, p2 - b), _cross2(a - c, p2 - c))
    within = ((w0 > 0) & (w1 > 0) & (w2 > 0)) | ((w0 < 0) & (w1 < 0) & (w2 < 0))
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ahead = np.einsum("ij,ij->i", normal, tri[:, 0] - p3) * (normal @ d) > 0
    return np.asarray(within & ahead)


def _cross2(u: Array, v: Array) -> Array:
    """z component of the cross product of 2-D vectors."""
    return np.asarray(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


# --- features ---------------------------------------------------------------------------


def features(shape: Any, mesh: Mesh) -> Features:
    """Cut planes and void samples of ``shape`` (an OCP shape, mm) whose mesh is ``mesh``."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType

    found = _Found(mesh, _tolerance(mesh))
    for face in _faces(shape):
        surface = BRepAdaptor_Surface(face, True)
        kind = surface.GetType()
        if kind == GeomAbs_SurfaceType.GeomAbs_Cylinder:
            found.cylinder(face, surface)
        elif kind == GeomAbs_SurfaceType.GeomAbs_Plane:
            found.plane(face, surface)
    return found.result()


class _Found:
    """Cut coordinates and samples collected face by face."""

    def __init__(self, mesh: Mesh, tol: float) -> None:
        self.mesh, self.tol = mesh, tol
        self.cuts: list[list[float]] = [[], [], []]
        self.axes: list[Array] = []
        self.holes: list[Hole] = []
        self.voids: list[Array] = []
        self.aligned = True
        self.sampled: set[tuple[float, ...]] = set()

    def cylinder(self, face: Any, surface: Any) -> None:
        """A concave cylinder: the planes through its axis, samples on and around the axis."""
        hole = _hole(face, surface)
        if hole is None:
            return
        axis, ends, radius, on_axis, around = hole
        k = _frame_axis(axis)
        self.aligned = self.aligned and k is not None
        if k is not None:
            lo, hi = sorted((float(ends[0][k]), float(ends[1][k])))
            self.holes.append(Hole(ends[0], k, radius, (lo, hi)))
            self.cuts = [c + ([] if j == k else [float(ends[0][j])]) for j, c in enumerate(self.cuts)]
        self.axes.append(on_axis)
        self.voids += [on_axis, around]

    def plane(self, face: Any, surface: Any) -> None:
        """A concave planar face (material beyond its plane): the plane, samples in front of it."""
        normal, offset = _face_plane(face, surface)
        if not np.any(self.mesh.vertices @ normal - offset > self.tol):
            return  # a face on the hull
        k = _frame_axis(normal)
        if k is not None:
            self.cuts[k].append(offset / float(normal[k]))
        key = tuple(np.round([*normal, offset], 6).tolist())
        if key not in self.sampled:  # coplanar faces share their samples
            self.sampled.add(key)
            self.voids.append(_plane_samples(self.mesh, normal, offset, self.tol))

    def result(self) -> Features:
        """The features found."""
        lo, hi = self.mesh.vertices.min(axis=0), self.mesh.vertices.max(axis=0)
        x, y, z = (_cluster(c, float(lo[k]), float(hi[k])) for k, c in enumerate(self.cuts))
        return Features((x, y, z), _stack(self.axes), _stack(self.voids), self.aligned, tuple(self.holes))


def _stack(arrays: list[Array]) -> Array:
    """Rows of ``arrays`` as one (k, 3) array."""
    return np.concatenate(arrays) if arrays else np.zeros((0, 3))


def _faces(shape: Any) -> Iterator[Any]:
    """The faces of ``shape`` in explorer order."""
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        yield TopoDS.Face(explorer.Current())
        explorer.Next()


def _tolerance(mesh: Mesh) -> float:
    """Length tolerance (mm): a ten-millionth of the part's size, at least 1e-6 mm."""
    span = mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)
    return max(1e-6, 1e-7 * float(np.linalg.norm(span)))


def _point_normal(face: Any, surface: Any, u: float, v: float) -> tuple[Array, Array]:
    """Point and outward (material) unit normal of ``face`` at parameters (u, v)."""
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TopAbs import TopAbs_REVERSED

    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    surface.D1(u, v, p, du, dv)
    n = np.cross([du.X(), du.Y(), du.Z()], [dv.X(), dv.Y(), dv.Z()])
    if face.Orientation() == TopAbs_REVERSED:
        n = -n
    return np.array([p.X(), p.Y(), p.Z()]), n / np.linalg.norm(n)


def _face_plane(face: Any, surface: Any) -> tuple[Array, float]:
    """Outward unit normal and offset of a planar face."""
    u = (surface.FirstUParameter() + surface.LastUParameter()) / 2
    v = (surface.FirstVParameter() + surface.LastVParameter()) / 2
    point, normal = _point_normal(face, surface, u, v)
    return normal, float(normal @ point)


def _hole(face: Any, surface: Any) -> tuple[Array, Array, float, Array, Array] | None:
    """(axis, its two end points, radius, samples on the axis, samples at half the radius around
    it) of a concave cylindrical face; None if convex."""
    ax = surface.Cylinder().Position()
    origin = np.array([ax.Location().X(), ax.Location().Y(), ax.Location().Z()])
    axis = np.array([ax.Direction().X(), ax.Direction().Y(), ax.Direction().Z()])
    u0, u1 = surface.FirstUParameter(), surface.LastUParameter()
    v0, v1 = surface.FirstVParameter(), surface.LastVParameter()
    point, normal = _point_normal(face, surface, (u0 + u1) / 2, (v0 + v1) / 2)
    foot = origin + axis * float((point - origin) @ axis)
    if float(normal @ (point - foot)) >= 0:
        return None  # the material is inside the cylinder: a pin, an outer surface
    turns = max(2, math.ceil(_HOLE_ANGLES * (u1 - u0) / (2 * math.pi)))
    ends = np.array(
        [origin + axis * float((_point_normal(face, surface, u0, v)[0] - origin) @ axis) for v in (v0, v1)]
    )
    on_axis, around = [], []
    for f in _HOLE_HEIGHTS:
        v = v0 + f * (v1 - v0)
        centre = origin + axis * float((_point_normal(face, surface, u0, v)[0] - origin) @ axis)
        on_axis.append(centre)
        for i in range(turns):
            rim, _ = _point_normal(face, surface, u0 + (i + 0.5) * (u1 - u0) / turns, v)
            around.append(centre + 0.5 * (rim - centre))
    return axis, ends, float(surface.Cylinder().Radius()), np.array(on_axis), np.array(around)


def _frame_axis(direction: Array) -> int | None:
    """Index of the frame axis ``direction`` is parallel to, or None."""
    k = int(np.argmax(np.abs(direction)))
    return k if abs(float(direction[k])) >= _AXIS_COS else None


def _plane_samples(mesh: Mesh, normal: Array, offset: float, tol: float) -> Array:
    """Points :data:`VOID_DEPTH` in front of the centroids of the mesh triangles in a face's plane."""
    tri = mesh.vertices[mesh.faces]
    centroids = tri.mean(axis=1)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    on = (n @ normal >= _AXIS_COS) & (np.abs(centroids @ normal - offset) <= tol)
    return np.asarray(centroids[on] + VOID_DEPTH * normal)


def _cluster(values: list[float], lo: float, hi: float) -> tuple[float, ...]:
    """Sorted distinct cut coordinates strictly inside (lo, hi); near-equal ones count once."""
    out: list[float] = []
    for v in sorted(values):
        if lo + _CUT_MERGE_MM < v < hi - _CUT_MERGE_MM and (not out or v - out[-1] > _CUT_MERGE_MM):
            out.append(v)
    return tuple(out)


# --- cells ------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Piece:
    """A box of grid cells, the part's points inside it, and their hull."""

    box: Box
    points: Array
    hull: Mesh | None
    volume: float


def cut_pieces(mesh: Mesh, feats: Features, cap: int, budget: int) -> list[Mesh]:
    """Convex pieces (hulls, mm) covering ``mesh``, cut along ``feats`` and merged where exact;
    past ``cap`` pieces, neighbours merge regardless (least added volume first). Then, while the
    part has fewer than ``budget`` pieces, the quarters around its holes are halved (largest hole
    first): they reach ``r (1 - cos 22.5°) = 0.08 r`` into a bore instead of ``0.29 r``."""
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    grid = [np.array([lo[k], *feats.cuts[k], hi[k]]) for k in range(3)]
    tol = _tolerance(mesh)
    cells = _cells(mesh, grid, tol)
    voids = _uncovered(feats.voids, cells.values(), grid, tol)
    merged = _merge(cells, grid, voids, tol)
    count = sum(p.hull is not None for p in merged.values())
    if count > cap:
        _log.warning("%d pieces, more than %d: merging over holes and pockets", count, cap)
        merged = _force(merged, grid, cap)
    regions = [_Region(*_bounds(box, grid), None, merged[box].hull) for box in sorted(merged)]
    kept = [r for r in regions if r.hull is not None]
    return [r.hull for r in _sectors(kept, feats.holes, mesh, tol, budget) if r.hull is not None]


def _cells(mesh: Mesh, grid: list[Array], tol: float) -> dict[Box, _Piece]:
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
        cells[box] = _piece(box, points)
    return cells


def _piece(box: Box, points: Array) -> _Piece:
    """A piece of ``points`` (rounded to 1e-7 mm so near-equal points are one)."""
    points = np.unique(np.round(points, 7), axis=0) if len(points) else np.zeros((0, 3))
    hull = _clean_hull(points) if len(points) >= 4 else None
    return _Piece(box, points, hull, volume(hull) if hull is not None else 0.0)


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
    whole, polygons = _box_polygons(tri, normals, lo, hi, tol)
    return np.concatenate([whole[0].reshape(-1, 3), *(p for p, _ in polygons)])


def _box_polygons(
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
        if len(polygon) >= 3 and _area(polygon) > tol * tol:
            polygons.append((polygon, n))
    return (tri[inside], normals[inside]), polygons


def _clip_polygon(polygon: Array, lo: Array, hi: Array, tol: float) -> Array:
    """Sutherland-Hodgman clipping of a convex polygon to the box [lo, hi]."""
    for k in range(3):
        for limit, sign in ((float(lo[k]), -1.0), (float(hi[k]), 1.0)):
            dist = sign * (polygon[:, k] - limit)
            if np.all(dist <= tol):
                continue
            polygon = _clip_plane(polygon, dist, k, limit, tol)
            if len(polygon) < 3:
                return polygon
    return polygon


def _clip_plane(polygon: Array, dist: Array, k: int | None, limit: float, tol: float) -> Array:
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


def _area(polygon: Array) -> float:
    """Area of a planar polygon (3-D)."""
    rel = polygon - polygon[0]
    return float(np.linalg.norm(np.cross(rel[1:-1], rel[2:]).sum(axis=0)) / 2)


def _uncovered(voids: Array, cells: Any, grid: list[Array], tol: float) -> Array:
    """The void samples no cell's hull already covers (those a merge must not cover)."""
    keep = np.ones(len(voids), dtype=bool)
    for cell in cells:
        if cell.hull is None or not keep.any():
            continue
        lo, hi = _bounds(cell.box, grid)
        near = keep & np.all((voids >= lo - tol) & (voids <= hi + tol), axis=1)
        if near.any():
            keep[np.flatnonzero(near)[_inside_hull(_planes(cell.hull), voids[near], tol)]] = False
    return voids[keep]


def _bounds(box: Box, grid: list[Array]) -> tuple[Array, Array]:
    """Corners (mm) of a box of cells."""
    return (
        np.array([grid[k][box[k][0]] for k in range(3)]),
        np.array([grid[k][box[k][1]] for k in range(3)]),
    )


# --- merging ----------------------------------------------------------------------------


def _merge(cells: dict[Box, _Piece], grid: list[Array], voids: Array, tol: float) -> dict[Box, _Piece]:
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


def _force(alive: dict[Box, _Piece], grid: list[Array], cap: int) -> dict[Box, _Piece]:
    """Merge neighbouring boxes, least added volume first, until at most ``cap`` have a hull."""
    alive = dict(alive)
    heap: list[tuple[float, Box, Box, _Piece]] = []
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


def _candidate(a: _Piece, b: _Piece) -> tuple[float, Box, Box, _Piece]:
    """(added volume, boxes, merged piece) of merging ``a`` and ``b``."""
    merged = _piece(_union(a.box, b.box), np.concatenate([a.points, b.points]))
    return merged.volume - a.volume - b.volume, a.box, b.box, merged


def _union(a: Box, b: Box) -> Box:
    """The box spanning boxes ``a`` and ``b``."""
    x, y, z = ((min(a[k][0], b[k][0]), max(a[k][1], b[k][1])) for k in range(3))
    return (x, y, z)


def _neighbours(box: Box, alive: dict[Box, _Piece], forward_only: bool) -> list[tuple[int, Box]]:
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


def _merged(a: _Piece, b: _Piece, grid: list[Array], voids: Array, tol: float) -> _Piece | None:
    """The merge of ``a`` and ``b``, or None if its hull adds volume or covers a void sample."""
    merged = _piece(_union(a.box, b.box), np.concatenate([a.points, b.points]))
    base = a.volume + b.volume
    if merged.volume - base > MERGE_TOLERANCE * base + tol**3:
        return None
    if merged.hull is not None and len(voids):
        lo, hi = _bounds(merged.box, grid)
        near = voids[np.all((voids >= lo - tol) & (voids <= hi + tol), axis=1)]
        if _inside_hull(_planes(merged.hull), near, tol).any():
            return None
    return merged


# --- sectors around holes ---------------------------------------------------------------


@dataclass(frozen=True)
class _Region:
    """A piece's box, the half-space ``n . x <= d`` that halves it (if any), and its hull."""

    lo: Array
    hi: Array
    half: tuple[Array, float] | None
    hull: Mesh | None


def _sectors(
    regions: list[_Region], holes: tuple[Hole, ...], mesh: Mesh, tol: float, budget: int
) -> list[_Region]:
    """Halve the boxes with a hole's axis on an edge by the plane bisecting them there, largest
    hole first, while fewer than ``budget`` pieces (a half's hull lies within the box's hull)."""
    triangles = _triangles(mesh)
    for hole in sorted(holes, key=lambda h: (-h.radius, h.k, *h.point.tolist())):
        out: list[_Region] = []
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


def _bisector(region: _Region, hole: Hole, tol: float) -> tuple[Array, float] | None:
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
    region: _Region, plane: tuple[Array, float], mesh: Mesh, triangles: tuple[Array, Array], tol: float
) -> list[_Region] | None:
    """The two halves of ``region`` on either side of ``plane``; None if one is empty or flat."""
    whole, polygons = _box_polygons(*triangles, region.lo, region.hi, tol)
    shapes = [*zip(whole[0], whole[1], strict=True), *polygons]
    out = []
    for sign in (1.0, -1.0):
        half = (sign * plane[0], sign * plane[1])
        points = [_half_polygon(p, n, half, tol) for p, n in shapes]
        corners = _half_corners(mesh, region.lo, region.hi, half, tol)
        hull = _piece(((0, 0), (0, 0), (0, 0)), np.concatenate([*points, corners])).hull
        if hull is None:
            return None
        out.append(_Region(region.lo, region.hi, half, hull))
    return out


def _half_polygon(polygon: Array, normal: Array, half: tuple[Array, float], tol: float) -> Array:
    """The part of a (convex) polygon in the half-space; one in its plane counts only if the part is
    on the half-space's side of it."""
    dist = polygon @ half[0] - half[1]
    if np.all(np.abs(dist) <= tol):
        return polygon if float(normal @ half[0]) > 0 else np.zeros((0, 3))
    clipped = _clip_plane(polygon, dist, None, 0.0, tol)
    return clipped if len(clipped) >= 3 and _area(clipped) > tol * tol else np.zeros((0, 3))


_CORNERS = np.array(list(product((0, 1), repeat=3)), dtype=np.float64)
_EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if np.sum(_CORNERS[a] != _CORNERS[b]) == 1]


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
