"""The two assemblies of issue 15 that failed ``roboasm init``: a toy car and a fixture plate.

- :func:`write_toy_car`: 14 parts. An ABS chassis (the largest footprint) with an underside
  battery bay; two dowel pins pressed into it locate a solid PLA cabin that has *more volume*
  than the chassis (so "the largest part is the base" is wrong); two axles through cross bores
  of the chassis along y; a 32 x 12 mm wheel with a hub boss on each axle end against the chassis
  side and a push-on cap on each axle end outside the wheel.
- :func:`write_fixture_plate`: 8 parts. A fixture plate, two dowel pins pressed into it, an
  angle bracket located on the pins, and two socket head cap screws (hex socket in the head)
  with washers through the bracket's foot into tapped holes of the plate.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from random import Random
from typing import Any

from roboasm.design.corpus_hardware import (
    METRIC,
    PRESS_FIT,
    SLIDE_FIT,
    TAP_FIT,
    Expected,
    dowel,
    frame,
    push_cap,
    seeded,
    single,
    socket_head_screw,
    washer,
)
from roboasm.design.generators import DOWN, GeneratedDesign, _mm, _Writer
from roboasm.design.step_writer import box, cut, cylinder, fuse

__all__ = ["write_fixture_plate", "write_toy_car"]

# --- toy car -------------------------------------------------------------------------------

_CAR_H = 12.0  # chassis thickness; the axle bores run at mid-height
_CAR_DOWEL = (4.0, 12.0)  # ISO 8734 4 x 12; its name carries a vendor number, McMaster-Carr style
_CAR_ENGAGE = 6.0  # pin depth in the chassis; the other half stands in the cabin
_CAR_POCKET = 0.5  # pin end to the bottom of the cabin's hole
_AXLE_D = 6.0  # 6 mm ground stainless (SS303) rod
_WHEEL = (32.0, 12.0)  # diameter x width: a hobby wheel with a 6 mm hub bore
_HUB = (5.0, 1.0)  # wheel hub boss radius x height, standing against the chassis side
_CAP = (10.0, 6.0, 4.0)  # push-on cap outside diameter, length, bore depth
_BAY_DEPTH = 4.0  # depth of the chassis' underside battery bay


@dataclass(frozen=True)
class _CarSpec:
    """Seeded dimensions of the toy car (mm)."""

    length: float
    width: float
    wheelbase: float
    cabin: tuple[float, float, float]
    pin_x: float

    @property
    def axle_len(self) -> float:
        """Chassis width plus a wheel and a cap's engagement each side."""
        return self.width + 2 * (_WHEEL[1] + _CAP[2])


def _car_spec(rng: Random, seed: int) -> _CarSpec:
    length, wheelbase = rng.choice(((120.0, 80.0), (130.0, 86.0), (112.0, 76.0)))
    width = (52.0, 56.0, 60.0)[seed % 3]  # seed 0: the car, 84 mm axles
    cabin = (rng.choice((60.0, 64.0)), width - 6, rng.choice((30.0, 32.0)))
    return _CarSpec(length, width, wheelbase, cabin, rng.choice((18.0, 20.0, 22.0)))


def _chassis(s: _CarSpec) -> Any:
    """Chassis centred on its origin, top at z = thickness: pin holes, cross bores, battery bay."""
    half_l, half_w = s.length / 2, s.width / 2
    body = box((-half_l, -half_w, 0), (half_l, half_w, _CAR_H))
    r_pin = _CAR_DOWEL[0] / 2 + PRESS_FIT
    pins = [cylinder(r_pin, _CAR_ENGAGE, (x, 0, _CAR_H - _CAR_ENGAGE)) for x in (-s.pin_x, s.pin_x)]
    r_axle = _AXLE_D / 2 + SLIDE_FIT
    bores = [cylinder(r_axle, s.width, (x, -half_w, _CAR_H / 2), (0, 1, 0)) for x in _axle_xs(s)]
    bay_x = s.wheelbase / 2 - 8
    bay = box((-bay_x, -(half_w - 5), 0), (bay_x, half_w - 5, _BAY_DEPTH))
    return cut(body, *pins, *bores, bay)


def _axle_xs(s: _CarSpec) -> tuple[float, float]:
    return (-s.wheelbase / 2, s.wheelbase / 2)


def _cabin(s: _CarSpec) -> Any:
    """A solid cabin block centred on its origin, bottom at z = 0, blind pin holes from below."""
    cl, cw, ch = s.cabin
    body = box((-cl / 2, -cw / 2, 0), (cl / 2, cw / 2, ch))
    depth = _CAR_DOWEL[1] - _CAR_ENGAGE + _CAR_POCKET
    r = _CAR_DOWEL[0] / 2 + SLIDE_FIT
    return cut(body, *(cylinder(r, depth, (x, 0, 0)) for x in (-s.pin_x, s.pin_x)))


def _car_wheel() -> Any:
    """Hub boss (local z 0..1) against the chassis, the tyre beyond, a 6 mm bore along z."""
    dia, width = _WHEEL
    body = fuse(cylinder(_HUB[0], _HUB[1]), cylinder(dia / 2, width - _HUB[1], (0, 0, _HUB[1])))
    return cut(body, cylinder(_AXLE_D / 2 + SLIDE_FIT, width))


def write_toy_car(path: Path, seed: int = 0) -> GeneratedDesign:
    """A 14-part toy car (chassis, cabin on two dowels, two axles, four wheels, four caps)."""
    rng = seeded("toy_car", seed)
    s = _car_spec(rng, seed)
    out = _Writer(f"Toy-Car-Assy-{seed:03d}", rng)
    chassis = single(out, "CH-2210-Chassis-ABS-v3", _chassis(s), frame((0, 0, 0)))
    pin_name = "DP-4x12-98381A471-Dowel"
    pin = out.product(pin_name, dowel(*_CAR_DOWEL))
    pins = [
        out.place(pin, frame((x, 0, _CAR_H - _CAR_ENGAGE)), f"{pin_name}-{k + 1}")
        for k, x in enumerate((-s.pin_x, s.pin_x))
    ]
    cabin = single(out, "CB-Cabin-PLA-Rev-C", _cabin(s), frame((0, 0, _CAR_H)))
    e = Expected()
    for p in pins:
        e.add(p, chassis, DOWN, [(p, chassis), (p, cabin)])
    e.add(cabin, chassis, DOWN)
    _car_running_gear(out, s, chassis, e)
    return e.finish(out, path)


def _car_running_gear(out: _Writer, s: _CarSpec, chassis: str, e: Expected) -> None:
    """Axles through the chassis, then a wheel and a cap on each end."""
    axle_name = f"AX-6mm-SS303-Rod-L{_mm(s.axle_len)}"
    axle = out.product(axle_name, cylinder(_AXLE_D / 2, s.axle_len))
    wheel = out.product("WHL-32x12-TPE-Shore85A", _car_wheel())
    cap = out.product("CAP-6mm-PushOn-Nylon", push_cap(_AXLE_D, _CAP[0], _CAP[1], _CAP[2]))
    z = _CAR_H / 2
    axles = []
    for k, x in enumerate(_axle_xs(s)):
        name = out.place(axle, frame((x, -s.axle_len / 2, z), (0, 1, 0)), f"{axle_name}-{k + 1}")
        axles.append((e.add(name, chassis, fits=[(name, chassis)]), x))
    count = 0
    for axle_inst, x in axles:
        for side in (1.0, -1.0):
            count += 1
            y = side * s.width / 2
            w = out.place(wheel, frame((x, y, z), (0, side, 0)), f"WHL-32x12-TPE-Shore85A-{count}")
            at = (x, y + side * _WHEEL[1], z)
            c = out.place(cap, frame(at, (0, side, 0)), f"CAP-6mm-PushOn-Nylon-{count}")
            for part in (w, c):
                e.add(part, axle_inst, (0.0, -side, 0.0), [(axle_inst, part)])


# --- fixture plate -------------------------------------------------------------------------

_FX_SCREW = METRIC["M5"]  # ISO 4762 M5 (head 8.5 x 5, 4 mm hex socket 2.5 mm deep)
_FX_SCREW_LEN = 16.0  # ISO 4762 M5 x 16; named with a McMaster-Carr style vendor number
_FX_FOOT = 6.0  # bracket thickness
_FX_PLATE_T = 15.0  # fixture plate: 11 mm tapped holes, 10 mm dowel holes
_FX_TAP_EXTRA = 2.0  # tapped hole deeper than the screw reaches
_FX_DOWELS = ((5.0, 16.0), (6.0, 16.0))  # ISO 8734 d x l; 6 mm stands above the plate, flush with the foot
_FX_MOUNT_HOLE = 6.6  # ISO 273 medium clearance for M6 bolts holding the plate to a table


@dataclass(frozen=True)
class _FixtureSpec:
    """Seeded dimensions of the fixture plate (mm)."""

    plate: tuple[float, float]
    bracket: tuple[float, float, float]  # foot length a, leg height b, width w (thickness: _FX_FOOT)
    x0: float  # the bracket's outer corner on the plate
    dowel: tuple[float, float]

    def pin_xy(self) -> list[tuple[float, float]]:
        """Pins on one diagonal of the foot, in the bracket's frame."""
        a, _, w = self.bracket
        return [(_FX_FOOT + 10, -w / 2 + 8), (a - 8, w / 2 - 8)]

    def screw_xy(self) -> list[tuple[float, float]]:
        """Screws on the other diagonal, in the bracket's frame."""
        a, _, w = self.bracket
        return [(_FX_FOOT + 10, w / 2 - 8), (a - 8, -w / 2 + 8)]


def _fixture_spec(rng: Random) -> _FixtureSpec:
    plate = rng.choice(((140.0, 90.0), (120.0, 80.0), (160.0, 100.0)))
    bracket = rng.choice(((60.0, 50.0, 40.0), (50.0, 40.0, 40.0), (64.0, 50.0, 48.0)))
    return _FixtureSpec(plate, bracket, rng.choice((-30.0, -25.0, -20.0)), rng.choice(_FX_DOWELS))


def _engage() -> float:
    """Screw length below the plate's top face."""
    return _FX_SCREW_LEN - _FX_SCREW.washer[2] - _FX_FOOT


def _fixture_base(s: _FixtureSpec) -> Any:
    """Plate centred on its origin, top at z = 15: pin holes, tapped holes, four mounting holes."""
    px, py = s.plate
    plate = box((-px / 2, -py / 2, 0), (px / 2, py / 2, _FX_PLATE_T))
    d, length = s.dowel
    engage = length - _FX_FOOT
    top = _FX_PLATE_T
    pins = [cylinder(d / 2 + PRESS_FIT, engage, (s.x0 + x, y, top - engage)) for x, y in s.pin_xy()]
    depth = _engage() + _FX_TAP_EXTRA
    taps = [cylinder(_FX_SCREW.d / 2 + TAP_FIT, depth, (s.x0 + x, y, top - depth)) for x, y in s.screw_xy()]
    r = _FX_MOUNT_HOLE / 2
    mounts = [cylinder(r, top, (sx * (px / 2 - 9), sy * (py / 2 - 9), 0)) for sx in (-1, 1) for sy in (-1, 1)]
    return cut(plate, *pins, *taps, *mounts)


def _fixture_bracket(s: _FixtureSpec) -> Any:
    """L bracket, outer corner at the origin: foot along +x (pin and screw holes), leg up +z."""
    a, b, w = s.bracket
    t = _FX_FOOT
    body = fuse(box((0, -w / 2, 0), (a, w / 2, t)), box((0, -w / 2, 0), (t, w / 2, b)))
    pins = [cylinder(s.dowel[0] / 2 + SLIDE_FIT, t, (x, y, 0)) for x, y in s.pin_xy()]
    screws = [cylinder(_FX_SCREW.hole / 2, t, (x, y, 0)) for x, y in s.screw_xy()]
    leg = [cylinder(_FX_SCREW.hole / 2, t, (0, y, t + (b - t) / 2), (1, 0, 0)) for y in (-w / 4, w / 4)]
    return cut(body, *pins, *screws, *leg)


def write_fixture_plate(path: Path, seed: int = 0) -> GeneratedDesign:
    """An 8-part fixture: plate, two dowels, an angle bracket on them, two SHCS with washers."""
    rng = seeded("fixture_plate", seed)
    s = _fixture_spec(rng)
    out = _Writer(f"Fixture-Plate-Assy-{seed:03d}", rng)
    px, py = s.plate
    plate_name = f"FXP-Base-Plate-{_mm(px)}x{_mm(py)}x{_mm(_FX_PLATE_T)}-AL6061-Rev-B"
    plate = single(out, plate_name, _fixture_base(s), frame((0, 0, 0)))
    d, length = s.dowel
    pin_name = f"DP-{_mm(d)}x{_mm(length)}-ISO8734-Dowel"
    pin = out.product(pin_name, dowel(d, length))
    top = _FX_PLATE_T
    pin_z = top - (length - _FX_FOOT)
    pins = [
        out.place(pin, frame((s.x0 + x, y, pin_z)), f"{pin_name}-{k + 1}")
        for k, (x, y) in enumerate(s.pin_xy())
    ]
    a, b, _ = s.bracket
    br_name = f"BRKT-Angle-{_mm(a)}x{_mm(b)}x{_mm(_FX_FOOT)}-AL6061"
    bracket = single(out, br_name, _fixture_bracket(s), frame((s.x0, 0, top)))
    e = Expected()
    for p in pins:
        e.add(p, plate, DOWN, [(p, plate), (p, bracket)])
    e.add(bracket, plate, DOWN)
    washer_p = out.product("WSHR-M5-ISO7089-A2", washer(_FX_SCREW))
    screw_p = out.product("SHCS-M5x16-91290A228", socket_head_screw(_FX_SCREW, _FX_SCREW_LEN))
    z = top + _FX_FOOT
    for k, (x, y) in enumerate(s.screw_xy()):
        wsh = out.place(washer_p, frame((s.x0 + x, y, z)), f"WSHR-M5-ISO7089-A2-{k + 1}")
        at = (s.x0 + x, y, z + _FX_SCREW.washer[2])
        scr = out.place(screw_p, frame(at, (0, 0, -1)), f"SHCS-M5x16-91290A228-{k + 1}")
        e.add(wsh, bracket, DOWN)
        e.add(scr, plate, DOWN, [(scr, plate), (scr, wsh)])
    return e.finish(out, path)
