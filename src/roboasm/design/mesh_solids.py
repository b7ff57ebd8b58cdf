"""A part given only as a triangle mesh, made into what extraction reads from a B-rep.

* The solid: the triangles made a closed shell and solid (OCP), then coplanar triangles
  merged into one face each (``ShapeUpgrade_UnifySameDomain``): a box becomes six faces, and the
  contact and disassembly checks cost what they cost on the CAD part (a 4-part plate: 21 s with
  every triangle a face, 1.6 s merged).
* The cylinders: a faceted cylinder has no cylindrical face, so it is found on the mesh. Its
  facets' normals are all perpendicular to its axis, and the edges between them run along it.
  The triangles joined across such edges, and across flat ones, form one group per cylinder. A
  circle fitted to the group's vertices, projected along the axis, gives the axis line and the
  radius; the normals give the material side.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.geometry import CylindricalFace

__all__ = ["mesh_cylinders", "placed_cylinders", "solid_from_mesh"]

_CREASE_DOT = 0.9999
"""Two triangles are coplanar (one facet) when their normals agree this closely; below, their edge
is a crease."""
_ALONG_DOT = 0.9999
"""A crease runs along an axis when its direction agrees with the axis this closely."""
_MIN_FACETS = 9
"""A cylinder has at least nine facets around: a coarser one cannot be told from the hexagonal and
octagonal prisms parts really are (nuts, bolt heads), whose corners lie on a circle too."""
_ROUND_TOLERANCE = 0.02
"""Vertices within 2 % of the radius of the fitted circle are on the cylinder (a facet's chord
midpoint lies 1 - cos(pi / n) inside: 1.9 % at 16 facets)."""


def solid_from_mesh(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> Any:
    """An OCP solid (mm) of a closed triangle mesh (mm, welded), coplanar triangles merged into
    faces. The shell is built from the mesh's own topology (one OCP edge per mesh edge, shared by
    its two triangles), so nothing needs sewing."""
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeSolid, BRepBuilderAPI_MakeWire
    from OCP.ShapeUpgrade import ShapeUpgrade_UnifySameDomain
    from OCP.TopoDS import TopoDS_Shell

    edge = _Edges(vertices)
    shell, builder = TopoDS_Shell(), BRep_Builder()
    builder.MakeShell(shell)
    for a, b, c in faces.tolist():
        wire = BRepBuilderAPI_MakeWire(edge(a, b), edge(b, c), edge(c, a)).Wire()
        builder.Add(shell, BRepBuilderAPI_MakeFace(wire, True).Face())
    unify = ShapeUpgrade_UnifySameDomain(BRepBuilderAPI_MakeSolid(shell).Solid(), True, True, False)
    unify.Build()
    return unify.Shape()


class _Edges:
    """OCP edges between mesh vertices, each made once and handed out in the direction asked."""

    def __init__(self, vertices: NDArray[np.float64]) -> None:
        from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
        from OCP.gp import gp_Pnt

        self.vertices = [BRepBuilderAPI_MakeVertex(gp_Pnt(*p)).Vertex() for p in vertices.tolist()]
        self.made: dict[tuple[int, int], Any] = {}

    def __call__(self, a: int, b: int) -> Any:
        from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
        from OCP.TopoDS import TopoDS

        key = (min(a, b), max(a, b))
        if key not in self.made:
            self.made[key] = BRepBuilderAPI_MakeEdge(self.vertices[key[0]], self.vertices[key[1]]).Edge()
        return self.made[key] if a < b else TopoDS.Edge(self.made[key].Reversed())


def mesh_cylinders(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> list[CylindricalFace]:
    """The faceted cylinders of a closed triangle mesh (mm, its own frame)."""
    normals = _normals(vertices, faces)
    edges, pairs = _shared_edges(faces)
    facet = _facets(pairs, normals, len(faces))
    size = float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))
    found = []
    for axis, members in _strips(vertices, normals, edges, pairs, facet):
        cyl = _fit(vertices, faces, normals, axis, members)
        if cyl is not None and cyl.radius <= size / 2:  # a part's face lies within the part
            found.append(cyl)
    return found


def placed_cylinders(
    cylinders: Sequence[CylindricalFace] | None, matrix_mm: NDArray[np.float64]
) -> list[CylindricalFace] | None:
    """``cylinders`` moved by the 4 x 4 ``matrix_mm`` (translation in mm)."""
    if cylinders is None:
        return None
    r, t = matrix_mm[:3, :3], matrix_mm[:3, 3]
    return [
        CylindricalFace(r @ c.axis, r @ c.point + t, c.radius, c.outward, c.span, c.sweep) for c in cylinders
    ]


def _normals(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> NDArray[np.float64]:
    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return np.asarray(n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300), dtype=np.float64)


def _shared_edges(faces: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Each edge two triangles share (vertex pair) and those two triangles."""
    ends = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    owner = np.tile(np.arange(len(faces)), 3)
    order = np.lexsort((ends[:, 1], ends[:, 0]))
    ends, owner = ends[order], owner[order]
    same = np.all(ends[1:] == ends[:-1], axis=1)
    return ends[:-1][same], np.stack([owner[:-1][same], owner[1:][same]], axis=1)


def _facets(pairs: NDArray[np.int64], normals: NDArray[np.float64], count: int) -> NDArray[np.int64]:
    """Per triangle, its facet: the coplanar triangles joined across flat edges."""
    flat = np.einsum("ij,ij->i", normals[pairs[:, 0]], normals[pairs[:, 1]]) > _CREASE_DOT
    return _labels(pairs[flat], count)


def _labels(links: NDArray[np.int64], count: int) -> NDArray[np.int64]:
    """Connected-component label of each of ``count`` nodes joined by ``links`` (union-find)."""
    parent = list(range(count))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in links.tolist():
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[ra] = rb
    return np.array([root(i) for i in range(count)], dtype=np.int64)


def _strips(
    vertices: NDArray[np.float64],
    normals: NDArray[np.float64],
    edges: NDArray[np.int64],
    pairs: NDArray[np.int64],
    facet: NDArray[np.int64],
) -> list[tuple[NDArray[np.float64], set[int]]]:
    """Triangles of the facets joined across creases along one axis, by axis, where the creases
    are enough to go round a cylinder."""
    direction = vertices[edges[:, 1]] - vertices[edges[:, 0]]
    direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-300)
    crease = facet[pairs[:, 0]] != facet[pairs[:, 1]]
    for side in (0, 1):
        crease &= np.abs(np.einsum("ij,ij->i", direction, normals[pairs[:, side]])) < 1 - _ALONG_DOT
    out = []
    for axis, on in _axes(direction, crease):
        ids, local = np.unique(facet[pairs[on]], return_inverse=True)
        local = local.reshape(-1, 2)
        labels = _labels(local, len(ids))
        for label in np.unique(labels):
            if int(np.count_nonzero(labels[local[:, 0]] == label)) >= _MIN_FACETS - 1:
                group = ids[labels == label]
                out.append((axis, {int(t) for t in np.flatnonzero(np.isin(facet, group))}))
    return out


def _axes(
    direction: NDArray[np.float64], crease: NDArray[np.bool_]
) -> list[tuple[NDArray[np.float64], NDArray[np.bool_]]]:
    """The distinct directions (up to sign) of creases, each with the creases along it, where
    there are enough of them to go round a cylinder."""
    left, out = crease.copy(), []
    while left.any():
        d = direction[int(np.flatnonzero(left)[0])]
        d = d if d[np.argmax(np.abs(d))] > 0 else -d
        on = left & (np.abs(direction @ d) > _ALONG_DOT)
        left &= ~on
        if int(np.count_nonzero(on)) >= _MIN_FACETS - 1:
            out.append((d, on))
    return out


def _fit(
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    normals: NDArray[np.float64],
    axis: NDArray[np.float64],
    members: set[int],
) -> CylindricalFace | None:
    """The cylinder through a group's vertices (a least-squares circle across the axis), or None
    where they are not round (a prism's faces)."""
    tris = np.array(sorted(members))
    side = np.abs(normals[tris] @ axis) < 1 - _ALONG_DOT
    tris = tris[side]
    points = vertices[np.unique(faces[tris])]
    u = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    xy = np.stack([points @ u, points @ v], axis=1)
    a = np.column_stack([2 * xy, np.ones(len(xy))])
    (cx, cy, k), *_ = np.linalg.lstsq(a, (xy**2).sum(axis=1), rcond=None)
    radius = math.sqrt(max(k + cx * cx + cy * cy, 0.0))
    rho = np.linalg.norm(xy - [cx, cy], axis=1)
    if radius <= 0 or np.max(np.abs(rho - radius)) > _ROUND_TOLERANCE * radius:
        return None
    centre = cx * u + cy * v
    radial = vertices[faces[tris]].mean(axis=1) - centre
    radial -= np.outer(radial @ axis, axis)
    outward = float(np.einsum("ij,ij->i", radial, normals[tris]).sum()) > 0
    angles = np.sort(np.arctan2(xy[:, 1] - cy, xy[:, 0] - cx))
    gaps = np.diff(np.append(angles, angles[0] + 2 * math.pi))
    sweep = 2 * math.pi if gaps.max() < 2 * math.pi / _MIN_FACETS + 1e-9 else 2 * math.pi - float(gaps.max())
    along = points @ axis
    return CylindricalFace(axis, centre, radius, outward, (float(along.min()), float(along.max())), sweep)
