"""A best guess at what a part is from its B-rep, for CAD names that say nothing (``PRT-000123``).

Read off the faces: outer and inner cylinders (their axes and radii), the directions of the flat
faces around the main axis (three at 60 degrees make a hex), the extent of the vertices along and
across that axis. Nuts, washers, spacers, hex bolts, screws, pins, shafts, wheels, plates and
blocks are told apart; anything else stays ``None`` and keeps its name's guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.geometry import cylindrical_faces, shape_props

__all__ = ["ShapeGuess", "guess_from_shape"]

_PARALLEL = 0.999
"""|cos| above which two directions count as the same axis."""


@dataclass(frozen=True)
class ShapeGuess:
    """A part class and a description read off the shape."""

    part_class: str
    description: str


def guess_from_shape(shape: Any) -> ShapeGuess | None:
    """The class and description the geometry of ``shape`` suggests, or ``None``."""
    cyls = cylindrical_faces(shape)
    points, normals = _vertices(shape), _plane_normals(shape)
    outer = [c for c in cyls if c.outward]
    ref = max(outer or [c for c in cyls if not c.outward], key=lambda c: c.radius, default=None)
    if ref is None or (not outer and not _hex(normals, ref.axis)):
        return _boxy(points, shape_props(shape).volume * 1e9)  # m^3 -> mm^3
    return _turned(points, normals, cyls, ref)


def _boxy(points: NDArray[np.float64], volume: float) -> ShapeGuess:
    """A flat box is a plate; a box it fills less than 40 % of (an L or a U) is a bracket."""
    thin, mid, big = sorted(float(v) for v in np.ptp(points, axis=0))
    if thin <= 0.35 * mid:
        return ShapeGuess("plate", "plate")
    return (
        ShapeGuess("bracket", "bracket") if volume < 0.4 * thin * mid * big else ShapeGuess("block", "block")
    )


def _turned(
    points: NDArray[np.float64], normals: list[NDArray[np.float64]], cyls: list[Any], ref: Any
) -> ShapeGuess | None:
    axis = ref.axis / np.linalg.norm(ref.axis)
    along = (points - ref.point) @ axis
    length = float(np.ptp(along)) if len(points) else 0.0
    radial = max(
        [float(np.max(np.linalg.norm(np.cross(points - ref.point, axis), axis=1)))]
        + [c.radius for c in cyls if c.outward]
    )
    bore = any(not c.outward and _coaxial(c, ref) for c in cyls)
    hexed = _hex(normals, axis)
    if not hexed and radial > 1.15 * ref.radius:
        return None  # curved faces, but not a turned part (a casting's boss, a fillet)
    return _classify(2 * radial, length, bore, hexed, _steps(cyls, ref))


def _classify(diameter: float, length: float, bore: bool, hexed: bool, steps: int) -> ShapeGuess:
    if bore:
        if hexed:
            return ShapeGuess("nut", "hex nut")
        if diameter >= 40:
            return ShapeGuess("wheel", "wheel")
        return ShapeGuess("washer", "washer" if length <= 0.35 * diameter else "spacer")
    if hexed:
        return ShapeGuess("bolt", "hex head bolt")
    if length >= 4 * diameter and length > 60:
        return ShapeGuess("shaft", "shaft")
    if steps > 1 and length >= 1.5 * diameter:
        return ShapeGuess("screw", "screw")
    if length >= diameter:
        return ShapeGuess("pin", "pin")
    return ShapeGuess("wheel", "wheel") if diameter >= 30 else ShapeGuess("washer", "disc")


def _coaxial(a: Any, b: Any) -> bool:
    if abs(float(a.axis @ b.axis)) < _PARALLEL:
        return False
    offset = a.point - b.point
    return float(np.linalg.norm(offset - (offset @ b.axis) * b.axis)) < 1e-3


def _steps(cyls: list[Any], ref: Any) -> int:
    """How many different outer radii the part has about its main axis (a head and a shank: 2)."""
    return len({round(c.radius, 2) for c in cyls if c.outward and _coaxial(c, ref)})


def _hex(normals: list[NDArray[np.float64]], axis: NDArray[np.float64]) -> bool:
    """Flat faces around ``axis`` in three directions 60 degrees apart (a hexagon's sides)."""
    side: list[NDArray[np.float64]] = []
    for n in normals:
        if abs(float(n @ axis)) < 1e-3 and not any(abs(float(n @ s)) > _PARALLEL for s in side):
            side.append(n)
    if len(side) != 3:
        return False
    cosines = [abs(float(side[i] @ side[j])) for i in range(3) for j in range(i + 1, 3)]
    return all(abs(c - math.cos(math.pi / 3)) < 1e-2 for c in cosines)


def _vertices(shape: Any) -> NDArray[np.float64]:
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_VERTEX
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    found = []
    explorer = TopExp_Explorer(shape, TopAbs_VERTEX)
    while explorer.More():
        p = BRep_Tool.Pnt_s(TopoDS.Vertex(explorer.Current()))
        found.append((p.X(), p.Y(), p.Z()))
        explorer.Next()
    return np.array(found, dtype=float).reshape(-1, 3)


def _plane_normals(shape: Any) -> list[NDArray[np.float64]]:
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    found = []
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        surface = BRepAdaptor_Surface(TopoDS.Face(explorer.Current()))
        if surface.GetType() == GeomAbs_SurfaceType.GeomAbs_Plane:
            d = surface.Plane().Axis().Direction()
            found.append(np.array([d.X(), d.Y(), d.Z()]))
        explorer.Next()
    return found
