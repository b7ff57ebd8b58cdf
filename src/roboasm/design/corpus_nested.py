"""A corpus kind whose STEP tree nests sub-assemblies two deep, as a designer's drive module would.

:func:`write_drive_module`: the tree is

- ``BP-Drive-Base-...`` (the base plate)
- ``SA-Pillow-Block-Assy``: the pillow block housing and the 608ZZ pressed into its seat along x
- two ISO 4762 screws through the housing's foot into the plate
- ``SA-Output-Shaft-Assy``: the shaft through the bearing, a DIN 705 collar against the housing's
  far face with its set screw, and ``SA-Pulley-Hub-Assy`` (a GT2 timing pulley against the
  bearing's inner ring with its set screw) nested inside it.

Each sub-assembly has its own frame (a non-identity placement under its parent) and each part a
non-identity placement in its sub-assembly; part names are listed in tree (depth-first) order.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from random import Random
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.corpus_hardware import (
    BEARINGS,
    COLLARS,
    METRIC,
    PRESS_FIT,
    SLIDE_FIT,
    TAP_FIT,
    Expected,
    bearing,
    collar,
    frame,
    gear_outline,
    moved,
    polygon_prism,
    seeded,
    set_screw,
    socket_head_screw,
)
from roboasm.design.generators import DOWN, GeneratedDesign, _mm, _Writer
from roboasm.design.step_writer import box, cut, cylinder, fuse

__all__ = ["SUBASSEMBLIES", "write_drive_module"]

SUBASSEMBLIES = {
    "SA-Pillow-Block-Assy": None,
    "SA-Output-Shaft-Assy": None,
    "SA-Pulley-Hub-Assy": "SA-Output-Shaft-Assy",
}
"""The sub-assembly nodes :func:`write_drive_module` writes -> the node each sits in (None: root)."""

_BRG = BEARINGS["608"]  # 8 x 22 x 7
_AXIS_Z = 22.0  # shaft axis above the housing's foot
_HOUSING = (20.0, 40.0, 36.0)  # along the shaft, across, high
_FOOT = (64.0, 8.0)  # foot width across the shaft, thickness
_FOOT_SCREW = METRIC["M5"]  # ISO 4762 M5 through the housing's foot
_FOOT_SCREW_LEN = 16.0  # ISO 4762 M5 x 16: 8 mm foot, 8 mm into the plate
_PLATE_T = 12.0  # base plate: 10 mm tapped holes
_RELIEF_R = 7.0  # housing bore on the far side of the seat: the shaft passes without touching
_COLLAR = COLLARS[8.0]  # DIN 705 d 8: 16 mm outside, 8 mm wide, M5 set screw
_COLLAR_SET_LEN = 5.0  # ISO 4026 M5 x 5
_GT2_PITCH = 2.0  # GT2 belt pitch (mm); 20 teeth, 8 mm bore (common catalogue pulley)
_GT2_TEETH = 20  # GT2 20T: about 12.7 mm pitch diameter
_PULLEY = (16.0, 7.0, 1.0, 7.0)  # hub diameter, hub length, flange thickness, toothed width
_PULLEY_SET = METRIC["M3"]  # the pulley hub's set screw
_PULLEY_SET_LEN = 4.0  # ISO 4026 M3 x 4


@dataclass(frozen=True)
class _DriveSpec:
    """Seeded drive module (mm): plate size, housing position along x, shaft stub past the collar."""

    plate: tuple[float, float]
    housing_x: float
    stub: float

    @property
    def pulley_len(self) -> float:
        """Hub, two flanges and the toothed width."""
        return _PULLEY[1] + 2 * _PULLEY[2] + _PULLEY[3]

    @property
    def shaft(self) -> tuple[float, float]:
        """Shaft x span in the housing frame: from past the collar to the pulley's end."""
        half = _HOUSING[0] / 2
        return (-half - _COLLAR.width - self.stub, half + self.pulley_len)


def _drive_spec(rng: Random) -> _DriveSpec:
    plate = rng.choice(((140.0, 90.0), (120.0, 90.0), (150.0, 100.0)))
    return _DriveSpec(plate, rng.choice((-20.0, -10.0, 0.0)), rng.choice((2.0, 4.0, 6.0)))


Node = tuple[Any, NDArray[np.float64]]
"""A sub-assembly: its XCAF label and the design pose of its frame."""


class _Tree:
    """Places parts and sub-assemblies by their design poses, under the root or a sub-assembly."""

    def __init__(self, out: _Writer) -> None:
        self.out = out
        self.e = Expected()

    def part(self, parent: Node | None, product: Any, pose: NDArray[np.float64], name: str) -> str:
        """Place ``product`` at design ``pose`` in ``parent`` (None: the root); return ``name``."""
        if parent is None:
            return self.out.place(product, pose, name)
        self.out.w.instance(parent[0], product, _relative(parent[1], pose), name)
        self.out.names.append(name)
        return name

    def one(self, parent: Node | None, name: str, shape: Any, pose: NDArray[np.float64]) -> str:
        """Place a one-off part (product and instance both called ``name``)."""
        return self.part(parent, self.out.product(name, shape), pose, name)

    def node(self, name: str, pose: NDArray[np.float64]) -> Node:
        """A new, empty sub-assembly product whose frame will sit at design ``pose``."""
        return self.out.w.assembly(name), pose

    def attach(self, parent: Node | None, node: Node, name: str) -> None:
        """Instance the filled sub-assembly ``node`` in ``parent`` (call it after its parts, so the
        tree's depth-first order is the order the names were recorded in)."""
        if parent is None:
            self.out.w.instance(self.out.w.root, node[0], self.out.frame @ node[1], name)
        else:
            self.out.w.instance(parent[0], node[0], _relative(parent[1], node[1]), name)


def _relative(parent: NDArray[np.float64], pose: NDArray[np.float64]) -> NDArray[np.float64]:
    """``pose`` expressed in the frame ``parent`` (both design poses)."""
    return np.asarray(np.linalg.solve(parent, pose), dtype=np.float64)


def _base_plate(s: _DriveSpec) -> Any:
    """Plate centred on its origin, top at z = 12: tapped holes under the housing's foot."""
    px, py = s.plate
    body = box((-px / 2, -py / 2, 0), (px / 2, py / 2, _PLATE_T))
    depth = _FOOT_SCREW_LEN - _FOOT[1] + 2
    r = _FOOT_SCREW.d / 2 + TAP_FIT
    taps = [cylinder(r, depth, (s.housing_x, y, _PLATE_T - depth)) for y in _foot_ys()]
    mounts = [
        cylinder(3.3, _PLATE_T, (sx * (px / 2 - 8), sy * (py / 2 - 8), 0)) for sx in (-1, 1) for sy in (-1, 1)
    ]
    return cut(body, *taps, *mounts)


def _foot_ys() -> tuple[float, float]:
    return (-_FOOT[0] / 2 + 6, _FOOT[0] / 2 - 6)


def _housing() -> Any:
    """Pillow block, origin on the shaft axis: bearing seat from +x, relief bore, foot with holes."""
    hx, hy, hz = _HOUSING
    body = box((-hx / 2, -hy / 2, -_AXIS_Z), (hx / 2, hy / 2, hz - _AXIS_Z))
    foot = box((-hx / 2, -_FOOT[0] / 2, -_AXIS_Z), (hx / 2, _FOOT[0] / 2, _FOOT[1] - _AXIS_Z))
    seat_x = hx / 2 - _BRG.width
    seat = cylinder(_BRG.outer / 2 + PRESS_FIT, _BRG.width, (seat_x, 0, 0), (1, 0, 0))
    relief = cylinder(_RELIEF_R, seat_x + hx / 2, (-hx / 2, 0, 0), (1, 0, 0))
    holes = [cylinder(_FOOT_SCREW.hole / 2, _FOOT[1], (0, y, -_AXIS_Z)) for y in _foot_ys()]
    return cut(fuse(body, foot), seat, relief, *holes)


def _pulley() -> Any:
    """GT2 20-tooth pulley along z: hub (radial M3 tapped hole along +x), flange, teeth, flange."""
    hub_d, hub_l, flange, teeth_w = _PULLEY
    module = _GT2_PITCH / np.pi
    teeth = polygon_prism(gear_outline(module, _GT2_TEETH), teeth_w)
    parts = [
        cylinder(hub_d / 2, hub_l + flange),
        moved(teeth, (0, 0, hub_l + flange)),
        cylinder(hub_d / 2, flange, (0, 0, hub_l + flange + teeth_w)),
    ]
    body = fuse(*parts)
    length = hub_l + 2 * flange + teeth_w
    tap = cylinder(_PULLEY_SET.d / 2 + TAP_FIT, hub_d / 2, (0, 0, hub_l / 2), (1, 0, 0))
    return cut(body, cylinder(_BRG.d / 2 + SLIDE_FIT, length), tap)


def write_drive_module(path: Path, seed: int = 0) -> GeneratedDesign:
    """A 10-part drive module in a STEP tree with three sub-assemblies (one inside another)."""
    rng = seeded("drive_module", seed)
    s = _drive_spec(rng)
    out = _Writer(f"Drive-Module-Assy-{seed:03d}", rng)
    tree = _Tree(out)
    e = tree.e
    px, py = s.plate
    plate_name = f"BP-Drive-Base-{_mm(px)}x{_mm(py)}x{_mm(_PLATE_T)}-AL6061"
    plate = tree.one(None, plate_name, _base_plate(s), frame((0, 0, 0)))
    axis = (s.housing_x, 0.0, _PLATE_T + _AXIS_Z)
    block = tree.node("SA-Pillow-Block-Assy", frame(axis, (1, 0, 0)))
    housing = tree.one(block, "HSG-Pillow-Block-608-AL6061", _housing(), frame(axis))
    seat = (axis[0] + _HOUSING[0] / 2 - _BRG.width, 0.0, axis[2])
    brg = tree.one(block, "BRG-608ZZ", bearing(_BRG), frame(seat, (1, 0, 0)))
    tree.attach(None, block, "SA-Pillow-Block-Assy")
    e.add(housing, plate)  # it could slide on along x, too
    e.add(brg, housing, (-1.0, 0.0, 0.0), [(brg, housing)])
    screw_name = f"SHCS-M5x{_mm(_FOOT_SCREW_LEN)}-ISO4762-12.9"
    screw_p = out.product(screw_name, socket_head_screw(_FOOT_SCREW, _FOOT_SCREW_LEN))
    for k, y in enumerate(_foot_ys()):
        at = (s.housing_x, y, _PLATE_T + _FOOT[1])
        name = tree.part(None, screw_p, frame(at, (0, 0, -1)), f"{screw_name}-{k + 1}")
        e.add(name, plate, DOWN, [(name, plate), (name, housing)])
    _shaft_assembly(tree, s, axis, brg)
    return e.finish(out, path)


def _shaft_assembly(tree: _Tree, s: _DriveSpec, axis: tuple[float, float, float], brg: str) -> None:
    """The output shaft sub-assembly: shaft, collar and set screw, and the pulley sub-assembly.

    The collar and the pulley may go on before the shaft too: no direction is expected of them.
    """
    e = tree.e
    x0, x1 = s.shaft
    start = (axis[0] + x0, 0.0, axis[2])
    node = tree.node("SA-Output-Shaft-Assy", frame(start, (1, 0, 0), (0, 0, 1)))
    shaft_name = f"AX-8mm-SS303-Rod-L{_mm(x1 - x0)}"
    shaft = tree.one(node, shaft_name, cylinder(_BRG.d / 2, x1 - x0), frame(start, (1, 0, 0)))
    c_at = (axis[0] - _HOUSING[0] / 2 - _COLLAR.width, 0.0, axis[2])
    clr = tree.one(node, "CLR-8mm-DIN705-A-Zn", collar(_COLLAR), frame(c_at, (1, 0, 0), (0, 0, 1)))
    set_at = (c_at[0] + _COLLAR.width / 2, 0.0, axis[2] + _COLLAR.d / 2 + SLIDE_FIT + _COLLAR_SET_LEN)
    set_shape = set_screw(METRIC[_COLLAR.screw], _COLLAR_SET_LEN)
    c_set = tree.one(node, f"SHSS-M5x{_mm(_COLLAR_SET_LEN)}-ISO4026", set_shape, frame(set_at, (0, 0, -1)))
    p_at = (axis[0] + _HOUSING[0] / 2, 0.0, axis[2])
    hub = tree.node("SA-Pulley-Hub-Assy", frame(p_at, (1, 0, 0), (0, 1, 0)))
    pulley = tree.one(hub, "PUL-GT2-20T-8mm-Bore-AL", _pulley(), frame(p_at, (1, 0, 0), (0, 0, 1)))
    p_set_at = (p_at[0] + _PULLEY[1] / 2, 0.0, axis[2] + _BRG.d / 2 + SLIDE_FIT + _PULLEY_SET_LEN)
    p_set_shape = set_screw(_PULLEY_SET, _PULLEY_SET_LEN)
    p_set_name = f"SHSS-M3x{_mm(_PULLEY_SET_LEN)}-ISO4026"
    p_set = tree.one(hub, p_set_name, p_set_shape, frame(p_set_at, (0, 0, -1)))
    tree.attach(node, hub, "SA-Pulley-Hub-Assy")
    tree.attach(None, node, "SA-Output-Shaft-Assy")
    e.add(shaft, brg, fits=[(shaft, brg)])
    e.add(clr, shaft, fits=[(shaft, clr)])
    e.add(c_set, clr, DOWN, [(c_set, clr)])
    e.add(pulley, shaft, fits=[(shaft, pulley)])
    e.add(p_set, pulley, DOWN, [(p_set, pulley)])
