"""Convex hulls, half-space tests and point-in-mesh tests for the ``fast`` collision pieces.

The hull of a set of points is MuJoCo's qhull (the one the simulation uses), outward wound and
without unused vertices; a hull's faces as half-spaces test which points lie inside it; a ray's
crossing parity tests which points lie inside a closed (possibly concave) mesh.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Array",
    "Mesh",
    "clean_hull",
    "convex_hull",
    "hull_planes",
    "inside_hull",
    "inside_mesh",
    "tolerance",
    "volume",
]

Array = NDArray[np.float64]

_RAY = np.array([0.3141592653589793, 0.5772156649015329, 0.7548776662466927])
"""Direction of the point-in-mesh rays: along no axis-aligned feature."""


class Mesh(NamedTuple):
    """Indexed triangle mesh: (n, 3) vertices and (m, 3) outward-wound faces."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]


def volume(mesh: Mesh) -> float:
    """Signed volume of a closed mesh (divergence theorem), in the mesh's units cubed."""
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def tolerance(mesh: Mesh) -> float:
    """Length tolerance (mm): a ten-millionth of the part's size, at least 1e-6 mm."""
    span = mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)
    return max(1e-6, 1e-7 * float(np.linalg.norm(span)))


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


def clean_hull(points: Array) -> Mesh | None:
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


def hull_planes(hull: Mesh) -> Array:
    """(f, 4) outward unit normals and offsets of a hull's faces: inside is ``n . x - d <= 0``."""
    a, b, c = (hull.vertices[hull.faces[:, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    length = np.linalg.norm(n, axis=1)
    keep = length > 0  # qhull may leave a sliver face
    n = n[keep] / length[keep, None]
    return np.column_stack([n, np.einsum("ij,ij->i", n, a[keep])])


def inside_hull(planes: Array, points: Array, margin: float) -> NDArray[np.bool_]:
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
