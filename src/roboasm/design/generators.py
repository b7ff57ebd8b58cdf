"""Seeded generators of small, realistic STEP assemblies, for tests of ``roboasm init``.

Three kinds, each written by ``write_<kind>(path, seed)``:

- :func:`write_dowel_plate`: a base plate, 2-4 ISO 8734 dowel pins pressed into blind holes and a
  top plate located on them (a round hole on the first pin, a slot on the second, clearance
  pockets on the others, as a fixture designer would do it).
- :func:`write_bracket_screws`: a base plate, an angle bracket on it, and two ISO 4017 hex-head
  screws, each with an ISO 7089 washer under its head, through the bracket into tapped holes
  (modelled as plain bores with 0.05 mm radial clearance).
- :func:`write_shaft_wheels`: a shaft-support block, a shaft through its bore, a wheel on each
  shaft end and an ISO 4032 nut or DIN 705 collar outside each wheel.

Geometry is clean for the extractor: parts touch face to face or sit in coaxial bores with
0.02-0.3 mm radial clearance, nothing interpenetrates, and every part comes off along a straight
line (+z, or along its axis). Every part is modelled in its own frame and placed by a
non-identity location; the base part itself is placed off the origin (seeded), so the file's
root frame differs from the assembly frame. Dimensions in millimetres. The seed varies the
sizes, the counts (dowel pins) and the kinds (nut or collar) a little; names are CAD-style
(``Dowel-Pin-ISO8734-6x20-1``) with ``-k`` suffixes on repeated instances.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from random import Random
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.step_writer import (
    StepAssemblyWriter,
    box,
    cut,
    cylinder,
    fuse,
    hex_prism,
    rotation,
    transform,
)

__all__ = [
    "GENERATORS",
    "GeneratedDesign",
    "write_bracket_screws",
    "write_dowel_plate",
    "write_shaft_wheels",
]

Vec = tuple[float, float, float]
DOWN: Vec = (0.0, 0.0, -1.0)


@dataclass(frozen=True)
class GeneratedDesign:
    """What a generator wrote and what the extractor should find in it.

    Names are part (instance) names; directions are unit insertion directions in the assembly
    frame (the base part's own frame), given only where the geometry leaves one choice.
    """

    path: Path
    parts: tuple[str, ...]
    """Part names in tree order."""
    base: str
    """The base part (the heaviest one)."""
    hosts: Mapping[str, str]
    """Part name -> name of the part it is assembled onto or into (every part but the base)."""
    fits: frozenset[tuple[str, str]]
    """(pin, bore) name pairs that form cylindrical joints."""
    directions: Mapping[str, Vec] = field(default_factory=dict)

    @property
    def part_count(self) -> int:
        """Expected number of parts."""
        return len(self.parts)


class _Writer:
    """A flat STEP assembly under a seeded file placement of the whole design frame."""

    def __init__(self, name: str, rng: Random) -> None:
        self.w = StepAssemblyWriter(name)
        self.frame = _file_placement(rng)
        self.names: list[str] = []

    def product(self, name: str, shape: Any) -> Any:
        """A product (one per distinct shape)."""
        return self.w.product(name, shape)

    def place(self, product: Any, pose: NDArray[np.float64], name: str) -> str:
        """Instance ``product`` at ``pose`` (design frame) under the root; return ``name``."""
        self.w.instance(self.w.root, product, self.frame @ pose, name)
        self.names.append(name)
        return name

    def finish(
        self,
        path: Path,
        hosts: dict[str, str],
        fits: set[tuple[str, str]],
        directions: dict[str, Vec],
    ) -> GeneratedDesign:
        """Write the file; the base is the one part without a host."""
        self.w.write(path)
        base = next(n for n in self.names if n not in hosts)
        return GeneratedDesign(path, tuple(self.names), base, hosts, frozenset(fits), directions)


def _file_placement(rng: Random) -> NDArray[np.float64]:
    """Where the design frame sits in the file: shifted, turned about z, sometimes y-up."""
    turn = rotation((0, 0, 1), rng.choice((0, 30, 90, 135, 200)))
    if rng.random() < 0.5:
        turn = rotation((1, 0, 0), 90) @ turn
    offset = (rng.randint(-8, 8) * 10.0, rng.randint(-8, 8) * 10.0, rng.randint(0, 5) * 10.0)
    return transform(offset, turn)


def _mm(x: float) -> str:
    """A dimension for a name: ``6`` or ``6.5``."""
    return f"{x:g}"


# --- dowel pins between two plates ---------------------------------------------------------

_DOWELS = ((5.0, 16.0), (6.0, 20.0), (8.0, 24.0))  # ISO 8734 d x l
_PRESS_FIT = 0.02  # radial clearance of the pins in the base plate
_SLIDE_FIT = 0.05  # in the top plate's round hole and slot width
_FREE_FIT = 0.3  # the top plate's clearance pockets over extra pins
_POCKET_GAP = 0.5  # pin end to pocket bottom


@dataclass(frozen=True)
class _DowelSpec:
    """Seeded dimensions of a dowel-pin fixture (mm)."""

    d: float
    length: float
    pins: int
    base: tuple[float, float, float]
    top: tuple[float, float, float]
    engage: float

    @property
    def protrude(self) -> float:
        """Pin length standing above the base plate."""
        return self.length - self.engage

    def pin_xy(self) -> list[tuple[float, float]]:
        """Pin positions: first two along one edge (round hole, slot), the others opposite."""
        inset = max(10.0, 1.5 * self.d)
        x, y = self.top[0] / 2 - inset, self.top[1] / 2 - inset
        return [(-x, -y), (x, -y), (x, y), (-x, y)][: self.pins]


def _dowel_spec(rng: Random) -> _DowelSpec:
    d, length = rng.choice(_DOWELS)
    bx, by = rng.choice(((120.0, 80.0), (140.0, 90.0), (100.0, 80.0)))
    engage = length / 2
    bt = max(12.0, engage + 4)
    tt = float(math.ceil(length - engage + _POCKET_GAP + 4))
    return _DowelSpec(d, length, rng.randint(2, 4), (bx, by, bt), (bx - 40, by - 20, tt), engage)


def _dowel_base(s: _DowelSpec) -> Any:
    """Base plate centred on its origin, top face at z = thickness, blind pin holes."""
    bx, by, bt = s.base
    plate = box((-bx / 2, -by / 2, 0), (bx / 2, by / 2, bt))
    r = s.d / 2 + _PRESS_FIT
    return cut(plate, *(cylinder(r, s.engage, (x, y, bt - s.engage)) for x, y in s.pin_xy()))


def _dowel_top(s: _DowelSpec) -> Any:
    """Top plate centred on its origin: blind round hole, slot and clearance pockets from below."""
    tx, ty, tt = s.top
    plate = box((-tx / 2, -ty / 2, 0), (tx / 2, ty / 2, tt))
    depth, r = s.protrude + _POCKET_GAP, s.d / 2 + _SLIDE_FIT
    (x1, y1), (x2, y2), *extra = s.pin_xy()
    slot = [cylinder(r, depth, (x2 + dx, y2, 0)) for dx in (-1.0, 1.0)]
    slot.append(box((x2 - 1.0, y2 - r, 0), (x2 + 1.0, y2 + r, depth)))
    free = [cylinder(s.d / 2 + _FREE_FIT, depth, (x, y, 0)) for x, y in extra]
    return cut(plate, cylinder(r, depth, (x1, y1, 0)), *slot, *free)


def write_dowel_plate(path: Path, seed: int = 0) -> GeneratedDesign:
    """A base plate, 2-4 dowel pins in it and a top plate located on them; write to ``path``."""
    rng = Random(seed)
    s = _dowel_spec(rng)
    out = _Writer(f"Dowel-Fixture-{seed:03d}", rng)
    dims = "x".join(_mm(v) for v in s.base)
    base = out.place(out.product(f"Base-Plate-{dims}", _dowel_base(s)), np.eye(4), f"Base-Plate-{dims}")
    pin_name = f"Dowel-Pin-ISO8734-{_mm(s.d)}x{_mm(s.length)}"
    pin = out.product(pin_name, cylinder(s.d / 2, s.length))
    pins = [
        out.place(pin, transform((x, y, s.base[2] - s.engage)), f"{pin_name}-{k + 1}")
        for k, (x, y) in enumerate(s.pin_xy())
    ]
    top_name = "Top-Plate-" + "x".join(_mm(v) for v in s.top)
    top = out.place(out.product(top_name, _dowel_top(s)), transform((0, 0, s.base[2])), top_name)
    hosts = {p: base for p in pins} | {top: pins[0]}
    fits = {(p, base) for p in pins} | {(pins[0], top)}
    return out.finish(path, hosts, fits, dict.fromkeys([*pins, top], DOWN))


# --- angle bracket screwed to a plate -----------------------------------------------------


@dataclass(frozen=True)
class _Screw:
    """ISO 4017 screw, ISO 7089 washer and ISO 273 medium clearance hole (mm)."""

    size: str
    d: float
    head_af: float
    head_k: float
    washer_d1: float
    washer_d2: float
    washer_h: float
    clearance_hole: float


_SCREWS = (
    _Screw("M5", 5.0, 8.0, 3.5, 5.3, 10.0, 1.0, 5.5),
    _Screw("M6", 6.0, 10.0, 4.0, 6.4, 12.0, 1.6, 6.6),
    _Screw("M8", 8.0, 13.0, 5.3, 8.4, 16.0, 1.6, 9.0),
)
_BRACKETS = ((30.0, 30.0, 3.0, 30.0), (40.0, 40.0, 4.0, 40.0), (50.0, 50.0, 5.0, 50.0))  # a, b, t, width
_SCREW_LENGTHS = (10.0, 12.0, 16.0, 20.0, 25.0, 30.0)
_TAP_FIT = 0.05  # radial clearance of the shank in the (plain) tapped hole
_TAP_EXTRA = 2.0  # tapped hole deeper than the screw reaches
_RECESS = 1.0  # depth of the plate's pocket that locates the bracket
_RECESS_GAP = 0.05  # the pocket's clearance around the bracket's foot


@dataclass(frozen=True)
class _BracketSpec:
    """Seeded dimensions of the bracket design (mm)."""

    screw: _Screw
    bracket: tuple[float, float, float, float]
    plate: tuple[float, float, float]
    length: float
    x0: float

    @property
    def engage(self) -> float:
        """Screw length below the pocket floor."""
        return self.length - self.screw.washer_h - self.bracket[2]

    @property
    def floor(self) -> float:
        """Height of the pocket floor the bracket stands on."""
        return self.plate[2] - _RECESS

    def screw_xy(self) -> list[tuple[float, float]]:
        """Screw positions in the plate frame: mid free flange, a quarter width off the centre."""
        a, _, t, width = self.bracket
        return [(self.x0 + t + (a - t) / 2, sy * width / 4) for sy in (-1.0, 1.0)]


def _bracket_spec(rng: Random) -> _BracketSpec:
    k = rng.randrange(len(_BRACKETS))
    screw, bracket = _SCREWS[k], _BRACKETS[k]
    needed = screw.washer_h + bracket[2] + 1.5 * screw.d
    length = next(v for v in _SCREW_LENGTHS if v >= needed)
    engage = length - screw.washer_h - bracket[2]
    bx, by = rng.choice(((120.0, 80.0), (140.0, 100.0), (100.0, 80.0)))
    x0 = -bracket[0] / 2 + rng.choice((-10.0, 0.0, 10.0))
    plate = (bx, by, float(math.ceil(_RECESS + engage + _TAP_EXTRA + 3)))
    return _BracketSpec(screw, bracket, plate, length, x0)


def _screw_plate(s: _BracketSpec) -> Any:
    """Base plate centred on its origin: a pocket locating the bracket, two blind tapped holes in
    its floor and four corner mounting holes."""
    bx, by, pt = s.plate
    a, _, _, width = s.bracket
    plate = box((-bx / 2, -by / 2, 0), (bx / 2, by / 2, pt))
    g = _RECESS_GAP
    pocket = box((s.x0 - g, -width / 2 - g, s.floor), (s.x0 + a + g, width / 2 + g, pt))
    depth = s.engage + _TAP_EXTRA
    taps = [cylinder(s.screw.d / 2 + _TAP_FIT, depth, (x, y, s.floor - depth)) for x, y in s.screw_xy()]
    mounts = [
        cylinder(3.3, pt, (sx * (bx / 2 - 8), sy * (by / 2 - 8), 0)) for sx in (-1, 1) for sy in (-1, 1)
    ]
    return cut(plate, pocket, *taps, *mounts)


def _angle_bracket(s: _BracketSpec) -> Any:
    """L bracket with its outer corner at the origin: flange along +x, leg up +z, width along y."""
    a, b, t, width = s.bracket
    body = fuse(box((0, -width / 2, 0), (a, width / 2, t)), box((0, -width / 2, 0), (t, width / 2, b)))
    r = s.screw.clearance_hole / 2
    flange = [cylinder(r, t, (x - s.x0, y, 0)) for x, y in s.screw_xy()]
    leg = [cylinder(r, t, (0, y, t + (b - t) / 2), (1, 0, 0)) for _, y in s.screw_xy()]
    return cut(body, *flange, *leg)


def _hex_screw(sc: _Screw, length: float) -> Any:
    """Hex-head screw, origin on the under-head face, shank along local +z."""
    return fuse(hex_prism(sc.head_af, sc.head_k, z0=-sc.head_k), cylinder(sc.d / 2, length))


def write_bracket_screws(path: Path, seed: int = 0) -> GeneratedDesign:
    """A base plate, an angle bracket and two screws with washers; write to ``path``."""
    rng = Random(seed)
    s = _bracket_spec(rng)
    a, b, t, _ = s.bracket
    out = _Writer(f"Bracket-Mount-{seed:03d}", rng)
    plate_name = "Base-Plate-" + "x".join(_mm(v) for v in s.plate)
    plate = out.place(out.product(plate_name, _screw_plate(s)), np.eye(4), plate_name)
    br_name = f"Angle-Bracket-{_mm(a)}x{_mm(b)}x{_mm(t)}"
    bracket = out.place(out.product(br_name, _angle_bracket(s)), transform((s.x0, 0, s.floor)), br_name)
    hosts, fits = {bracket: plate}, set()
    for washer, screw in _screw_sets(out, s):
        hosts |= {washer: bracket, screw: plate}
        fits |= {(screw, plate), (screw, washer)}
    return out.finish(path, hosts, fits, dict.fromkeys(hosts, DOWN))


def _screw_sets(out: _Writer, s: _BracketSpec) -> list[tuple[str, str]]:
    """Place a washer on the bracket and a screw (head up) on it at each hole; their names."""
    sc = s.screw
    washer = out.product(
        f"Washer-ISO7089-{sc.size}",
        cut(cylinder(sc.washer_d2 / 2, sc.washer_h), cylinder(sc.washer_d1 / 2, sc.washer_h)),
    )
    screw_name = f"Hex-Head-Screw-ISO4017-{sc.size}x{_mm(s.length)}"
    screw = out.product(screw_name, _hex_screw(sc, s.length))
    z, flip = s.floor + s.bracket[2], rotation((1, 0, 0), 180)
    return [
        (
            out.place(washer, transform((x, y, z)), f"Washer-ISO7089-{sc.size}-{k + 1}"),
            out.place(screw, transform((x, y, z + sc.washer_h), flip), f"{screw_name}-{k + 1}"),
        )
        for k, (x, y) in enumerate(s.screw_xy())
    ]


# --- shaft with wheels in a support block -------------------------------------------------

_SHAFTS = {  # d: (ISO 4032 nut across flats, height), (DIN 705 collar diameter, width)
    8.0: ((13.0, 6.8), (16.0, 8.0)),
    10.0: ((16.0, 8.4), (20.0, 10.0)),
    12.0: ((18.0, 10.8), (22.0, 12.0)),
}
_WHEELS = ((50.0, 16.0), (60.0, 20.0), (70.0, 20.0))
_SHAFT_FIT = 0.025  # radial clearance in the block and the wheels
_END_FIT = 0.05  # in the nuts and collars
_HUB_H = 2.0  # the wheel's hub stands proud of its inner face, against the block


@dataclass(frozen=True)
class _ShaftSpec:
    """Seeded dimensions of the shaft design (mm)."""

    d: float
    wheel: tuple[float, float]
    block: tuple[float, float, float]
    axis_z: float
    collar: bool
    end: tuple[float, float]
    length: float

    @property
    def hub_r(self) -> float:
        """Radius of the wheel's hub."""
        return self.d / 2 + 5


def _shaft_spec(rng: Random) -> _ShaftSpec:
    d = rng.choice(sorted(_SHAFTS))
    wheel = rng.choice(_WHEELS)
    collar = rng.random() < 0.5
    end = _SHAFTS[d][1 if collar else 0]
    bl = rng.choice((40.0, 50.0, 60.0))
    axis_z = wheel[0] / 2 + 5
    block = (bl, 4 * d, axis_z + max(15.0, d + 8))
    needed = bl + 2 * (_HUB_H + wheel[1] + end[1]) + 3
    return _ShaftSpec(d, wheel, block, axis_z, collar, end, 5.0 * math.ceil(needed / 5))


def _support_block(s: _ShaftSpec) -> Any:
    """Pillow block, bore along x at ``axis_z``, a footing with two mounting holes (origin below)."""
    bl, bw, bh = s.block
    foot = box((-bl / 2, -bw / 2 - 15, 0), (bl / 2, bw / 2 + 15, 12))
    body = fuse(foot, box((-bl / 2, -bw / 2, 0), (bl / 2, bw / 2, bh)))
    bore = cylinder(s.d / 2 + _SHAFT_FIT, bl, (-bl / 2, 0, s.axis_z), (1, 0, 0))
    holes = [cylinder(4.5, 12, (0, sy * (bw / 2 + 7.5), 0)) for sy in (-1, 1)]
    return cut(body, bore, *holes)


def _wheel(s: _ShaftSpec) -> Any:
    """Wheel with a hub on its inner face (local z 0 .. hub), the rim beyond, a bore along z."""
    dia, width = s.wheel
    body = fuse(cylinder(s.hub_r, _HUB_H), cylinder(dia / 2, width, (0, 0, _HUB_H)))
    return cut(body, cylinder(s.d / 2 + _SHAFT_FIT, _HUB_H + width))


def _shaft_end(s: _ShaftSpec) -> tuple[str, Any]:
    """The nut (plain bore for the thread) or set collar (with its radial set-screw hole)."""
    size, height = s.end
    r = s.d / 2 + _END_FIT
    if s.collar:
        ring = cut(cylinder(size / 2, height), cylinder(r, height))
        return f"Shaft-Collar-DIN705-{_mm(s.d)}", cut(
            ring, cylinder(2.0, size / 2, (0, 0, height / 2), (1, 0, 0))
        )
    return f"Hex-Nut-ISO4032-M{_mm(s.d)}", cut(hex_prism(size, height), cylinder(r, height))


def _outward(side: float) -> NDArray[np.float64]:
    """Rotation taking local +z to design +x (side +1) or -x (side -1)."""
    return rotation((0, 1, 0), 90 * side)


def write_shaft_wheels(path: Path, seed: int = 0) -> GeneratedDesign:
    """A support block, a shaft through it, a wheel and a nut or collar on each end."""
    rng = Random(seed)
    s = _shaft_spec(rng)
    out = _Writer(f"Wheel-Axle-Unit-{seed:03d}", rng)
    block = out.place(out.product("Shaft-Support-Block", _support_block(s)), np.eye(4), "Shaft-Support-Block")
    shaft_name = f"Drive-Shaft-{_mm(s.d)}x{_mm(s.length)}"
    shaft_pose = transform((-s.length / 2, 0, s.axis_z), _outward(1))
    shaft = out.place(out.product(shaft_name, cylinder(s.d / 2, s.length)), shaft_pose, shaft_name)
    hosts, fits, directions = {shaft: block}, {(shaft, block)}, {}
    for name, side in _wheel_ends(out, s):
        hosts[name] = shaft
        fits.add((shaft, name))
        directions[name] = (-side, 0.0, 0.0)
    return out.finish(path, hosts, fits, directions)


def _wheel_ends(out: _Writer, s: _ShaftSpec) -> list[tuple[str, float]]:
    """Place a wheel, then its nut or collar, on each shaft end; (name, side) of each."""
    wheel_name = f"Wheel-{_mm(s.wheel[0])}x{_mm(s.wheel[1])}"
    wheel = out.product(wheel_name, _wheel(s))
    end_name, end_shape = _shaft_end(s)
    end = out.product(end_name, end_shape)
    face = s.block[0] / 2
    placed = []
    for k, side in enumerate((1.0, -1.0)):
        for product, name, at in ((wheel, wheel_name, face), (end, end_name, face + _HUB_H + s.wheel[1])):
            pose = transform((side * at, 0, s.axis_z), _outward(side))
            placed.append((out.place(product, pose, f"{name}-{k + 1}"), side))
    return placed


GENERATORS: dict[str, Callable[[Path, int], GeneratedDesign]] = {
    "dowel_plate": write_dowel_plate,
    "bracket_screws": write_bracket_screws,
    "shaft_wheels": write_shaft_wheels,
}
"""Kind -> generator."""
