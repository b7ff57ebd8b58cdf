"""The estimated times of the URScript programs: each motion's, each robot's cycle, its waits.

Cycle time (:attr:`UrExport.cycle_seconds`): per robot, its own motion time plus the settle time
after each IO action, *not* counting the time it waits for the other robot, which is
:attr:`UrExport.wait_seconds` (the rest of the serialised cell cycle, :attr:`UrExport.cell_seconds`).
A joint move takes the trapezoidal time of its largest joint delta at ``joint_speed`` /
``joint_accel``, a linear move that of its TCP travel at its speed and ``linear_accel``; pure
reorientation, blending and the handshakes' own latency are not counted.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from roboasm.export.urscript_options import UrOptions

__all__ = ["joint_seconds", "linear_seconds", "move_seconds", "wait_seconds"]

Mat = NDArray[np.float64]


def move_seconds(distance: float, speed: float, accel: float) -> float:
    """Time of a trapezoidal (triangular when short) velocity profile over ``distance``."""
    if distance <= 0.0:
        return 0.0
    if distance >= speed * speed / accel:
        return distance / speed + speed / accel
    return 2.0 * math.sqrt(distance / accel)


def joint_seconds(start: Mat, end: Mat, o: UrOptions) -> float:
    """Time of a ``movej`` from joints ``start`` to ``end``: that of its largest joint delta."""
    return move_seconds(float(np.max(np.abs(end - start))), o.joint_speed, o.joint_accel)


def linear_seconds(start: Mat, end: Mat, speed: float, o: UrOptions) -> float:
    """Time of a ``movel`` from TCP pose ``start`` to ``end`` at ``speed``: that of its travel."""
    return move_seconds(float(np.linalg.norm(end[:3, 3] - start[:3, 3])), speed, o.linear_accel)


def wait_seconds(busy: dict[str, float]) -> dict[str, float]:
    """Per robot, the time it waits for the others: the robots never move at once."""
    return {name: sum(busy.values()) - seconds for name, seconds in busy.items()}
