"""Seeded synthetic STEP assemblies with random names, for tests, evaluation and benchmarks.

A base plate with a grid of stations, in seeded order: a dowel pin in a blind hole (press fit), or
a hex bolt standing head down in a hex pocket with a washer on the plate and a nut on the bolt
(0.05 mm clearances), so everything goes in from above. Exactly N parts, for evaluation and
benchmarks that grow N. Part names are random (seeded): nothing may rely on recognising them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from random import Random
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.geometry import place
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

__all__ = ["SyntheticDesign", "random_name", "write_synthetic"]

_SYLLABLES = (
    "ka",
    "lo",
    "mi",
    "ve",
    "tor",
    "zan",
    "qui",
    "ro",
    "bex",
    "dul",
    "pra",
    "sen",
    "vo",
    "ny",
    "gar",
)
_PITCH = 30.0
_MAX_COLS = 4
_PLATE_T = 10.0
_BOLT_R, _BOLT_L = 3.0, 20.0
_HEAD_AF, _HEAD_H = 9.0, 3.0
_PIN_R, _PIN_L, _PIN_DEPTH = 3.0, 16.0, 8.0
_FIT = 0.05
_PRESS = 0.02


@dataclass(frozen=True)
class SyntheticDesign:
    """What was written: the file, the part count and the random names of the kinds."""

    path: Path
    parts: int
    stations: int
    names: dict[str, str]


def random_name(rng: Random) -> str:
    """A CAD-like random name, e.g. ``Votorka-4821-Dulsen``."""
    return f"{_word(rng)}-{rng.randint(100, 9999)}-{_word(rng)}"


def _word(rng: Random) -> str:
    return "".join(rng.choice(_SYLLABLES) for _ in range(rng.randint(2, 3))).capitalize()


def _grid(stations: int) -> tuple[int, int]:
    """Columns (along x) and rows (along y): at most 4 columns, so the plate stays 120 mm wide for the
    plate gripper and grows along y, where both robots of the default cell (bases along x) reach
    every station alike."""
    cols = max(1, min(_MAX_COLS, math.ceil(math.sqrt(stations))))
    return cols, max(1, math.ceil(stations / cols))


def _kinds(n_parts: int, rng: Random) -> list[str]:
    """Station kinds in grid order: bolt stations take 3 parts, pin stations 1, exactly ``n_parts - 1``."""
    bolts = (n_parts - 1) // 4 or (1 if n_parts >= 4 else 0)
    kinds = ["bolt"] * bolts + ["pin"] * (n_parts - 1 - 3 * bolts)
    rng.shuffle(kinds)
    return kinds


def _plate(cols: int, rows: int, kinds: list[str], below: bool) -> Any:
    """The base plate: through holes (bolts from below), hex pockets (from above) or blind pin holes."""
    plate = box((0, 0, 0), (cols * _PITCH, rows * _PITCH, _PLATE_T))
    tools = []
    for k, kind in enumerate(kinds):
        x, y = _xy(k, cols)
        if kind == "pin":
            tools.append(cylinder(_PIN_R + _PRESS, _PIN_DEPTH, (x, y, _PLATE_T - _PIN_DEPTH)))
        elif below:
            tools.append(cylinder(_BOLT_R + _FIT, _PLATE_T, (x, y, 0)))
        else:
            pocket = hex_prism(_HEAD_AF + 2 * _FIT, _HEAD_H, z0=_PLATE_T - _HEAD_H)
            tools.append(place(pocket, transform((x, y, 0))))
    return cut(plate, *tools)


def _xy(k: int, cols: int) -> tuple[float, float]:
    return (k % cols + 0.5) * _PITCH, (k // cols + 0.5) * _PITCH


def _shapes(cols: int, rows: int, kinds: list[str], below: bool) -> dict[str, Any]:
    return {
        "plate": _plate(cols, rows, kinds, below),
        "bolt": fuse(hex_prism(_HEAD_AF, _HEAD_H, z0=-_HEAD_H), cylinder(_BOLT_R, _BOLT_L)),
        "washer": cut(cylinder(6, 1.5), cylinder(_BOLT_R + _FIT, 1.5)),
        "nut": cut(hex_prism(10, 5), cylinder(_BOLT_R + _FIT, 5)),
        "pin": cylinder(_PIN_R, _PIN_L),
    }


def _station(kind: str, below: bool) -> list[tuple[str, NDArray[np.float64]]]:
    """(part kind, pose on the plate) of one station; a bolt's head is at its origin, shank up."""
    top = _PLATE_T
    if kind == "pin":
        return [("pin", transform((0, 0, top - _PIN_DEPTH)))]
    bolt = transform((0, 0, 0)) if below else transform((0, 0, top))
    return [("bolt", bolt), ("washer", transform((0, 0, top))), ("nut", transform((0, 0, top + 1.5)))]


def write_synthetic(
    path: Path, n_parts: int, seed: int = 0, *, bolts_from_below: bool = False
) -> SyntheticDesign:
    """Write an assembly of exactly ``n_parts`` parts (a plate, pins, bolt-washer-nut sets) to ``path``.

    Bolts stand head down in hex pockets on the plate's top face, so everything goes in from above;
    ``bolts_from_below`` gives the classic through-bolt instead (its bolts go in upward).
    """
    if n_parts < 2:
        raise ValueError(f"a synthetic design needs at least 2 parts, got {n_parts}")
    rng = Random(seed)
    names = {kind: random_name(rng) for kind in ("assembly", "plate", "bolt", "washer", "nut", "pin")}
    kinds = _kinds(n_parts, rng)
    cols, rows = _grid(len(kinds))
    w = StepAssemblyWriter(names["assembly"])
    shapes = _shapes(cols, rows, kinds, bolts_from_below)
    products: dict[str, Any] = {}
    plate = transform((10, -5, 0), rotation((0, 0, 1), 30))
    w.instance(w.root, w.product(names["plate"], shapes["plate"]), plate)
    for k, kind in enumerate(kinds):
        x, y = _xy(k, cols)
        for part, pose in _station(kind, bolts_from_below):
            product = products.get(part) or products.setdefault(part, w.product(names[part], shapes[part]))
            w.instance(w.root, product, plate @ transform((x, y, 0)) @ pose, f"{names[part]}-{k + 1}")
    w.write(path)
    return SyntheticDesign(path, n_parts, len(kinds), names)
