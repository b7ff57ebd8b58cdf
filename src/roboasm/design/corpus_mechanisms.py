"""Corpus kinds with moving joints on pins: a hinge, a four-bar linkage and a toggle clamp.

- :func:`write_hinge`: a mounting block, hinge leaf A screwed to it with ISO 10642 countersunk
  screws, leaf B whose knuckles interleave with A's (each leaf notched where the other's
  knuckles turn), an ISO 2341 headed pin through all knuckles along x and a push-on cap on its end.
- :func:`write_linkage`: a base plate, crank and rocker bars on ISO 7379 shoulder screws, and a
  coupler bar on top joined to both by two more shoulder screws (threads into the bars).
- :func:`write_toggle_clamp`: a U-channel base, a clamp arm and a handle between its cheeks on two
  headed pivot pins along y, a link plate over the pin ends outside one cheek with caps, a spindle
  bolt with its lock nut in the arm and a grip pushed on the handle's rod.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from random import Random
from typing import Any

from roboasm.design.corpus_hardware import (
    CLEVIS_PINS,
    METRIC,
    SHOULDER_SCREWS,
    SLIDE_FIT,
    TAP_FIT,
    Expected,
    bar,
    clevis_pin,
    countersink,
    flat_head_screw,
    frame,
    hex_head_screw,
    hex_nut,
    moved,
    push_cap,
    seeded,
    shoulder_screw,
    single,
    stadium,
)
from roboasm.design.generators import DOWN, GeneratedDesign, _mm, _Writer
from roboasm.design.step_writer import box, cut, cylinder, fuse

__all__ = ["write_hinge", "write_linkage", "write_toggle_clamp"]

# --- hinge ----------------------------------------------------------------------------------

_LEAF_T = 3.0  # leaf thickness: holds an M4 countersunk head (k = 2.48)
_KNUCKLE_WALL = 2.0  # knuckle wall around the pin bore
_NOTCH_GAP = 0.3  # a leaf's notch clears the other leaf's knuckle by this (radial, no contact)
_BLOCK_GAP = 0.5  # the mounting block's edge stops short of the knuckles
_HINGE_SCREW = METRIC["M4"]  # ISO 10642 countersunk M4 into the block
_HINGE_SCREW_LEN = 10.0  # ISO 10642 M4 x 10 (length includes the head)
_HINGE_CAP_ENGAGE = 4.0  # pin end inside its push-on cap
_BLOCK_H = 20.0  # mounting block height: 9 mm tapped holes


@dataclass(frozen=True)
class _HingeSpec:
    """Seeded hinge dimensions (mm): length along the pin, leaf width, knuckles, pin diameter."""

    length: float
    width: float
    knuckles: int
    pin_d: float
    screws: int

    @property
    def radius(self) -> float:
        """Knuckle outside radius."""
        return self.pin_d / 2 + _KNUCKLE_WALL

    def segments(self, leaf: int) -> list[tuple[float, float]]:
        """x spans of leaf ``leaf``'s knuckles (0: A, the outer ones; 1: B)."""
        seg = self.length / self.knuckles
        x0 = -self.length / 2
        return [(x0 + k * seg, x0 + (k + 1) * seg) for k in range(self.knuckles) if k % 2 == leaf]

    def screw_xy(self) -> list[tuple[float, float]]:
        """Countersunk screw positions in leaf A (over the block)."""
        span = self.length - 16
        xs = [-span / 2 + k * span / (self.screws - 1) for k in range(self.screws)]
        return [(x, -self.width / 2 - 3) for x in xs]


def _hinge_spec(rng: Random) -> _HingeSpec:
    length, width = rng.choice(((60.0, 30.0), (75.0, 35.0), (50.0, 28.0)))
    return _HingeSpec(length, width, rng.choice((3, 5)), rng.choice((4.0, 5.0)), rng.choice((2, 3)))


def _leaf(s: _HingeSpec, leaf: int) -> Any:
    """Leaf ``leaf`` in the hinge frame: plate z 0..t on its side of y = 0, pin axis along x at
    (y 0, z t/2); knuckles on its own segments, notches where the other leaf's knuckles turn."""
    side = -1.0 if leaf == 0 else 1.0
    half, r = s.length / 2, s.radius
    lo, hi = sorted((0.0, side * s.width))
    plate = box((-half, lo, 0), (half, hi, _LEAF_T))
    zc = _LEAF_T / 2
    knuckles = [cylinder(r, b - a, (a, 0, zc), (1, 0, 0)) for a, b in s.segments(leaf)]
    body = fuse(plate, *knuckles)
    n_lo, n_hi = sorted((0.0, side * (r + _NOTCH_GAP)))
    notches = [box((a, n_lo, zc - r - 1), (b, n_hi, zc + r + 1)) for a, b in s.segments(1 - leaf)]
    bore = cylinder(s.pin_d / 2 + SLIDE_FIT, s.length, (-half, 0, zc), (1, 0, 0))
    return cut(body, *notches, bore)


def _leaf_a(s: _HingeSpec) -> Any:
    """Leaf A with countersunk holes for the screws into the block."""
    m = _HINGE_SCREW
    holes = [cylinder(m.hole / 2, _LEAF_T, (x, y, 0)) for x, y in s.screw_xy()]
    sinks = [countersink(m, _LEAF_T, xy) for xy in s.screw_xy()]
    return cut(_leaf(s, 0), *holes, *sinks)


def _hinge_block(s: _HingeSpec) -> Any:
    """Mounting block (a door-frame stand-in): top at z = 20, its edge short of the knuckles."""
    half = s.length / 2 + 10
    edge = -(s.radius + _BLOCK_GAP)
    body = box((-half, -s.width - 10, 0), (half, edge, _BLOCK_H))
    engage = _HINGE_SCREW_LEN - _LEAF_T
    depth = engage + 2
    r = _HINGE_SCREW.d / 2 + TAP_FIT
    return cut(body, *(cylinder(r, depth, (x, y, _BLOCK_H - depth)) for x, y in s.screw_xy()))


def write_hinge(path: Path, seed: int = 0) -> GeneratedDesign:
    """A butt hinge on a mounting block: two leaves, a headed pin, a cap, countersunk screws."""
    rng = seeded("hinge", seed)
    s = _hinge_spec(rng)
    out = _Writer(f"Hinge-Assy-{seed:03d}", rng)
    block_name = f"BLK-Hinge-Mount-{_mm(s.length + 20)}x{_mm(s.width + 10)}-AL6061"
    block = single(out, block_name, _hinge_block(s), frame((0, 0, 0)))
    size = f"{_mm(s.length)}x{_mm(s.width * 2)}"
    leaf_a = single(out, f"HNG-Leaf-A-{size}-SS304", _leaf_a(s), frame((0, 0, _BLOCK_H)))
    leaf_b = single(out, f"HNG-Leaf-B-{size}-SS304", _leaf(s, 1), frame((0, 0, _BLOCK_H)))
    pin_len = s.length + _HINGE_CAP_ENGAGE
    pin_name = f"PIN-{_mm(s.pin_d)}x{_mm(pin_len)}-ISO2341-B-SS304"
    axis_z = _BLOCK_H + _LEAF_T / 2
    pin_shape = clevis_pin(CLEVIS_PINS[s.pin_d], pin_len)
    pin = single(out, pin_name, pin_shape, frame((-s.length / 2, 0, axis_z), (1, 0, 0)))
    cap_shape = push_cap(s.pin_d, 2 * s.radius, _HINGE_CAP_ENGAGE + 3, _HINGE_CAP_ENGAGE)
    cap_pose = frame((s.length / 2, 0, axis_z), (1, 0, 0))
    cap = single(out, f"CAP-{_mm(s.pin_d)}mm-PushOn-Nylon", cap_shape, cap_pose)
    e = Expected()
    e.add(leaf_a, block, DOWN)
    e.add(leaf_b, leaf_a)  # off along +z or sideways (+y): the geometry leaves both
    e.add(pin, leaf_a, (1.0, 0.0, 0.0), [(pin, leaf_a), (pin, leaf_b)])
    e.add(cap, pin, (-1.0, 0.0, 0.0), [(pin, cap)])
    screw_name = f"FHCS-M4x{_mm(_HINGE_SCREW_LEN)}-ISO10642-A2"
    screw = out.product(screw_name, flat_head_screw(_HINGE_SCREW, _HINGE_SCREW_LEN))
    for k, (x, y) in enumerate(s.screw_xy()):
        name = out.place(screw, frame((x, y, _BLOCK_H + _LEAF_T), (0, 0, -1)), f"{screw_name}-{k + 1}")
        e.add(name, block, DOWN, [(name, block), (name, leaf_a)])
    return e.finish(out, path)


# --- four-bar linkage ----------------------------------------------------------------------

_SHOULDER = SHOULDER_SCREWS[6.0]  # ISO 7379 6 mm shoulder, M5 thread
_LOWER_T = 12.0  # crank and rocker thickness: a tapped hole for the coupler's screw fits in it
_UPPER_T = 8.0  # coupler thickness
_BAR_W = 16.0  # link width: 5 mm of wall around a 6 mm shoulder
_LINK_PLATE_T = 10.0  # linkage base plate thickness
_LINK_TAP_EXTRA = 2.0  # tapped hole deeper than the thread reaches


@dataclass(frozen=True)
class _LinkSpec:
    """Seeded linkage (mm, degrees): ground pivots, crank and rocker lengths and angles."""

    ground: float
    crank: tuple[float, float]
    rocker: tuple[float, float]
    plate: tuple[float, float]

    def pivots(self) -> list[tuple[float, float]]:
        """Ground pivots (crank, rocker) in the plate frame."""
        return [(-self.ground / 2, -22.0), (self.ground / 2, -22.0)]

    def joints(self) -> list[tuple[float, float]]:
        """Moving joints at the crank's and the rocker's far ends."""
        out = []
        for (x, y), (length, angle) in zip(self.pivots(), (self.crank, self.rocker), strict=True):
            a = math.radians(angle)
            out.append((x + length * math.cos(a), y + length * math.sin(a)))
        return out


def _link_spec(rng: Random) -> _LinkSpec:
    """Near a parallelogram, so the coupler stays under 80 mm between its holes (96 mm long)."""
    ground = rng.choice((60.0, 66.0, 70.0))
    angle = rng.choice((80.0, 90.0, 100.0))
    crank = (rng.choice((45.0, 50.0)), angle)
    rocker = (rng.choice((50.0, 55.0)), angle + rng.choice((-10.0, 0.0, 10.0)))
    return _LinkSpec(ground, crank, rocker, (ground + 60, 110.0))


def _link_base(s: _LinkSpec) -> Any:
    """Base plate centred on its origin, top at z = 10, tapped holes at the ground pivots."""
    px, py = s.plate
    plate = box((-px / 2, -py / 2, 0), (px / 2, py / 2, _LINK_PLATE_T))
    depth = _SHOULDER.thread_len + _LINK_TAP_EXTRA
    r = METRIC[_SHOULDER.thread].d / 2 + TAP_FIT
    return cut(plate, *(cylinder(r, depth, (x, y, _LINK_PLATE_T - depth)) for x, y in s.pivots()))


def _lower_bar(length: float) -> Any:
    """Crank or rocker: the shoulder bore at the origin, a blind tapped hole at the far end."""
    depth = _SHOULDER.thread_len + 1
    r = METRIC[_SHOULDER.thread].d / 2 + TAP_FIT
    bore = cylinder(_SHOULDER.d1 / 2 + SLIDE_FIT, _LOWER_T)
    return cut(stadium(length, _BAR_W, _LOWER_T), bore, cylinder(r, depth, (length, 0, _LOWER_T - depth)))


def write_linkage(path: Path, seed: int = 0) -> GeneratedDesign:
    """A four-bar linkage on a base plate: crank, rocker, coupler and four shoulder screws."""
    rng = seeded("linkage", seed)
    s = _link_spec(rng)
    out = _Writer(f"Four-Bar-Linkage-{seed:03d}", rng)
    px, py = s.plate
    base_name = f"PLT-Linkage-Base-{_mm(px)}x{_mm(py)}x{_mm(_LINK_PLATE_T)}-AL6061"
    base = single(out, base_name, _link_base(s), frame((0, 0, 0)))
    e = Expected()  # the bars could also slide off sideways: only the screws have one direction
    lowers = []
    bars = zip(("Crank", "Rocker"), s.pivots(), (s.crank, s.rocker), strict=True)
    for tag, (x, y), (length, angle) in bars:
        name = f"LNK-{tag}-{_mm(length)}x{_mm(_BAR_W)}x{_mm(_LOWER_T)}-AL6061"
        pose = frame((x, y, _LINK_PLATE_T), (0, 0, 1), _direction(angle))
        lowers.append(e.add(single(out, name, _lower_bar(length), pose), base))
    (j3, j4) = s.joints()
    coupler_len = math.dist(j3, j4)
    c_name = f"LNK-Coupler-{_mm(round(coupler_len))}x{_mm(_BAR_W)}x{_mm(_UPPER_T)}-AL6061"
    c_shape = bar(coupler_len, _BAR_W, _UPPER_T, _SHOULDER.d1 / 2 + SLIDE_FIT)
    c_pose = frame((*j3, _LINK_PLATE_T + _LOWER_T), (0, 0, 1), (j4[0] - j3[0], j4[1] - j3[1], 0.0))
    coupler = e.add(single(out, c_name, c_shape, c_pose), lowers[0])
    _linkage_screws(out, s, (base, *lowers, coupler), e)
    return e.finish(out, path)


def _direction(angle: float) -> tuple[float, float, float]:
    a = math.radians(angle)
    return (math.cos(a), math.sin(a), 0.0)


def _linkage_screws(out: _Writer, s: _LinkSpec, parts: tuple[str, ...], e: Expected) -> None:
    """Shoulder screws: through crank and rocker into the base, through the coupler into each.

    ``parts`` are the base, the crank, the rocker and the coupler.
    """
    base, crank, rocker, coupler = parts
    d1 = _mm(_SHOULDER.d1)
    long_name = f"SB-{d1}x{_mm(_LOWER_T)}-M5-ISO7379"
    short_name = f"SB-{d1}x{_mm(_UPPER_T)}-M5-ISO7379"
    long_p = out.product(long_name, shoulder_screw(_SHOULDER, _LOWER_T))
    short_p = out.product(short_name, shoulder_screw(_SHOULDER, _UPPER_T))
    top_lower = _LINK_PLATE_T + _LOWER_T
    for k, ((x, y), bar_name) in enumerate(zip(s.pivots(), (crank, rocker), strict=True)):
        name = out.place(long_p, frame((x, y, top_lower), (0, 0, -1)), f"{long_name}-{k + 1}")
        e.add(name, base, DOWN, [(name, base), (name, bar_name)])
    for k, ((x, y), bar_name) in enumerate(zip(s.joints(), (crank, rocker), strict=True)):
        name = out.place(short_p, frame((x, y, top_lower + _UPPER_T), (0, 0, -1)), f"{short_name}-{k + 1}")
        e.add(name, bar_name, DOWN, [(name, coupler), (name, bar_name)])


# --- toggle clamp --------------------------------------------------------------------------

_TC_FLOOR, _TC_CHEEK, _TC_GAP, _TC_HEIGHT = 4.0, 4.0, 12.0, 30.0  # U-channel (mm)
_TC_PIN = CLEVIS_PINS[6.0]  # ISO 2341 B 6 mm pivot pins (head 10 x 2)
_TC_LINK_T = 5.0  # link plate thickness
_TC_CAP = (10.0, 8.0, 5.0)  # push-on cap outside diameter, length, bore depth
_TC_ARM_H = 24.0  # clamp arm height; the pivots sit 8 mm below its top
_TC_SPINDLE = METRIC["M6"]  # spindle bolt and its lock nut
_TC_SPINDLE_LEN = 30.0  # ISO 4017 M6 x 30
_TC_ROD = (10.0, 40.0)  # handle rod diameter, length
_TC_GRIP = (18.0, 34.0, 30.0)  # grip outside diameter, length, bore depth


@dataclass(frozen=True)
class _ToggleSpec:
    """Seeded toggle clamp (mm): channel length, handle and arm pivot x, arm reach beyond."""

    length: float
    handle_x: float
    arm_x: float
    reach: float

    @property
    def pivot_z(self) -> float:
        """Height of both pivots (8 mm below the arm's top)."""
        return _TC_FLOOR + _TC_ARM_H - 8

    @property
    def outer(self) -> float:
        """Half the channel's outside width."""
        return _TC_GAP / 2 + _TC_CHEEK


def _toggle_spec(rng: Random, seed: int) -> _ToggleSpec:
    length = (60.0, 66.0, 72.0)[seed % 3]  # the channel's length names the design
    return _ToggleSpec(length, 14.0, length - rng.choice((14.0, 16.0)), rng.choice((36.0, 40.0, 44.0)))


def _toggle_base(s: _ToggleSpec) -> Any:
    """U-channel from x 0 to its length: floor, two cheeks with pivot bores along y, two
    mounting holes in the floor."""
    o, g = s.outer, _TC_GAP / 2
    floor = box((0, -o, 0), (s.length, o, _TC_FLOOR))
    cheeks = [box((0, lo, 0), (s.length, hi, _TC_HEIGHT)) for lo, hi in ((-o, -g), (g, o))]
    body = fuse(floor, *cheeks)
    r = _TC_PIN.d / 2 + SLIDE_FIT
    bores = [cylinder(r, 2 * o, (x, -o, s.pivot_z), (0, 1, 0)) for x in (s.handle_x, s.arm_x)]
    mount_x = (s.handle_x + s.arm_x) / 2
    return cut(body, *bores, cylinder(2.7, _TC_FLOOR, (mount_x, 0, 0)))


def _toggle_arm(s: _ToggleSpec) -> Any:
    """Clamp arm, origin on its pivot: between the cheeks on the floor, reaching past the end."""
    g = _TC_GAP / 2
    x0, x1 = s.arm_x - 8, s.length + s.reach
    body = box((x0, -g, _TC_FLOOR), (x1, g, _TC_FLOOR + _TC_ARM_H))
    bore = cylinder(_TC_PIN.d / 2 + SLIDE_FIT, _TC_GAP, (s.arm_x, -g, s.pivot_z), (0, 1, 0))
    tap = cylinder(_TC_SPINDLE.d / 2 + TAP_FIT, _TC_ARM_H, (x1 - 8, 0, _TC_FLOOR))
    return moved(cut(body, bore, tap), (-s.arm_x, 0, -s.pivot_z))


def _toggle_handle(s: _ToggleSpec) -> Any:
    """Handle, origin on its pivot: a block between the cheeks, a round rod standing on it."""
    g = _TC_GAP / 2
    top = _TC_HEIGHT + 6
    block = box((s.handle_x - 7, -g, _TC_FLOOR), (s.handle_x + 7, g, top))
    body = fuse(block, cylinder(_TC_ROD[0] / 2, _TC_ROD[1], (s.handle_x, 0, top)))
    bore = cylinder(_TC_PIN.d / 2 + SLIDE_FIT, _TC_GAP, (s.handle_x, -g, s.pivot_z), (0, 1, 0))
    return moved(cut(body, bore), (-s.handle_x, 0, -s.pivot_z))


def write_toggle_clamp(path: Path, seed: int = 0) -> GeneratedDesign:
    """An 11-part toggle clamp (channel, arm, handle, pins, link, caps, spindle, nut, grip)."""
    rng = seeded("toggle_clamp", seed)
    s = _toggle_spec(rng, seed)
    out = _Writer(f"Toggle-Clamp-Assy-{seed:03d}", rng)
    base_name = f"TC-Base-Channel-{_mm(s.length)}x{_mm(2 * s.outer)}-S235-Rev-A"
    base = single(out, base_name, _toggle_base(s), frame((0, 0, 0)))
    arm = single(out, "TC-Clamp-Arm-AL6061", _toggle_arm(s), frame((s.arm_x, 0, s.pivot_z)))
    handle = single(out, "TC-Handle-Lever-AL6061", _toggle_handle(s), frame((s.handle_x, 0, s.pivot_z)))
    e = Expected()
    e.add(arm, base, DOWN)
    e.add(handle, base, DOWN)
    _toggle_pivots(out, s, (base, arm, handle), e)
    x_sp, z_top = s.length + s.reach - 8, _TC_FLOOR + _TC_ARM_H
    nut = single(out, "NUT-M6-ISO4032-Zn", hex_nut(_TC_SPINDLE), frame((x_sp, 0, z_top)))
    bolt_shape = hex_head_screw(_TC_SPINDLE, _TC_SPINDLE_LEN)
    bolt_pose = frame((x_sp, 0, z_top + _TC_SPINDLE.nut[1]), (0, 0, -1))
    bolt = single(out, f"BLT-M6x{_mm(_TC_SPINDLE_LEN)}-ISO4017-Spindle", bolt_shape, bolt_pose)
    grip_d, grip_len, grip_bore = _TC_GRIP
    grip_shape = cut(cylinder(grip_d / 2, grip_len), cylinder(_TC_ROD[0] / 2 + SLIDE_FIT, grip_bore))
    rod_top = _TC_HEIGHT + 6 + _TC_ROD[1]
    grip = single(out, "GRP-Handle-Grip-D18-TPE-Red", grip_shape, frame((s.handle_x, 0, rod_top - grip_bore)))
    e.add(nut, arm, DOWN)
    e.add(bolt, arm, DOWN, [(bolt, arm), (bolt, nut)])
    e.add(grip, handle, DOWN, [(handle, grip)])
    return e.finish(out, path)


def _toggle_pivots(out: _Writer, s: _ToggleSpec, parts: tuple[str, str, str], e: Expected) -> None:
    """Headed pins from -y through the cheeks and the arm or handle (``parts``: base, arm,
    handle), the link plate on their ends outside the +y cheek, and a cap on each end."""
    base, *movers = parts
    pin_len = 2 * s.outer + _TC_LINK_T + _TC_CAP[2]
    pin_name = f"PIN-{_mm(_TC_PIN.d)}x{_mm(pin_len)}-ISO2341-B-Zn"
    pin_p = out.product(pin_name, clevis_pin(_TC_PIN, pin_len))
    cap_p = out.product("CAP-6mm-PushOn-Nylon", push_cap(_TC_PIN.d, *_TC_CAP))
    z, xs = s.pivot_z, (s.arm_x, s.handle_x)
    pins = []
    for k, (x, mover) in enumerate(zip(xs, movers, strict=True)):
        pin = out.place(pin_p, frame((x, -s.outer, z), (0, 1, 0)), f"{pin_name}-{k + 1}")
        pins.append(e.add(pin, base, (0.0, 1.0, 0.0), [(pin, base), (pin, mover)]))
    span = s.arm_x - s.handle_x
    link_shape = bar(span, 12.0, _TC_LINK_T, _TC_PIN.d / 2 + SLIDE_FIT)
    link_pose = frame((s.handle_x, s.outer, z), (0, 1, 0), (1, 0, 0))
    link = single(out, f"LNK-Toggle-Link-{_mm(span)}x12x{_mm(_TC_LINK_T)}-S235", link_shape, link_pose)
    e.add(link, pins[0], (0.0, -1.0, 0.0))
    for k, (x, pin) in enumerate(zip(xs, pins, strict=True)):
        cap_pose = frame((x, s.outer + _TC_LINK_T, z), (0, 1, 0))
        cap = out.place(cap_p, cap_pose, f"CAP-6mm-PushOn-Nylon-{k + 1}")
        e.add(cap, pin, (0.0, -1.0, 0.0), [(pin, link), (pin, cap)])
