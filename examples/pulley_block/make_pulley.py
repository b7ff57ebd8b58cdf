"""Generate the bundled pulley block as a STEP assembly (``pulley_block.step``).

A vertical drive shaft in a shaft-support block, with a V-belt pulley on it, clamped by a flat
washer, a lock washer and an M12 hex nut on the shaft's upper end. Realistic dimensions in
millimetres: a 12 mm shaft with a 20 mm collar, a 60 mm pulley, DIN 125 / DIN 127 washers and a
DIN 934 nut (19 mm across flats). Every part is modelled at its own origin (its bottom face, axis
along local z) and placed by a non-identity location; the shaft and the pulley sit in a
sub-assembly. Fits have small clearances: the shaft sits in the block's bore with 0.025 mm radial
clearance, the pulley, washers and nut on the shaft with 0.025 mm.

The design frame (the block's own frame) has z up from the block's bottom face and the shaft on
the z axis; everything goes on from above. The file's root frame differs from it on purpose: the
block is placed off the origin and turned, so readers must re-express poses in its frame.

Run: ``python examples/pulley_block/make_pulley.py [OUT.step]``.
"""

from __future__ import annotations

import sys
from pathlib import Path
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

HERE = Path(__file__).resolve().parent

NAMES = {
    "block": "Shaft-Support-Block-SSB-12-Cast-Aluminium",
    "shaft": "Drive-Shaft-12mm-Collared-M12-Threaded-End",
    "pulley": "V-Belt-Pulley-60mm-Single-Groove-12mm-Bore",
    "washer": "Flat-Washer-DIN125-M12-Zinc",
    "lock_washer": "Split-Lock-Washer-DIN127-M12",
    "nut": "Hex-Nut-DIN934-M12-Class-8",
}

SHAFT_R = 6.0  # 12 mm shaft (the thread is modelled as a plain cylinder)
FIT = 0.025  # radial clearance of every bore on the shaft
BLOCK_X, BLOCK_Y, BLOCK_H = 80.0, 50.0, 40.0
JOURNAL = 35.0  # shaft length inside the block, from the shaft's end to its collar
COLLAR_R, COLLAR_H = 10.0, 5.0
UPPER = 48.0  # shaft length above the collar: pulley, washers, nut and 12.5 mm to spare
PULLEY_R, PULLEY_H = 30.0, 20.0
WASHER_R, WASHER_H = 12.0, 2.5
LOCK_R, LOCK_H = 10.5, 3.0
NUT_AF, NUT_H = 19.0, 10.0


def block() -> Any:
    """Shaft-support block: a bore through its middle and two mounting holes."""
    body = box((-BLOCK_X / 2, -BLOCK_Y / 2, 0), (BLOCK_X / 2, BLOCK_Y / 2, BLOCK_H))
    bore = cylinder(SHAFT_R + FIT, BLOCK_H)
    holes = [cylinder(4.5, BLOCK_H, (sx * 30, 0, 0)) for sx in (-1, 1)]
    return cut(body, bore, *holes)


def shaft() -> Any:
    """Journal (local z 0 .. 35) into the block, a 5 mm collar, then the threaded upper end."""
    journal = cylinder(SHAFT_R, JOURNAL)
    collar = cylinder(COLLAR_R, COLLAR_H, (0, 0, JOURNAL))
    upper = cylinder(SHAFT_R, UPPER, (0, 0, JOURNAL + COLLAR_H))
    return fuse(journal, collar, upper)


def pulley() -> Any:
    """60 x 20 mm pulley with one 8 mm wide, 4 mm deep belt groove and a 12 mm bore."""
    groove = cut(cylinder(PULLEY_R, 8, (0, 0, 6)), cylinder(PULLEY_R - 4, 8, (0, 0, 6)))
    return cut(cylinder(PULLEY_R, PULLEY_H), groove, cylinder(SHAFT_R + FIT, PULLEY_H))


def washer() -> Any:
    """DIN 125 flat washer, 24 mm across, 2.5 mm thick."""
    return cut(cylinder(WASHER_R, WASHER_H), cylinder(SHAFT_R + FIT, WASHER_H))


def lock_washer() -> Any:
    """DIN 127 split lock washer as a plain ring, 21 mm across, 3 mm thick (the split is left out)."""
    return cut(cylinder(LOCK_R, LOCK_H), cylinder(SHAFT_R + FIT, LOCK_H))


def nut() -> Any:
    """DIN 934 M12 hex nut, 19 mm across flats, 10 mm thick, origin on its bearing face."""
    return cut(hex_prism(NUT_AF, NUT_H), cylinder(SHAFT_R + FIT, NUT_H))


def design_poses() -> dict[str, NDArray[np.float64]]:
    """Pose of every instance in the design frame (mm): a stack along the z axis."""
    shaft_z = BLOCK_H - JOURNAL  # the collar rests on the block's top face
    pulley_z = BLOCK_H + COLLAR_H  # the pulley rests on the collar
    washer_z = pulley_z + PULLEY_H
    lock_z = washer_z + WASHER_H
    nut_z = lock_z + LOCK_H
    return {
        "block": np.eye(4),
        "shaft_assembly": transform((0, 0, shaft_z)),
        "shaft": transform((0, 0, shaft_z)),
        "pulley": transform((0, 0, pulley_z)),
        "washer": transform((0, 0, washer_z)),
        "lock_washer": transform((0, 0, lock_z)),
        "nut": transform((0, 0, nut_z)),
    }


# The file's root frame: the block is placed off the origin and turned about z and x.
BASE_IN_FILE = transform((-60.0, 25.0, 10.0), rotation((0, 0, 1), -30) @ rotation((1, 0, 0), 90))


def build(out: Path) -> None:
    """Build the assembly and write it to ``out``."""
    w = StepAssemblyWriter("Pulley-Block")
    shapes = {
        "block": block(),
        "shaft": shaft(),
        "pulley": pulley(),
        "washer": washer(),
        "lock_washer": lock_washer(),
        "nut": nut(),
    }
    prod = {key: w.product(NAMES[key], shape) for key, shape in shapes.items()}
    world = {k: BASE_IN_FILE @ v for k, v in design_poses().items()}

    def rel(parent: str | None, child: str) -> NDArray[np.float64]:
        return world[child] if parent is None else np.linalg.inv(world[parent]) @ world[child]

    w.instance(w.root, prod["block"], rel(None, "block"))
    shaft_asm = w.assembly("Shaft-Assembly")
    w.instance(shaft_asm, prod["shaft"], rel("shaft_assembly", "shaft"))
    w.instance(shaft_asm, prod["pulley"], rel("shaft_assembly", "pulley"))
    w.instance(w.root, shaft_asm, rel(None, "shaft_assembly"))
    for key in ("washer", "lock_washer", "nut"):
        w.instance(w.root, prod[key], rel(None, key))
    w.write(out)


if __name__ == "__main__":
    build(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "pulley_block.step")
