"""What the ``fast`` collision profile cuts along: the concave features of a part (OCP shape, mm).

A concave planar face (a pocket floor, the inside of an L) gives its plane as a cut, if its normal
is a frame axis, and void samples just in front of it; a concave cylinder (a hole, a bore) whose
axis is a frame axis gives the two planes through that axis as cuts, and void samples on and around
the axis. A cylinder whose axis is not a frame axis makes the features not :attr:`Features.aligned`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from roboasm.design.pieces_hulls import Array, Mesh, tolerance

__all__ = ["VOID_DEPTH", "Features", "Hole", "features"]

VOID_DEPTH = 0.2
"""Distance (mm) in front of a concave planar face of the void samples that no merge may cover."""

_HOLE_ANGLES = 8  # void samples per full turn of a hole, at half its radius and on its axis
_HOLE_HEIGHTS = (0.1, 0.5, 0.9)  # ... and at these fractions of its length
_AXIS_COS = 1.0 - 1e-9  # a direction this close to a frame axis is that axis
_CUT_MERGE_MM = 1e-3  # cut planes closer than this are one plane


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


def features(shape: Any, mesh: Mesh) -> Features:
    """Cut planes and void samples of ``shape`` (an OCP shape, mm) whose mesh is ``mesh``."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType

    found = _Found(mesh, tolerance(mesh))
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
    if float(normal @ (point - _foot(origin, axis, point))) >= 0:
        return None  # the material is inside the cylinder: a pin, an outer surface
    ends = np.array([_foot(origin, axis, _point_normal(face, surface, u0, v)[0]) for v in (v0, v1)])
    on_axis, around = _hole_samples(face, surface, origin, axis)
    return axis, ends, float(surface.Cylinder().Radius()), on_axis, around


def _hole_samples(face: Any, surface: Any, origin: Array, axis: Array) -> tuple[Array, Array]:
    """Samples of a cylindrical face's hole: on its axis at :data:`_HOLE_HEIGHTS` of its length,
    and at half the radius around the axis at each height (:data:`_HOLE_ANGLES` per full turn)."""
    u0, u1 = surface.FirstUParameter(), surface.LastUParameter()
    v0, v1 = surface.FirstVParameter(), surface.LastVParameter()
    turns = max(2, math.ceil(_HOLE_ANGLES * (u1 - u0) / (2 * math.pi)))
    on_axis, around = [], []
    for f in _HOLE_HEIGHTS:
        v = v0 + f * (v1 - v0)
        centre = _foot(origin, axis, _point_normal(face, surface, u0, v)[0])
        on_axis.append(centre)
        for i in range(turns):
            rim, _ = _point_normal(face, surface, u0 + (i + 0.5) * (u1 - u0) / turns, v)
            around.append(centre + 0.5 * (rim - centre))
    return np.array(on_axis), np.array(around)


def _foot(origin: Array, axis: Array, point: Array) -> Array:
    """The foot of ``point`` on the line through ``origin`` along the unit ``axis``."""
    return np.asarray(origin + axis * float((point - origin) @ axis))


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
