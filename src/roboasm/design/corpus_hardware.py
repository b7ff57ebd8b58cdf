"""Standard hardware for the corpus generators: dimension tables and shapes, in the part's own frame.

Sizes come from the standards named at each table (ISO metric fasteners, ISO 15 bearings, DIN 705
collars, ISO 2341 clevis pins, ISO 7379 shoulder screws) or from common vendor catalogues (hex
standoffs). Every builder returns a new shape object, so each product gets its own (XCAF keeps one
product per shape object). Screws are modelled with their origin on the bearing face of the head
and the shank along local +z; threads are plain cylinders, tapped holes plain bores.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from random import Random
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.generators import GeneratedDesign, Vec, _Writer
from roboasm.design.step_writer import box, cut, cylinder, fuse, hex_prism

__all__ = [
    "BEARINGS",
    "CLEVIS_PINS",
    "COLLARS",
    "FREE_FIT",
    "METRIC",
    "PRESS_FIT",
    "SHOULDER_SCREWS",
    "SLIDE_FIT",
    "TAP_FIT",
    "Bearing",
    "ClevisPin",
    "Collar",
    "Expected",
    "Metric",
    "ShoulderScrew",
    "bar",
    "bearing",
    "button_head_screw",
    "clevis_pin",
    "collar",
    "cone",
    "countersink",
    "dowel",
    "flat_head_screw",
    "frame",
    "gear_outline",
    "hex_head_screw",
    "hex_nut",
    "moved",
    "polygon_prism",
    "push_cap",
    "ring",
    "seeded",
    "set_screw",
    "shoulder_screw",
    "single",
    "socket_head_screw",
    "stadium",
    "standoff",
    "washer",
]

PRESS_FIT = 0.02
"""Radial clearance (mm) of a press fit: dowels in their holes, bearings in their seats."""
SLIDE_FIT = 0.05
"""Radial clearance (mm) of a sliding or turning fit, and of a thread in its (plain) tapped hole."""
TAP_FIT = SLIDE_FIT
"""Tapped holes are modelled as plain bores this much larger than the thread (mm, radial)."""
FREE_FIT = 0.3
"""Radial clearance (mm) of a part that only passes through a hole (no contact: over 0.1 mm)."""


@dataclass(frozen=True)
class Metric:
    """One ISO metric thread size and the standard parts made for it (mm)."""

    size: str
    d: float
    shcs: tuple[float, float, float, float]
    """ISO 4762 socket head cap screw: head diameter dk, head height k, socket s, socket depth t."""
    bhcs: tuple[float, float, float, float]
    """ISO 7380-1 button head: dk, k, socket s, socket depth t."""
    fhcs: tuple[float, float, float, float]
    """ISO 10642 countersunk (90 degree) head: dk (theoretical), k, socket s, socket depth t."""
    set_socket: tuple[float, float]
    """ISO 4026 socket set screw: socket s, socket depth t."""
    hex_head: tuple[float, float]
    """ISO 4017 hex head: across flats s, head height k."""
    nut: tuple[float, float]
    """ISO 4032 hex nut: across flats s, height m."""
    washer: tuple[float, float, float]
    """ISO 7089 plain washer: inner d1, outer d2, thickness h."""
    hole: float
    """ISO 273 medium clearance hole diameter."""


METRIC: dict[str, Metric] = {
    "M3": Metric(
        "M3", 3.0, (5.5, 3.0, 2.5, 1.3), (5.7, 1.65, 2.0, 1.04), (6.72, 1.86, 2.0, 1.1),
        (1.5, 1.2), (5.5, 2.0), (5.5, 2.4), (3.2, 7.0, 0.5), 3.4,
    ),
    "M4": Metric(
        "M4", 4.0, (7.0, 4.0, 3.0, 2.0), (7.6, 2.2, 2.5, 1.3), (8.96, 2.48, 2.5, 1.5),
        (2.0, 1.5), (7.0, 2.8), (7.0, 3.2), (4.3, 9.0, 0.8), 4.5,
    ),
    "M5": Metric(
        "M5", 5.0, (8.5, 5.0, 4.0, 2.5), (9.5, 2.75, 3.0, 1.56), (11.2, 3.1, 3.0, 1.9),
        (2.5, 2.0), (8.0, 3.5), (8.0, 4.7), (5.3, 10.0, 1.0), 5.5,
    ),
    "M6": Metric(
        "M6", 6.0, (10.0, 6.0, 5.0, 3.0), (10.5, 3.3, 4.0, 2.08), (13.44, 3.72, 4.0, 2.2),
        (3.0, 2.0), (10.0, 4.0), (10.0, 5.2), (6.4, 12.0, 1.6), 6.6,
    ),
    "M8": Metric(
        "M8", 8.0, (13.0, 8.0, 6.0, 4.0), (14.0, 4.4, 5.0, 2.6), (17.92, 4.96, 5.0, 3.0),
        (4.0, 3.0), (13.0, 5.3), (13.0, 6.8), (8.4, 16.0, 1.6), 9.0,
    ),
}  # fmt: skip
"""Size -> dimensions, from the ISO standards named on each field of :class:`Metric`."""


@dataclass(frozen=True)
class Bearing:
    """A deep-groove ball bearing, ISO 15 boundary dimensions (mm): bore d, outside D, width B."""

    code: str
    d: float
    outer: float
    width: float


BEARINGS = {
    "608": Bearing("608", 8.0, 22.0, 7.0),
    "625": Bearing("625", 5.0, 16.0, 5.0),
    "626": Bearing("626", 6.0, 19.0, 6.0),
    "688": Bearing("688", 8.0, 16.0, 5.0),
    "6000": Bearing("6000", 10.0, 26.0, 8.0),
}
"""ISO 15 (dimension series 0 and 8) bearings by designation; ``ZZ`` adds two shields, no size."""


@dataclass(frozen=True)
class Collar:
    """DIN 705 form A set collar (mm): bore d, outside D, width b, radial set screw size."""

    d: float
    outer: float
    width: float
    screw: str


COLLARS = {
    6.0: Collar(6.0, 12.0, 8.0, "M4"),
    8.0: Collar(8.0, 16.0, 8.0, "M5"),
    10.0: Collar(10.0, 20.0, 10.0, "M6"),
    12.0: Collar(12.0, 22.0, 12.0, "M6"),
}
"""DIN 705 form A by bore, outside diameter and width as in generators.py's table."""


@dataclass(frozen=True)
class ClevisPin:
    """ISO 2341 form B clevis pin head (mm): pin d, head diameter dk, head height k."""

    d: float
    head_d: float
    head_k: float


CLEVIS_PINS = {
    4.0: ClevisPin(4.0, 6.0, 1.0),
    5.0: ClevisPin(5.0, 8.0, 1.6),
    6.0: ClevisPin(6.0, 10.0, 2.0),
    8.0: ClevisPin(8.0, 14.0, 3.0),
}
"""ISO 2341 head dimensions by pin diameter."""


@dataclass(frozen=True)
class ShoulderScrew:
    """ISO 7379 socket head shoulder screw (mm): shoulder d1, thread, head dk, k, socket s, thread l."""

    d1: float
    thread: str
    head_d: float
    head_k: float
    socket: float
    thread_len: float


SHOULDER_SCREWS = {
    6.0: ShoulderScrew(6.0, "M5", 10.0, 4.5, 3.0, 9.75),
    8.0: ShoulderScrew(8.0, "M6", 13.0, 5.5, 4.0, 11.25),
}
"""ISO 7379 by shoulder diameter."""


@dataclass
class Expected:
    """What a generator expects the extractor to find, filled in as it places parts."""

    hosts: dict[str, str] = field(default_factory=dict)
    fits: set[tuple[str, str]] = field(default_factory=set)
    directions: dict[str, Vec] = field(default_factory=dict)

    def add(
        self, part: str, host: str, direction: Vec | None = None, fits: Iterable[tuple[str, str]] = ()
    ) -> str:
        """Record that ``part`` goes onto or into ``host`` (along ``direction``); return ``part``."""
        self.hosts[part] = host
        self.fits.update(fits)
        if direction is not None:
            self.directions[part] = direction
        return part

    def finish(self, out: _Writer, path: Path) -> GeneratedDesign:
        """Write ``out`` to ``path`` with these expectations."""
        return out.finish(path, self.hosts, self.fits, self.directions)


def seeded(kind: str, seed: int) -> Random:
    """The random source of ``kind`` at ``seed``: small seeds of different kinds, and seeds next
    to each other, draw unrelated sequences (``Random(1)`` and ``Random(2)`` start alike)."""
    return Random(f"roboasm-corpus:{kind}:{seed}")


def single(out: _Writer, name: str, shape: Any, pose: NDArray[np.float64]) -> str:
    """Place a one-off part: its product and its instance both called ``name``."""
    return out.place(out.product(name, shape), pose, name)


# --- placement -----------------------------------------------------------------------------


def frame(
    origin: Sequence[float], z: Sequence[float] = (0, 0, 1), x: Sequence[float] | None = None
) -> NDArray[np.float64]:
    """4x4 pose whose local z axis points along ``z`` (and local x along ``x``) at ``origin``."""
    zz = np.asarray(z, dtype=float)
    zz = zz / np.linalg.norm(zz)
    if x is None:
        x = (1.0, 0.0, 0.0) if abs(zz[0]) < 0.9 else (0.0, 1.0, 0.0)
    xx = np.asarray(x, dtype=float)
    xx = xx - (xx @ zz) * zz
    xx = xx / np.linalg.norm(xx)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = xx, np.cross(zz, xx), zz, origin
    return m


# --- simple solids -------------------------------------------------------------------------


def cone(r_bottom: float, r_top: float, height: float, z0: float = 0.0) -> Any:
    """Solid cone frustum about z from ``z0`` (radius ``r_bottom``) up ``height`` (``r_top``)."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCone
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    return BRepPrimAPI_MakeCone(gp_Ax2(gp_Pnt(0, 0, z0), gp_Dir(0, 0, 1)), r_bottom, r_top, height).Shape()


def ring(r_in: float, r_out: float, height: float, z0: float = 0.0) -> Any:
    """Annulus about z from ``z0`` up ``height``."""
    return cut(cylinder(r_out, height, (0, 0, z0)), cylinder(r_in, height, (0, 0, z0)))


def stadium(length: float, width: float, thick: float) -> Any:
    """Flat bar with round ends centred on (0, 0) and (length, 0), z 0..thick."""
    return fuse(
        box((0, -width / 2, 0), (length, width / 2, thick)),
        cylinder(width / 2, thick),
        cylinder(width / 2, thick, (length, 0, 0)),
    )


def bar(length: float, width: float, thick: float, hole_r: float) -> Any:
    """A :func:`stadium` link with a through hole at each end centre."""
    body = stadium(length, width, thick)
    return cut(body, cylinder(hole_r, thick), cylinder(hole_r, thick, (length, 0, 0)))


def countersink(m: Metric, top: float, at: Sequence[float]) -> Any:
    """The 90 degree countersink for ``m``'s flat head, its rim on plane z = ``top`` at (x, y)."""
    dk, k, _, _ = m.fhcs
    return moved(cone(m.d / 2, dk / 2, k, top - k), (at[0], at[1], 0.0))


def moved(shape: Any, offset: Sequence[float]) -> Any:
    """A copy of ``shape`` translated by ``offset`` (mm): to model a part in its own frame."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.gp import gp_Trsf, gp_Vec

    trsf = gp_Trsf()
    trsf.SetTranslation(gp_Vec(*offset))
    return BRepBuilderAPI_Transform(shape, trsf, True).Shape()


def _socketed(head: Any, s: float, depth: float, z_end: float) -> Any:
    """``head`` with a hex socket of ``s`` across flats cut ``depth`` deep from its end plane
    z = ``z_end`` towards +z (heads lie below the origin, the shank above)."""
    return cut(head, hex_prism(s, depth, z0=z_end))


# --- fasteners ------------------------------------------------------------------------------


def socket_head_screw(m: Metric, length: float) -> Any:
    """ISO 4762: cylindrical head below the origin with a hex socket in its end, shank up +z."""
    dk, k, s, t = m.shcs
    head = _socketed(cylinder(dk / 2, k, (0, 0, -k)), s, t, -k)
    return fuse(head, cylinder(m.d / 2, length))


def button_head_screw(m: Metric, length: float) -> Any:
    """ISO 7380-1: a low domed head (modelled as a cone frustum) with a hex socket, shank up +z."""
    dk, k, s, t = m.bhcs
    head = _socketed(cone(0.55 * dk / 2, dk / 2, k, -k), s, t, -k)
    return fuse(head, cylinder(m.d / 2, length))


def flat_head_screw(m: Metric, length: float) -> Any:
    """ISO 10642: 90 degree countersunk head, its top face at z = 0 with a hex socket; ``length``
    (overall, as the standard counts it) along +z."""
    dk, k, s, t = m.fhcs
    head = cut(cone(dk / 2, m.d / 2, k), hex_prism(s, t))
    return fuse(head, cylinder(m.d / 2, length - k, (0, 0, k)))


def hex_head_screw(m: Metric, length: float) -> Any:
    """ISO 4017: hex head below the origin, shank up +z."""
    s, k = m.hex_head
    return fuse(hex_prism(s, k, z0=-k), cylinder(m.d / 2, length))


def set_screw(m: Metric, length: float) -> Any:
    """ISO 4026 flat-point socket set screw, from z = 0 (socket end) up ``length``."""
    s, t = m.set_socket
    return cut(cylinder(m.d / 2, length), hex_prism(s, t))


def shoulder_screw(sc: ShoulderScrew, shoulder_len: float) -> Any:
    """ISO 7379: socket head below the origin, shoulder ``shoulder_len`` up +z, then the thread."""
    thread_d = METRIC[sc.thread].d
    head = _socketed(
        cylinder(sc.head_d / 2, sc.head_k, (0, 0, -sc.head_k)), sc.socket, sc.head_k / 2, -sc.head_k
    )
    shoulder = cylinder(sc.d1 / 2, shoulder_len)
    return fuse(head, shoulder, cylinder(thread_d / 2, sc.thread_len, (0, 0, shoulder_len)))


def hex_nut(m: Metric) -> Any:
    """ISO 4032 nut from z = 0 up its height, a plain bore for the thread."""
    s, h = m.nut
    return cut(hex_prism(s, h), cylinder(m.d / 2 + TAP_FIT, h))


def washer(m: Metric) -> Any:
    """ISO 7089 washer from z = 0 up its thickness."""
    d1, d2, h = m.washer
    return ring(d1 / 2, d2 / 2, h)


def dowel(d: float, length: float) -> Any:
    """ISO 8734 dowel pin (plain cylinder) from z = 0 up ``length``."""
    return cylinder(d / 2, length)


def clevis_pin(p: ClevisPin, length: float) -> Any:
    """ISO 2341 form B pin: head below the origin, pin ``length`` up +z."""
    return fuse(cylinder(p.head_d / 2, p.head_k, (0, 0, -p.head_k)), cylinder(p.d / 2, length))


def push_cap(d: float, outer: float, length: float, depth: float) -> Any:
    """Push-on cap: a cylinder from z = 0 up ``length`` with a blind bore ``depth`` deep at z = 0."""
    return cut(cylinder(outer / 2, length), cylinder(d / 2 + PRESS_FIT, depth))


def bearing(b: Bearing) -> Any:
    """A ball bearing as one ring (rings, balls and shields fused), from z = 0 up its width."""
    return ring(b.d / 2 + PRESS_FIT, b.outer / 2, b.width)


def collar(c: Collar, wall_hole: bool = True) -> Any:
    """DIN 705 collar from z = 0 up its width, a radial tapped hole along local +x at mid-width."""
    body = ring(c.d / 2 + SLIDE_FIT, c.outer / 2, c.width)
    if not wall_hole:
        return body
    r = METRIC[c.screw].d / 2 + TAP_FIT
    return cut(body, cylinder(r, c.outer / 2, (0, 0, c.width / 2), (1, 0, 0)))


def standoff(af: float, length: float, m: Metric, stud: float, bore: float) -> Any:
    """Male-female hex standoff: hex body z 0..length, stud ``stud`` long below, tapped bore on top."""
    body = cut(hex_prism(af, length), cylinder(m.d / 2 + TAP_FIT, bore, (0, 0, length - bore)))
    return fuse(body, cylinder(m.d / 2, stud, (0, 0, -stud)))


def polygon_prism(points: Sequence[tuple[float, float]], height: float) -> Any:
    """Prism of a closed polygon in the xy plane, z 0..height."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Pnt, gp_Vec

    poly = BRepBuilderAPI_MakePolygon()
    for x, y in points:
        poly.Add(gp_Pnt(x, y, 0))
    poly.Close()
    face = BRepBuilderAPI_MakeFace(poly.Wire()).Face()
    return BRepPrimAPI_MakePrism(face, gp_Vec(0, 0, height)).Shape()


def gear_outline(module: float, teeth: int, phase: float = 0.0) -> list[tuple[float, float]]:
    """A spur gear's outline with straight-flanked teeth (20 degree flanks, ISO 53 proportions:
    addendum 1 m, dedendum 1.25 m), thinned for backlash; a tooth centred on angle ``phase``."""
    r = module * teeth / 2
    ra, rf = r + module, r - 1.25 * module
    half_p = math.pi / teeth  # half the angular pitch
    tip = 0.32 * half_p  # half-angle of a tooth at its tip
    root = 0.62 * half_p  # ... and at its root
    out: list[tuple[float, float]] = []
    for k in range(teeth):
        c = phase + 2 * k * half_p
        for radius, angle in ((rf, c - root), (ra, c - tip), (ra, c + tip), (rf, c + root)):
            out.append((radius * math.cos(angle), radius * math.sin(angle)))
    return out
