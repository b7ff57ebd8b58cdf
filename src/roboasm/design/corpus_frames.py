"""Corpus kinds built up in layers: stacked plates on standoffs, a studded flange, a caster.

- :func:`write_standoff_stack`: a base plate, four male-female hex standoffs screwed into it, on
  two-level seeds a board on them and four more standoffs through the board into the first,
  then a top plate held by four ISO 7380 button head screws.
- :func:`write_flange`: a flange with a bolt circle of 4 or 6 DIN 938 studs, a gasket in its
  recess, a blind cover flange over the studs and an ISO 7089 washer and ISO 4032 nut on each.
- :func:`write_caster`: a fixed caster built wheel-up on the bench: top plate, a U fork screwed
  to it with ISO 4762 screws (washers on some seeds), a wheel between the fork's legs, an ISO
  4014 axle bolt through legs and wheel along y and its nut.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from random import Random
from typing import Any

from roboasm.design.corpus_hardware import (
    METRIC,
    SLIDE_FIT,
    TAP_FIT,
    Expected,
    button_head_screw,
    frame,
    hex_head_screw,
    hex_nut,
    ring,
    seeded,
    single,
    socket_head_screw,
    standoff,
    washer,
)
from roboasm.design.generators import DOWN, GeneratedDesign, _mm, _Writer
from roboasm.design.step_writer import box, cut, cylinder, fuse

__all__ = ["write_caster", "write_flange", "write_standoff_stack"]

# --- stacked plates on standoffs ----------------------------------------------------------

_M3 = METRIC["M3"]  # electronics stacks use M3 standoffs
_STDF_AF = 5.5  # M3 hex standoff across flats (Wurth WA-SSTIE and Keystone catalogues)
_STDF_STUD = 6.0  # male thread length
_STDF_BORE = 6.0  # female thread depth
_BASE_T = 8.0  # base plate: a 7 mm tapped hole for the 6 mm stud
_BOARD_T = 1.6  # FR4 board
_TOP_T = 3.0  # top cover plate (sheet aluminium)
_STACK_SCREW_LEN = 6.0  # ISO 7380 M3 x 6: 3 mm into the standoff


@dataclass(frozen=True)
class _StackSpec:
    """Seeded standoff stack (mm): hole pattern, standoff length, number of levels."""

    pattern: tuple[float, float]
    length: float
    levels: int

    def xy(self) -> list[tuple[float, float]]:
        """The four standoff positions."""
        hx, hy = self.pattern[0] / 2, self.pattern[1] / 2
        return [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]


def _stack_spec(rng: Random) -> _StackSpec:
    pattern = rng.choice(((80.0, 60.0), (70.0, 50.0), (90.0, 60.0)))
    return _StackSpec(pattern, rng.choice((15.0, 20.0, 25.0)), rng.choice((1, 2)))


def _plate_with_holes(
    size: tuple[float, float], thick: float, xy: list[tuple[float, float]], r: float, depth: float
) -> Any:
    """Plate centred on its origin, z 0..thick, holes of radius ``r`` ``depth`` deep from the top."""
    body = box((-size[0] / 2, -size[1] / 2, 0), (size[0] / 2, size[1] / 2, thick))
    return cut(body, *(cylinder(r, depth, (x, y, thick - depth)) for x, y in xy))


@dataclass
class _Stacker:
    """Places levels of standoffs and records what they go into."""

    out: _Writer
    s: _StackSpec
    e: Expected
    product: Any
    name: str
    count: int = 0

    def level(self, z: float, hosts: list[str], board: str | None) -> list[str]:
        """Four standoffs standing at height ``z``, each screwed into ``hosts[k]`` (through
        ``board`` where there is one); their names."""
        placed = []
        for (x, y), host in zip(self.s.xy(), hosts, strict=True):
            self.count += 1
            pose = frame((x, y, z), (0, 0, 1), (1, 0, 0))
            name = self.out.place(self.product, pose, f"{self.name}-{self.count}")
            fits = [(name, host)] + ([(name, board)] if board else [])
            placed.append(self.e.add(name, host, DOWN, fits))
        return placed


def write_standoff_stack(path: Path, seed: int = 0) -> GeneratedDesign:
    """A base plate, 4 (or 8) hex standoffs, a board on two-level seeds, a top plate, 4 BHCS."""
    rng = seeded("standoff_stack", seed)
    s = _stack_spec(rng)
    out = _Writer(f"Standoff-Stack-Assy-{seed:03d}", rng)
    px, py = s.pattern[0] + 20, s.pattern[1] + 20
    base_name = f"PLT-Base-{_mm(px)}x{_mm(py)}x{_mm(_BASE_T)}-AL5052"
    base_shape = _plate_with_holes((px, py), _BASE_T, s.xy(), _M3.d / 2 + TAP_FIT, _STDF_STUD + 1)
    base = single(out, base_name, base_shape, frame((0, 0, 0)))
    stdf_name = f"STDF-M3x{_mm(s.length)}-Hex"
    stdf_p = out.product(stdf_name, standoff(_STDF_AF, s.length, _M3, _STDF_STUD, _STDF_BORE))
    e = Expected()
    stack = _Stacker(out, s, e, stdf_p, stdf_name)
    small = (s.pattern[0] + 12, s.pattern[1] + 12)
    below = stack.level(_BASE_T, [base] * 4, None)
    z = _BASE_T + s.length
    if s.levels == 2:  # a board between two levels of standoffs
        board_name = f"PCB-Main-Board-{_mm(small[0])}x{_mm(small[1])}-FR4-Rev-B"
        board_shape = _plate_with_holes(small, _BOARD_T, s.xy(), _M3.hole / 2, _BOARD_T)
        board = e.add(single(out, board_name, board_shape, frame((0, 0, z))), below[0], DOWN)
        below = stack.level(z + _BOARD_T, below, board)
        z += _BOARD_T + s.length
    top_name = f"PLT-Top-Cover-{_mm(small[0])}x{_mm(small[1])}x{_mm(_TOP_T)}-AL5052"
    top_shape = _plate_with_holes(small, _TOP_T, s.xy(), _M3.hole / 2, _TOP_T)
    top = e.add(single(out, top_name, top_shape, frame((0, 0, z))), below[0], DOWN)
    screw_name = f"BHCS-M3x{_mm(_STACK_SCREW_LEN)}-ISO7380-A2"
    screw_p = out.product(screw_name, button_head_screw(_M3, _STACK_SCREW_LEN))
    for k, ((x, y), stdf) in enumerate(zip(s.xy(), below, strict=True)):
        name = out.place(screw_p, frame((x, y, z + _TOP_T), (0, 0, -1)), f"{screw_name}-{k + 1}")
        e.add(name, stdf, DOWN, [(name, stdf), (name, top)])
    return e.finish(out, path)


# --- flange with a bolt circle ------------------------------------------------------------

_M6 = METRIC["M6"]  # studs, washers and nuts of the flange
_FLANGE_T = 12.0  # flange thickness: 8 mm tapped holes and the gasket recess
_COVER_T = 10.0  # blind cover thickness
_BORE = 30.0  # the flange's through bore (DN 25 pipe)
_GASKET = (32.0, 2.0)  # EPDM gasket inner diameter, thickness
_GASKET_INSIDE = 6.0  # the gasket's rim stays this far inside the bolt circle (radius): clear of the studs
_RECESS = 1.0  # the gasket recess: half the gasket stands proud
_STUD_IN = 6.0  # DIN 938: screw-in end b_e = 1 d in steel
_STUD_L = 20.0  # DIN 938 nominal length (above the screw-in end)
_FLANGES = ((90.0, 70.0), (96.0, 76.0), (100.0, 80.0))  # outside diameter, bolt circle: a gripper's 100 mm


@dataclass(frozen=True)
class _FlangeSpec:
    """Seeded flange (mm): outside diameter, bolt circle, number of studs."""

    diameter: float
    circle: float
    studs: int

    @property
    def gasket_od(self) -> float:
        """The gasket's outside diameter, inside the bolt circle."""
        return self.circle - 2 * _GASKET_INSIDE

    def xy(self) -> list[tuple[float, float]]:
        """Stud positions, the first on +x."""
        r = self.circle / 2
        return [
            (r * math.cos(2 * math.pi * k / self.studs), r * math.sin(2 * math.pi * k / self.studs))
            for k in range(self.studs)
        ]


def _flange_body(s: _FlangeSpec) -> Any:
    """Flange disk, z 0..12: bore, gasket recess, tapped stud holes."""
    body = cut(cylinder(s.diameter / 2, _FLANGE_T), cylinder(_BORE / 2, _FLANGE_T))
    recess = cylinder(s.gasket_od / 2 + SLIDE_FIT, _RECESS, (0, 0, _FLANGE_T - _RECESS))
    depth = _STUD_IN + 2
    r = _M6.d / 2 + TAP_FIT
    return cut(body, recess, *(cylinder(r, depth, (x, y, _FLANGE_T - depth)) for x, y in s.xy()))


def _blind_cover(s: _FlangeSpec) -> Any:
    """Blind flange, z 0..10, clearance holes on the bolt circle."""
    body = cylinder(s.diameter / 2, _COVER_T)
    return cut(body, *(cylinder(_M6.hole / 2, _COVER_T, (x, y, 0)) for x, y in s.xy()))


def write_flange(path: Path, seed: int = 0) -> GeneratedDesign:
    """Flange, gasket, blind cover and 4 or 6 stud-washer-nut sets, all from above."""
    rng = seeded("flange", seed)
    diameter, circle = rng.choice(_FLANGES)
    s = _FlangeSpec(diameter, circle, rng.choice((4, 6)))
    out = _Writer(f"Flange-Joint-Assy-{seed:03d}", rng)
    d = _mm(s.diameter)
    base = single(out, f"FLG-D{d}-PN16-Studded-AL6061", _flange_body(s), frame((0, 0, 0)))
    g_name = f"GSKT-{_mm(_GASKET[0])}x{_mm(s.gasket_od)}x{_mm(_GASKET[1])}-EPDM"
    g_shape = ring(_GASKET[0] / 2, s.gasket_od / 2, _GASKET[1])
    top = _FLANGE_T - _RECESS
    gasket = single(out, g_name, g_shape, frame((0, 0, top), (0, 0, 1), (0, 1, 0)))
    cover_z = top + _GASKET[1]
    cover = single(out, f"FLG-Blind-D{d}x{_mm(_COVER_T)}-AL6061", _blind_cover(s), frame((0, 0, cover_z)))
    e = Expected()
    e.add(gasket, base, DOWN, [(gasket, base)])
    e.add(cover, gasket, DOWN)
    stud_name = f"STUD-M6x{_mm(_STUD_L)}-DIN938"
    stud_p = out.product(stud_name, cylinder(_M6.d / 2, _STUD_IN + _STUD_L))
    washer_p = out.product("WSHR-M6-ISO7089-Zn", washer(_M6))
    nut_p = out.product("NUT-M6-ISO4032-Zn", hex_nut(_M6))
    z_w = cover_z + _COVER_T
    for k, (x, y) in enumerate(s.xy()):
        stud = out.place(stud_p, frame((x, y, _FLANGE_T - _STUD_IN)), f"{stud_name}-{k + 1}")
        wsh = out.place(washer_p, frame((x, y, z_w)), f"WSHR-M6-ISO7089-Zn-{k + 1}")
        nut = out.place(nut_p, frame((x, y, z_w + _M6.washer[2])), f"NUT-M6-ISO4032-Zn-{k + 1}")
        e.add(stud, base, DOWN, [(stud, base)])
        e.add(wsh, cover, DOWN)
        e.add(nut, stud, DOWN, [(stud, nut)])
    return e.finish(out, path)


# --- caster -------------------------------------------------------------------------------

_M8 = METRIC["M8"]  # the axle bolt (an 8 mm wheel bore)
_CASTER_WHEELS = ((50.0, 20.0), (63.0, 22.0), (75.0, 25.0))  # diameter, tread width (EN 12527 sizes)
_HUB_PROUD = 1.0  # the wheel's hub stands this far out of the tread each side, against the legs
_HUB_R = 10.0  # wheel hub radius: the hub's faces bear on the fork's legs
_LEG_T, _WEB_T = 4.0, 5.0
_WHEEL_GAP = 3.0  # wheel to web
_CASTER_PLATE_T = 8.0  # top plate: the M6 screws end inside it
_FORK_SCREW_LEN = 12.0  # ISO 4762 M6 x 12: 5 mm web (+ washer) and 5-7 mm engagement
_AXLE_PROUD = 2.0  # thread beyond the nut


@dataclass(frozen=True)
class _CasterSpec:
    """Seeded caster (mm): wheel size and whether the fork screws have washers."""

    wheel: tuple[float, float]
    washers: bool

    @property
    def gap(self) -> float:
        """Inside width of the fork: the wheel's hub width."""
        return self.wheel[1] + 2 * _HUB_PROUD

    @property
    def axle_z(self) -> float:
        """Axle height above the plate's top face."""
        return _WEB_T + _WHEEL_GAP + self.wheel[0] / 2

    @property
    def screw_x(self) -> float:
        """Fork screws, on the web beyond the wheel."""
        return self.wheel[0] / 2 + 6

    @property
    def plate(self) -> tuple[float, float]:
        """Top plate length and width."""
        return 2 * self.screw_x + 30, 2 * (self.gap / 2 + _LEG_T) + 40


def _caster_plate(s: _CasterSpec) -> Any:
    """Top plate centred on its origin, z 0..8: two tapped holes for the fork, four mounting holes."""
    lx, ly = s.plate
    body = box((-lx / 2, -ly / 2, 0), (lx / 2, ly / 2, _CASTER_PLATE_T))
    r = _M6.d / 2 + TAP_FIT
    taps = [cylinder(r, _CASTER_PLATE_T, (sx * s.screw_x, 0, 0)) for sx in (-1, 1)]
    mounts = [
        cylinder(_M8.hole / 2, _CASTER_PLATE_T, (sx * (lx / 2 - 8), sy * (ly / 2 - 8), 0))
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]
    return cut(body, *taps, *mounts)


def _fork(s: _CasterSpec) -> Any:
    """U fork, z from 0 (web on the plate): legs at |y| >= gap/2 with the axle bore along y."""
    g, o = s.gap / 2, s.gap / 2 + _LEG_T
    web_x = s.screw_x + 6
    web = box((-web_x, -o, 0), (web_x, o, _WEB_T))
    height = s.axle_z + 12
    legs = [box((-12, lo, 0), (12, hi, height)) for lo, hi in ((-o, -g), (g, o))]
    bore = cylinder(_M8.d / 2 + SLIDE_FIT, 2 * o, (0, -o, s.axle_z), (0, 1, 0))
    holes = [cylinder(_M6.hole / 2, _WEB_T, (sx * s.screw_x, 0, 0)) for sx in (-1, 1)]
    return cut(fuse(web, *legs), bore, *holes)


def _caster_wheel(s: _CasterSpec) -> Any:
    """Wheel with its axis along z: hub z 0..gap, tread between, an 8 mm bore."""
    dia, width = s.wheel
    body = fuse(cylinder(_HUB_R, s.gap), cylinder(dia / 2, width, (0, 0, _HUB_PROUD)))
    return cut(body, cylinder(_M8.d / 2 + SLIDE_FIT, s.gap))


def write_caster(path: Path, seed: int = 0) -> GeneratedDesign:
    """Top plate, fork with 2 SHCS (and washers), wheel, axle bolt and nut."""
    rng = seeded("caster", seed)
    s = _CasterSpec(rng.choice(_CASTER_WHEELS), seed % 2 == 1)  # washers on odd seeds
    out = _Writer(f"Fixed-Caster-Assy-{seed:03d}", rng)
    dia, width = s.wheel
    lx, ly = s.plate
    plate_name = f"PLT-Caster-Top-{_mm(lx)}x{_mm(ly)}x{_mm(_CASTER_PLATE_T)}-S235-Zn"
    plate = single(out, plate_name, _caster_plate(s), frame((0, 0, 0)))
    top = _CASTER_PLATE_T
    fork = single(out, f"FRK-Caster-Fork-D{_mm(dia)}-S235-Zn", _fork(s), frame((0, 0, top)))
    e = Expected()
    e.add(fork, plate, DOWN)
    _fork_screws(out, s, (plate, fork), e)
    z = top + s.axle_z
    wheel_pose = frame((0, -s.gap / 2, z), (0, 1, 0))
    wheel = single(out, f"WHL-{_mm(dia)}x{_mm(width)}-PU-Hub8", _caster_wheel(s), wheel_pose)
    o = s.gap / 2 + _LEG_T
    length = 5 * math.ceil((2 * o + _M8.nut[1] + _AXLE_PROUD) / 5)
    axle_shape = hex_head_screw(_M8, length)
    axle = single(out, f"AX-M8x{_mm(length)}-ISO4014-Axle-Bolt", axle_shape, frame((0, o, z), (0, -1, 0)))
    nut = single(out, "NUT-M8-ISO4032-Zn", hex_nut(_M8), frame((0, -o, z), (0, -1, 0)))
    e.add(wheel, fork, DOWN)
    e.add(axle, fork, (0.0, -1.0, 0.0), [(axle, fork), (axle, wheel)])
    e.add(nut, axle, (0.0, 1.0, 0.0), [(axle, nut)])
    return e.finish(out, path)


def _fork_screws(out: _Writer, s: _CasterSpec, parts: tuple[str, str], e: Expected) -> None:
    """Two M6 socket head screws (on washers on some seeds) through the web of the fork into the
    plate (``parts``: plate, fork)."""
    plate, fork = parts
    z = _CASTER_PLATE_T + _WEB_T
    screw_name = f"SHCS-M6x{_mm(_FORK_SCREW_LEN)}-ISO4762-8.8"
    screw_p = out.product(screw_name, socket_head_screw(_M6, _FORK_SCREW_LEN))
    washer_p = out.product("WSHR-M6-ISO7089-Zn", washer(_M6)) if s.washers else None
    for k, sx in enumerate((-1, 1)):
        under, at = fork, z
        if washer_p is not None:
            under = out.place(washer_p, frame((sx * s.screw_x, 0, z)), f"WSHR-M6-ISO7089-Zn-{k + 1}")
            e.add(under, fork, DOWN)
            at += _M6.washer[2]
        name = out.place(screw_p, frame((sx * s.screw_x, 0, at), (0, 0, -1)), f"{screw_name}-{k + 1}")
        e.add(name, plate, DOWN, [(name, plate), (name, under)])
