"""Motion planning for one arm: targets to joints, joint paths and straight-line paths.

Joint moves are interpolated so that no point of the arm (tool and held part included) moves
more than :data:`STEP` between checked waypoints, below half the thinnest obstacle in the cell.
Linear moves interpolate the TCP (2 mm, 1 degree) and solve IK at each waypoint from the last
one; a joint jumping more than :data:`MAX_JUMP` between waypoints is a singularity.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import JointLimitError, SingularityError, UnreachableError
from roboasm.types import Pose
from roboasm.workcell import ik_along, kinematics

__all__ = [
    "LINEAR_ANGLE",
    "LINEAR_STEP",
    "MAX_JUMP",
    "STEP",
    "ArmModel",
    "candidates",
    "check_limits",
    "joint_waypoints",
    "linear_waypoints",
    "solve",
]

STEP = 0.004
"""Largest motion (m) of any point of the arm between two checked waypoints."""
LINEAR_STEP = 0.002
LINEAR_ANGLE = math.radians(1.0)
MAX_JUMP = 0.2

Mat = NDArray[np.float64]


class ArmModel:
    """One robot's fixed geometry: base pose and the flange-to-TCP transform of its tool."""

    def __init__(self, name: str, base: Mat, params: kinematics.URParams = kinematics.UR10E) -> None:
        self.name, self.base, self.params = name, base, params
        self._base_inv = np.linalg.inv(base)

    def flange_target(self, tcp_world: Mat, flange_to_tcp: Mat) -> Mat:
        """The flange pose, in the base frame, that puts the TCP at ``tcp_world`` (4, 4), or
        at each of a stack of them (n, 4, 4)."""
        return self._base_inv @ tcp_world @ np.linalg.inv(flange_to_tcp)

    def shoulder_distance(self, tcp_world: Mat) -> float:
        """Distance of a world point from the shoulder (base z axis at height d1)."""
        local = self._base_inv @ tcp_world
        return float(np.linalg.norm(local[:3, 3] - np.array([0.0, 0.0, self.params.d1])))


def check_limits(arm: ArmModel, q: Sequence[float] | NDArray[np.float64]) -> None:
    """Raise JointLimitError for the first joint outside its limits."""
    lower, upper = arm.params.lower, arm.params.upper
    for k, value in enumerate(q):
        if not lower[k] - 1e-9 <= value <= upper[k] + 1e-9:
            raise JointLimitError(arm.name, k + 1, float(value), lower[k], upper[k])


def solve(
    arm: ArmModel, tcp_world: Mat, flange_to_tcp: Mat, q_ref: Sequence[float] | NDArray[np.float64]
) -> NDArray[np.float64]:
    """Joints that put the TCP at ``tcp_world``, nearest ``q_ref``; UnreachableError otherwise."""
    target = arm.flange_target(tcp_world, flange_to_tcp)
    try:
        return np.asarray(kinematics.solve_nearest(target, np.asarray(q_ref, dtype=float), arm.params).q)
    except kinematics.IKError as exc:
        raise _unreachable(arm, tcp_world, flange_to_tcp, exc) from None


def _unreachable(
    arm: ArmModel, tcp_world: Mat, flange_to_tcp: Mat, exc: kinematics.IKError
) -> UnreachableError:
    """The model-facing error for a TCP target the IK could not reach."""
    reach = arm.params.wrist_reach + float(np.linalg.norm(flange_to_tcp[:3, 3])) + arm.params.d6
    pose = Pose.from_matrix(tcp_world)
    return UnreachableError(arm.name, pose, arm.shoulder_distance(tcp_world), reach, exc.reason)


def candidates(
    arm: ArmModel, tcp_world: Mat, flange_to_tcp: Mat, q_ref: Sequence[float] | NDArray[np.float64]
) -> list[NDArray[np.float64]]:
    """Every IK solution for the TCP target, nearest to ``q_ref`` first; UnreachableError if none."""
    solve(arm, tcp_world, flange_to_tcp, q_ref)  # raises the informative error when unreachable
    ref = np.asarray(q_ref, dtype=float)
    target = arm.flange_target(tcp_world, flange_to_tcp)
    found = [np.asarray(s.q) for s in kinematics.solve_all(target, arm.params, q_ref=ref)]
    return sorted(found, key=lambda q: float(np.sum((q - ref) ** 2)))


def joint_waypoints(
    q0: Sequence[float] | NDArray[np.float64], q1: Sequence[float] | NDArray[np.float64], tool_length: float
) -> NDArray[np.float64]:
    """Waypoints from ``q0`` to ``q1`` with no arm point moving more than :data:`STEP` per step."""
    reach = kinematics.joint_reaches(tool_length=tool_length)
    return kinematics.joint_path(np.asarray(q0, dtype=float), np.asarray(q1, dtype=float), STEP, reach)


def linear_waypoints(
    arm: ArmModel, start_tcp: Mat, end_tcp: Mat, flange_to_tcp: Mat, q0: Sequence[float]
) -> NDArray[np.float64]:
    """Joint waypoints for a straight TCP line, staying on the current IK branch."""
    distance = float(np.linalg.norm(end_tcp[:3, 3] - start_tcp[:3, 3]))
    angle = _angle(start_tcp[:3, :3], end_tcp[:3, :3])
    n = max(1, math.ceil(max(distance / LINEAR_STEP, angle / LINEAR_ANGLE) - kinematics.STEPS_SLACK))
    path = [np.asarray(q0, dtype=float)]
    tcps = _line(start_tcp, end_tcp, n)
    solutions = ik_along.nearest_along(arm.flange_target(tcps, flange_to_tcp), path[0], arm.params)
    for k, tcp in enumerate(tcps, start=1):
        try:
            q = next(solutions)
        except kinematics.IKError as exc:
            raise _unreachable(arm, tcp, flange_to_tcp, exc) from None
        jump = np.abs(q - path[-1])
        if float(jump.max()) > MAX_JUMP:
            raise SingularityError(arm.name, k, int(jump.argmax()) + 1, float(jump.max()))
        path.append(q)
    return np.array(path)


def _angle(r0: Mat, r1: Mat) -> float:
    cos = (float(np.trace(r0.T @ r1)) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, cos)))


def _line(a: Mat, b: Mat, n: int) -> NDArray[np.float64]:
    """The poses at ``k / n`` of the way from ``a`` to ``b``, k = 1..n, (n, 4, 4): position lerp,
    rotation slerp; computed at once for the whole line."""
    t = np.arange(1, n + 1) / n
    qa, qb = np.array(Pose.from_matrix(a).quaternion), np.array(Pose.from_matrix(b).quaternion)
    out = np.zeros((n, 4, 4))
    out[:, :3, :3] = _rotations(_slerp(qa, qb, t))
    out[:, :3, 3] = (1 - t)[:, None] * a[:3, 3] + t[:, None] * b[:3, 3]
    out[:, 3, 3] = 1.0
    return out


def _slerp(qa: NDArray[np.float64], qb: NDArray[np.float64], t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternions (len(t), 4) along the shorter arc from ``qa`` to ``qb`` (nearly equal ones
    are lerped: the arc's sine would lose the digits)."""
    dot = float(qa @ qb)
    if dot < 0:
        qb, dot = -qb, -dot
    if dot > 0.9995:
        q = qa + t[:, None] * (qb - qa)
    else:
        theta = math.acos(dot)
        q = (np.sin((1 - t) * theta)[:, None] * qa + np.sin(t * theta)[:, None] * qb) / math.sin(theta)
    unit: NDArray[np.float64] = q / np.linalg.norm(q, axis=1, keepdims=True)
    return unit


def _rotations(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4) (w, x, y, z), as
    :meth:`Pose.rotation_matrix` gives them."""
    w, x, y, z = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )
