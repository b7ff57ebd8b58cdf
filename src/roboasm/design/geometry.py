"""Exact geometry on OCP shapes: mass properties, contacts and coaxial cylinder fits.

Shapes here are in millimetres, already placed in the assembly frame; results are converted to
metres at the boundary (:class:`~roboasm.design.raw.RawGeometry`, :class:`CylinderFit`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.raw import RawGeometry

__all__ = [
    "CONTACT_TOLERANCE_MM",
    "MAX_FIT_CLEARANCE_MM",
    "Bore",
    "CylinderFit",
    "CylindricalFace",
    "boxes_overlap",
    "common_volume",
    "cylindrical_faces",
    "find_bores",
    "find_cylinder_fits",
    "place",
    "shape_bbox",
    "shape_props",
    "to_mm",
]

CONTACT_TOLERANCE_MM = 0.1
"""Two parts closer than this touch (the Fusion 360 Gallery contact tolerance)."""

MAX_FIT_CLEARANCE_MM = 0.5
"""A cylinder in a coaxial bore with at most this radial clearance forms a cylindrical joint."""

_AXIS_DOT = 0.9999
_AXIS_OFFSET_MM = 0.05


@dataclass(frozen=True)
class CylinderFit:
    """Shape ``pin`` sits coaxially in a bore of shape ``bore`` (m); axis is a unit vector."""

    pin: int
    bore: int
    axis: NDArray[np.float64]
    origin: NDArray[np.float64]
    clearance: float


def to_mm(m: NDArray[np.float64]) -> NDArray[np.float64]:
    """A 4x4 placement in metres with its translation in millimetres (what :func:`place` takes)."""
    out = m.copy()
    out[:3, 3] *= 1e3
    return out


def place(shape: Any, matrix_mm: NDArray[np.float64]) -> Any:
    """Return ``shape`` moved by the 4x4 ``matrix_mm`` (translation in mm)."""
    from OCP.gp import gp_Trsf
    from OCP.TopLoc import TopLoc_Location

    trsf = gp_Trsf()
    r = matrix_mm[:3, :3]
    trsf.SetValues(*r[0], matrix_mm[0, 3], *r[1], matrix_mm[1, 3], *r[2], matrix_mm[2, 3])
    return shape.Moved(TopLoc_Location(trsf))


def shape_bbox(shape: Any, gap: float = 0.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Tight axis-aligned box (mm) of ``shape``, enlarged by ``gap``."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    lo, hi = box.CornerMin(), box.CornerMax()
    return np.array([lo.X(), lo.Y(), lo.Z()]) - gap, np.array([hi.X(), hi.Y(), hi.Z()]) + gap


def shape_props(shape: Any) -> RawGeometry:
    """Exact volume, centre of mass and bounding box of ``shape`` (mm in, m out)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    c = props.CentreOfMass()
    lo, hi = shape_bbox(shape)
    com = np.array([c.X(), c.Y(), c.Z()]) * 1e-3
    return RawGeometry(props.Mass() * 1e-9, com, lo * 1e-3, hi * 1e-3)


def common_volume(a: Any, b: Any) -> float:
    """Volume (mm^3) shared by two solids."""
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Common
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(BRepAlgoAPI_Common(a, b).Shape(), props)
    return float(props.Mass())


def boxes_overlap(a: tuple[NDArray[np.float64], ...], b: tuple[NDArray[np.float64], ...]) -> bool:
    """True if two (lo, hi) boxes overlap or touch."""
    return bool(np.all(a[0] <= b[1]) and np.all(b[0] <= a[1]))


@dataclass(frozen=True)
class CylindricalFace:
    """A cylindrical face (mm): axis, a point on it, radius, ``outward`` (material inside: a pin,
    not a bore), axial span from ``point`` and angular sweep (rad)."""

    axis: NDArray[np.float64]
    point: NDArray[np.float64]
    radius: float
    outward: bool
    span: tuple[float, float]
    sweep: float = 2 * math.pi


def cylindrical_faces(shape: Any) -> list[CylindricalFace]:
    """Cylindrical faces of ``shape``: axis, point, radius, ``outward`` (material inside: a pin, not a
    bore), axial span and sweep (mm, rad)."""
    return _cylinders(shape)


def _cylinders(shape: Any) -> list[CylindricalFace]:
    """Cylindrical faces of ``shape``: axis, radius, material side and axial span (mm)."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    found = []
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        surface = BRepAdaptor_Surface(face)
        if surface.GetType() == GeomAbs_SurfaceType.GeomAbs_Cylinder:
            found.append(_cylinder_of(face, surface.Cylinder(), face.Orientation() == TopAbs_REVERSED))
        explorer.Next()
    return found


def _cylinder_of(face: Any, cyl: Any, reversed_face: bool) -> CylindricalFace:
    ax3 = cyl.Position()
    d, o = ax3.Direction(), ax3.Location()
    axis = np.array([d.X(), d.Y(), d.Z()])
    point = np.array([o.X(), o.Y(), o.Z()])
    outward = reversed_face != ax3.Direct()
    from OCP.BRepTools import BRepTools

    u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
    return CylindricalFace(axis, point, cyl.Radius(), outward, (float(v0), float(v1)), float(u1 - u0))


def find_cylinder_fits(
    shapes: Sequence[Any],
    pairs: Sequence[tuple[int, int]],
    max_clearance_mm: float = MAX_FIT_CLEARANCE_MM,
    given: Sequence[list[CylindricalFace] | None] | None = None,
) -> list[CylinderFit]:
    """Pin-in-bore fits among ``pairs``: coaxial, radial clearance 0..max, overlapping spans;
    ``given``: per shape, its cylinders where they were found another way (a mesh's, fitted),
    placed as the shape is."""
    cyls = {i: _given_or_found(shapes, given, i) for pair in pairs for i in pair}
    fits = []
    for i, j in pairs:
        for pin, bore in ((i, j), (j, i)):
            fit = _best_fit(cyls[pin], cyls[bore], max_clearance_mm)
            if fit is not None:
                fits.append(CylinderFit(pin, bore, *fit))
    return fits


def _best_fit(
    pins: list[CylindricalFace], bores: list[CylindricalFace], max_clearance: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], float] | None:
    best = None
    for p, b in itertools.product(pins, bores):
        if not p.outward or b.outward or abs(float(p.axis @ b.axis)) < _AXIS_DOT:
            continue
        clearance = b.radius - p.radius
        offset = b.point - p.point
        off_axis = float(np.linalg.norm(offset - (offset @ p.axis) * p.axis))
        if not (-1e-6 <= clearance <= max_clearance) or off_axis > _AXIS_OFFSET_MM:
            continue
        sign, shift = float(np.sign(p.axis @ b.axis)), float(offset @ p.axis)
        b_span = sorted((sign * b.span[0] + shift, sign * b.span[1] + shift))
        lo, hi = max(p.span[0], b_span[0]), min(p.span[1], b_span[1])
        if hi - lo <= 1e-6 or (best is not None and clearance >= best[2] * 1e3):
            continue
        axis = _canonical_axis(p.axis)
        best = (axis, (p.point + p.axis * (lo + hi) / 2) * 1e-3, max(clearance, 0.0) * 1e-3)
    return best


def _canonical_axis(axis: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit axis with its largest component positive (axes have no sign)."""
    a = np.where(np.abs(axis) < 1e-12, 0.0, axis)
    a = a / np.linalg.norm(a)
    return np.asarray(a if a[np.argmax(np.abs(a))] > 0 else -a, dtype=float)


@dataclass(frozen=True)
class Bore:
    """A full concave cylinder of a shape (m): axis, centre of its span, diameter, depth."""

    axis: NDArray[np.float64]
    center: NDArray[np.float64]
    diameter: float
    depth: float


def _given_or_found(
    shapes: Sequence[Any], given: Sequence[list[CylindricalFace] | None] | None, i: int
) -> list[CylindricalFace]:
    own = given[i] if given is not None else None
    return own if own is not None else _cylinders(shapes[i])


def find_bores(shape: Any, given: list[CylindricalFace] | None = None) -> list[Bore]:
    """Round holes of ``shape``: concave cylindrical faces (merged where split) closing 360
    degrees; ``given``: its cylinders where they were found another way."""
    groups: list[list[CylindricalFace]] = []
    for cyl in (c for c in (given if given is not None else _cylinders(shape)) if not c.outward):
        group = next((g for g in groups if _same_bore(g[0], cyl)), None)
        if group is None:
            groups.append([cyl])
        else:
            group.append(cyl)
    return [_bore(g) for g in groups if sum(c.sweep for c in g) >= 2 * math.pi - 1e-6]


def _same_bore(a: CylindricalFace, b: CylindricalFace) -> bool:
    offset = b.point - a.point
    off_axis = float(np.linalg.norm(offset - (offset @ a.axis) * a.axis))
    return abs(a.radius - b.radius) < 1e-6 and abs(float(a.axis @ b.axis)) > _AXIS_DOT and off_axis < 1e-6


def _bore(group: list[CylindricalFace]) -> Bore:
    ref = group[0]
    ts = [
        float((c.point - ref.point) @ ref.axis) + np.sign(float(c.axis @ ref.axis)) * v
        for c in group
        for v in c.span
    ]
    lo, hi = min(ts), max(ts)
    center = (ref.point + ref.axis * (lo + hi) / 2) * 1e-3
    return Bore(_canonical_axis(ref.axis), center, 2 * ref.radius * 1e-3, (hi - lo) * 1e-3)
