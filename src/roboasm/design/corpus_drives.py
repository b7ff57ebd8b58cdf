"""Corpus kinds with shafts and bearings: a gearbox, a bearing block and a shaft-collar set.

- :func:`write_gearbox`: a housing plate with two 608ZZ bearings pressed in from above, a
  stepped shaft standing in each (its shoulder on the inner ring), a spur gear on each shaft
  meshing with the other (straight-flanked teeth, ISO 53 proportions, backlash in the centre
  distance) and a DIN 705 collar over each gear's hub.
- :func:`write_bearing_block`: a housing block with a 608ZZ pressed into its seat, a cover plate
  over it held by ISO 7380 button head screws, a stepped shaft through the cover into the bearing,
  a DIN 705 collar on the shaft's stub and an ISO 4026 set screw in the collar (radial).
- :func:`write_collar_set`: a base block with a post pressed in and two or three DIN 705
  collars stacked on it with spacers between, each with its radial set screw aimed its own way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from random import Random
from typing import Any

from roboasm.design.corpus_hardware import (
    BEARINGS,
    COLLARS,
    METRIC,
    PRESS_FIT,
    SLIDE_FIT,
    TAP_FIT,
    Collar,
    Expected,
    bearing,
    button_head_screw,
    collar,
    frame,
    gear_outline,
    polygon_prism,
    ring,
    seeded,
    set_screw,
    single,
)
from roboasm.design.generators import DOWN, GeneratedDesign, Vec, _mm, _Writer
from roboasm.design.step_writer import box, cut, cylinder, fuse

__all__ = ["write_bearing_block", "write_collar_set", "write_gearbox"]

_BRG = BEARINGS["608"]  # 8 x 22 x 7, the skateboard bearing
_SHOULDER_D = 12.0  # shaft shoulder: on the inner ring (its face spans r 4..~6.5 of a 608)
_RELIEF_D = 14.0  # bore under the bearing seat: the shaft passes without touching


def _stepped_shaft(lower: float, shoulder: float, upper: float, d: float = _BRG.d) -> Any:
    """Shaft from z = -lower (into the bearing) to z = shoulder + upper; a shoulder z 0..shoulder."""
    return fuse(
        cylinder(d / 2, lower, (0, 0, -lower)),
        cylinder(_SHOULDER_D / 2, shoulder),
        cylinder(d / 2, upper, (0, 0, shoulder)),
    )


def _seated_bores(top: float, xy: list[tuple[float, float]], below: float) -> list[Any]:
    """Bearing seats (flush with ``top``) and the relief bores under them, ``below`` deep."""
    r = _BRG.outer / 2 + PRESS_FIT
    seats = [cylinder(r, _BRG.width, (x, y, top - _BRG.width)) for x, y in xy]
    reliefs = [cylinder(_RELIEF_D / 2, below, (x, y, top - _BRG.width - below)) for x, y in xy]
    return seats + reliefs


# --- gearbox --------------------------------------------------------------------------------

_GEARS = ((1.0, 20, 40), (1.0, 18, 36), (1.5, 16, 28))  # module, pinion teeth, wheel teeth
_BACKLASH = 0.25  # centre distance added, per mm of module: the teeth never touch
_GEAR_W = 8.0  # face width of both gears (about 8 m for m = 1)
_HUB = (16.0, 6.0)  # gear hub diameter, height
_GB_PLATE_T = 16.0  # housing plate: a 7 mm seat and a 9 mm relief below it
_GB_SHOULDER = 3.0  # shaft shoulder height: the gears clear the plate by this
_GB_LOWER = _BRG.width + 4.0  # shaft below its shoulder: through the bearing and 4 mm on
_GB_COLLAR = COLLARS[8.0]  # DIN 705 collar over each 8 mm shaft


@dataclass(frozen=True)
class _GearSpec:
    """Seeded gear pair (module, teeth) and the housing plate's size (mm)."""

    module: float
    teeth: tuple[int, int]
    plate: tuple[float, float]

    @property
    def centre_distance(self) -> float:
        """Pitch radii plus backlash."""
        return self.module * (sum(self.teeth) / 2 + _BACKLASH)

    def shaft_xy(self) -> list[tuple[float, float]]:
        """Shaft positions, the pinion first."""
        a = self.centre_distance
        return [(-a / 2, 0.0), (a / 2, 0.0)]


def _gear_spec(rng: Random, seed: int) -> _GearSpec:
    module, z1, z2 = _GEARS[seed % len(_GEARS)]  # each pair in turn
    a = module * (z1 + z2) / 2
    return _GearSpec(module, (z1, z2), (math.ceil(a + module * z2 / 2 + 30), rng.choice((60.0, 70.0))))


def _housing_plate(s: _GearSpec) -> Any:
    """Housing plate centred on its origin, top at z = 16, two bearing seats and mounting holes."""
    px, py = s.plate
    plate = box((-px / 2, -py / 2, 0), (px / 2, py / 2, _GB_PLATE_T))
    below = _GB_PLATE_T - _BRG.width
    mounts = [
        cylinder(2.75, _GB_PLATE_T, (sx * (px / 2 - 7), sy * (py / 2 - 7), 0))
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    return cut(plate, *_seated_bores(_GB_PLATE_T, s.shaft_xy(), below), *mounts)


def _spur_gear(s: _GearSpec, teeth: int, phase: float) -> Any:
    """Toothed prism z 0..8 with a hub on top and a bore for the 8 mm shaft."""
    body = fuse(
        polygon_prism(gear_outline(s.module, teeth, phase), _GEAR_W),
        cylinder(_HUB[0] / 2, _HUB[1], (0, 0, _GEAR_W)),
    )
    return cut(body, cylinder(_BRG.d / 2 + SLIDE_FIT, _GEAR_W + _HUB[1]))


def write_gearbox(path: Path, seed: int = 0) -> GeneratedDesign:
    """A 9-part spur gear stage: housing plate, 2 bearings, 2 shafts, 2 gears, 2 collars."""
    rng = seeded("gearbox", seed)
    s = _gear_spec(rng, seed)
    out = _Writer(f"Gear-Stage-Assy-{seed:03d}", rng)
    px, py = s.plate
    plate_name = f"HSG-Gearbox-Plate-{_mm(px)}x{_mm(py)}-AL6061-Rev-B"
    plate = single(out, plate_name, _housing_plate(s), frame((0, 0, 0)))
    upper = _GEAR_W + _HUB[1] + _GB_COLLAR.width
    shaft_len = _GB_LOWER + _GB_SHOULDER + upper
    shaft_name = f"AX-8mm-Stepped-SS303-L{_mm(shaft_len)}"
    brg_p = out.product("BRG-608ZZ", bearing(_BRG))
    shaft_p = out.product(shaft_name, _stepped_shaft(_GB_LOWER, _GB_SHOULDER, upper))
    collar_p = out.product("CLR-8mm-DIN705-A-Zn", collar(_GB_COLLAR))
    e = Expected()
    top = _GB_PLATE_T
    for k, ((x, y), teeth) in enumerate(zip(s.shaft_xy(), s.teeth, strict=True)):
        brg = out.place(brg_p, frame((x, y, top - _BRG.width), (0, 0, 1), (1, 0, 0)), f"BRG-608ZZ-{k + 1}")
        shaft = out.place(shaft_p, frame((x, y, top)), f"{shaft_name}-{k + 1}")
        phase = 0.0 if k == 0 else math.pi + math.pi / teeth  # a tooth space faces the pinion's tooth
        gear_name = f"GR-Spur-M{_mm(s.module)}-Z{teeth}-POM"
        gear_pose = frame((x, y, top + _GB_SHOULDER), (0, 0, 1), (1, 0, 0))
        gear = single(out, gear_name, _spur_gear(s, teeth, phase), gear_pose)
        z_collar = top + _GB_SHOULDER + _GEAR_W + _HUB[1]
        clr_pose = frame((x, y, z_collar), (0, 0, 1), (0, 1, 0))
        clr = out.place(collar_p, clr_pose, f"CLR-8mm-DIN705-A-Zn-{k + 1}")
        e.add(brg, plate, DOWN, [(brg, plate)])
        e.add(shaft, brg, DOWN, [(shaft, brg)])
        e.add(gear, shaft, DOWN, [(shaft, gear)])
        e.add(clr, shaft, DOWN, [(shaft, clr)])
    return e.finish(out, path)


# --- bearing block --------------------------------------------------------------------------

_BB_BLOCK = (56.0, 56.0, 22.0)  # housing block x, y, height (a 608 seat, M4 holes at +-14 mm)
_BB_COVER = (40.0, 40.0, 4.0)  # cover plate x, y, thickness
_BB_SCREW = METRIC["M4"]  # cover screws
_BB_SCREW_LEN = 10.0  # ISO 7380 M4 x 10
_BB_LOWER = _BRG.width + 5.0  # shaft below its shoulder: through the bearing and 5 mm on
_BB_STUB = 16.0  # shaft stub above the shoulder: the collar and 8 mm to spare
_BB_COLLAR = COLLARS[8.0]  # DIN 705 collar on the 8 mm stub
_BB_SET_LEN = 5.0  # ISO 4026 M5 x 5: 1 mm proud of the collar's 4 mm wall


def _bb_screw_xy(count: int) -> list[tuple[float, float]]:
    corners = [(14.0, 14.0), (-14.0, -14.0), (-14.0, 14.0), (14.0, -14.0)]
    return corners[:count]


def _bearing_housing(count: int) -> Any:
    """Housing block centred on its origin, top at z = 22: bearing seat, relief bore, tapped holes."""
    bx, by, bh = _BB_BLOCK
    body = box((-bx / 2, -by / 2, 0), (bx / 2, by / 2, bh))
    depth = _BB_SCREW_LEN - _BB_COVER[2] + 2
    r = _BB_SCREW.d / 2 + TAP_FIT
    taps = [cylinder(r, depth, (x, y, bh - depth)) for x, y in _bb_screw_xy(count)]
    return cut(body, *_seated_bores(bh, [(0.0, 0.0)], bh - _BRG.width), *taps)


def _bearing_cover(count: int) -> Any:
    """Cover plate centred on its origin, z 0..4: a hole clearing the shaft's shoulder, screw holes."""
    cx, cy, ct = _BB_COVER
    body = box((-cx / 2, -cy / 2, 0), (cx / 2, cy / 2, ct))
    holes = [cylinder(_BB_SCREW.hole / 2, ct, (x, y, 0)) for x, y in _bb_screw_xy(count)]
    return cut(body, cylinder(_SHOULDER_D / 2 + 1.5, ct), *holes)


def write_bearing_block(path: Path, seed: int = 0) -> GeneratedDesign:
    """Housing, 608ZZ, cover with 2 or 4 BHCS, stepped shaft, collar and its set screw."""
    rng = seeded("bearing_block", seed)
    count = (2, 4)[seed % 2]  # cover screws
    turn = rng.choice((0.0, 90.0, 180.0, 270.0))  # where the collar's set screw points
    out = _Writer(f"Bearing-Block-Assy-{seed:03d}", rng)
    bx, by, bh = _BB_BLOCK
    block_name = f"HSG-Bearing-Block-{_mm(bx)}x{_mm(by)}x{_mm(bh)}-AL6061"
    block = single(out, block_name, _bearing_housing(count), frame((0, 0, 0)))
    brg = single(out, "BRG-608ZZ", bearing(_BRG), frame((0, 0, bh - _BRG.width)))
    cover = single(out, "CVR-Bearing-Cap-40x40x4-AL6061", _bearing_cover(count), frame((0, 0, bh)))
    e = Expected()
    e.add(brg, block, DOWN, [(brg, block)])
    e.add(cover, block, DOWN)
    screw_name = f"BHCS-M4x{_mm(_BB_SCREW_LEN)}-ISO7380-A2"
    screw_p = out.product(screw_name, button_head_screw(_BB_SCREW, _BB_SCREW_LEN))
    for k, (x, y) in enumerate(_bb_screw_xy(count)):
        name = out.place(screw_p, frame((x, y, bh + _BB_COVER[2]), (0, 0, -1)), f"{screw_name}-{k + 1}")
        e.add(name, block, DOWN, [(name, block), (name, cover)])
    shoulder = _BB_COVER[2] + 3
    shaft_len = _BB_LOWER + shoulder + _BB_STUB
    shaft_shape = _stepped_shaft(_BB_LOWER, shoulder, _BB_STUB)
    shaft = single(out, f"AX-8mm-Stepped-SS303-L{_mm(shaft_len)}", shaft_shape, frame((0, 0, bh)))
    e.add(shaft, brg, DOWN, [(shaft, brg)])
    kit = _SetCollar.make(out, _BB_COLLAR, _BB_SET_LEN)
    kit.place(out, (0, 0, bh + shoulder), turn, shaft, e)
    return e.finish(out, path)


def _inward(turn: float) -> Vec:
    """Unit vector towards the axis from a set screw at azimuth ``turn`` (degrees)."""
    a = math.radians(turn)
    return (_clean(-math.cos(a)), _clean(-math.sin(a)), 0.0)


def _clean(v: float) -> float:
    return round(v, 9) + 0.0


@dataclass(frozen=True)
class _SetCollar:
    """The products of a DIN 705 collar and its ISO 4026 set screw, to place in pairs."""

    spec: Collar
    screw_len: float
    products: tuple[Any, Any]
    names: tuple[str, str]

    @classmethod
    def make(cls, out: _Writer, c: Collar, screw_len: float) -> _SetCollar:
        """Add the two products to ``out``."""
        names = (f"CLR-{_mm(c.d)}mm-DIN705-A-Zn", f"SHSS-{c.screw}x{_mm(screw_len)}-ISO4026")
        shapes = (collar(c), set_screw(METRIC[c.screw], screw_len))
        return cls(c, screw_len, (out.product(names[0], shapes[0]), out.product(names[1], shapes[1])), names)

    def place(
        self,
        out: _Writer,
        at: tuple[float, float, float],
        turn: float,
        shaft: str,
        e: Expected,
        *,
        suffix: str = "",
    ) -> None:
        """A collar on ``shaft`` (bottom at ``at``, screw hole at azimuth ``turn``) and its screw."""
        c, a = self.spec, math.radians(turn)
        radial = (math.cos(a), math.sin(a), 0.0)
        clr = out.place(self.products[0], frame(at, (0, 0, 1), radial), self.names[0] + suffix)
        start = c.d / 2 + SLIDE_FIT + self.screw_len
        origin = (at[0] + start * radial[0], at[1] + start * radial[1], at[2] + c.width / 2)
        inward = (-radial[0], -radial[1], 0.0)
        screw = out.place(self.products[1], frame(origin, inward), self.names[1] + suffix)
        e.add(clr, shaft, DOWN, [(shaft, clr)])
        e.add(screw, clr, _inward(turn), [(screw, clr)])


# --- shaft collar set -----------------------------------------------------------------------

_CS_BASE = (70.0, 70.0, 20.0)  # base block x, y, height
_CS_POST_D = 10.0  # 10 mm ground post
_CS_ENGAGE = 12.0  # post depth in the base block
_CS_COLLAR = COLLARS[_CS_POST_D]  # DIN 705 d 10: 20 mm outside, 10 mm wide, M6 set screw
_CS_SPACER = (20.0, 4.0)  # spacer outside diameter, thickness
_CS_SET_LEN = 6.0  # ISO 4026 M6 x 6: 1 mm proud of the collar's 5 mm wall
_CS_TOP_STUB = 4.0  # post above the last collar


def _collar_base() -> Any:
    """Base block centred on its origin, top at z = 20, a blind hole for the post."""
    bx, by, bh = _CS_BASE
    body = box((-bx / 2, -by / 2, 0), (bx / 2, by / 2, bh))
    mounts = [cylinder(2.75, bh, (sx * 27, sy * 27, 0)) for sx in (-1, 1) for sy in (-1, 1)]
    return cut(body, cylinder(_CS_POST_D / 2 + PRESS_FIT, _CS_ENGAGE, (0, 0, bh - _CS_ENGAGE)), *mounts)


def write_collar_set(path: Path, seed: int = 0) -> GeneratedDesign:
    """A post in a base block with 2-3 collars (each with a set screw) and spacers stacked on it."""
    rng = seeded("collar_set", seed)
    n = rng.choice((2, 3))
    turns = [rng.choice((0.0, 90.0, 180.0, 270.0)) for _ in range(n)]
    out = _Writer(f"Collar-Stack-Assy-{seed:03d}", rng)
    bx, by, bh = _CS_BASE
    base_name = f"BLK-Post-Base-{_mm(bx)}x{_mm(by)}x{_mm(bh)}-AL6061"
    base = single(out, base_name, _collar_base(), frame((0, 0, 0)))
    stack = n * _CS_COLLAR.width + (n - 1) * _CS_SPACER[1]
    post_len = _CS_ENGAGE + stack + _CS_TOP_STUB
    post_shape = cylinder(_CS_POST_D / 2, post_len)
    post = single(out, f"AX-10mm-SS303-Post-L{_mm(post_len)}", post_shape, frame((0, 0, bh - _CS_ENGAGE)))
    e = Expected()
    e.add(post, base, DOWN, [(post, base)])
    spacer_name = f"SPCR-10x{_mm(_CS_SPACER[0])}x{_mm(_CS_SPACER[1])}-POM"
    spacer_p = out.product(spacer_name, ring(_CS_POST_D / 2 + SLIDE_FIT, _CS_SPACER[0] / 2, _CS_SPACER[1]))
    kit = _SetCollar.make(out, _CS_COLLAR, _CS_SET_LEN)
    z = bh
    for k, turn in enumerate(turns):
        if k:
            sp = out.place(spacer_p, frame((0, 0, z), (0, 0, 1), (0, 1, 0)), f"{spacer_name}-{k}")
            e.add(sp, post, DOWN, [(post, sp)])
            z += _CS_SPACER[1]
        kit.place(out, (0, 0, z), turn, post, e, suffix=f"-{k + 1}")
        z += _CS_COLLAR.width
    return e.finish(out, path)
