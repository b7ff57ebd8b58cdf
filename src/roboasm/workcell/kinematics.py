"""Closed-form forward and inverse kinematics of Universal Robots arms (UR-10e by default).

numpy only. Conventions: the standard Denavit-Hartenberg table UR publishes,
``T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` with ``alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)``,
``a1 = a4 = a5 = a6 = 0`` and ``d2 = d3 = 0``; the base frame is DH frame 0 and the flange frame
is DH frame 6. Lengths in metres, angles in radians, poses as 4x4 homogeneous matrices.

Inverse kinematics is the geometric solution of K. P. Hawkins, *Analytic Inverse Kinematics for
the Universal Robots UR-5/UR-10 Arms* (Georgia Tech, 2013), as implemented in ros-industrial
``universal_robot/ur_kinematics/src/ur_kin.cpp``: shoulder pan from the wrist centre, wrist 2 from
the flange z-axis, wrist 3 from the flange orientation, then shoulder lift, elbow and wrist 1 as a
planar two-link problem. Re-derived in the base frame with two changes: every angle is an
``atan2`` of a well-conditioned pair (``acos`` loses half the digits next to +-1, and a rounding
error beyond +-1 gives NaN), and the free wrist-3 angle at the wrist singularity comes from a
reference configuration and is reported (``IKSolution.wrist_singular``). The branches are plain
float arithmetic (about 10 us for all eight; numpy vectors of eight measured 50 us); the
wrapping into the joint limits is vectorised.

Branches: ``branch = 4 * shoulder + 2 * wrist + elbow``, each bit 0 or 1 (see :func:`branch_of`):
*shoulder* is 1 when the wrist centre lies behind the shoulder pan plane (negative coordinate
along DH x1), *wrist* is 1 when ``sin q5 < 0``, *elbow* is 1 when ``sin q3 < 0``.

Joint limits of :data:`UR10E`: +-2 pi on every joint but the elbow, +-pi. UR's e-Series manual
lists +-360 deg for all six joints, but the elbow cannot physically turn past about +-180 deg (the
shoulder is in the way); ros-industrial ``ur_description/config/ur10e/joint_limits.yaml`` uses
+-180 deg for it, and so do we. Limits are data (:class:`URParams`), not code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from roboasm.errors import RoboasmError

__all__ = [
    "STEPS_SLACK",
    "UR10E",
    "IKError",
    "IKSolution",
    "Reason",
    "URParams",
    "branch_of",
    "forward",
    "joint_path",
    "joint_reaches",
    "link_frames",
    "reach_check",
    "solve_all",
    "solve_nearest",
]

Float = NDArray[np.float64]
Reason = Literal["beyond reach", "too close", "wrist singular", "joint limits"]

TWO_PI = 2.0 * math.pi
_TOL = 1e-9
"""Slack (m, rad) for the reach tests and for wrapping angles into the joint limits."""
_SINGULAR = 1e-8
"""``|sin q5|`` below which the wrist is singular (about sqrt(eps): the error of either formula)."""
_COINCIDENT = 1e-7
"""Shoulder side offset (m) or ``|sin q3|`` below which two roots are one (pose error < 1e-13)."""

STEPS_SLACK = 1e-9
"""Taken off a path's length in steps before rounding up: a path of exactly k steps has k steps,
however the last bits of its length fell."""

_COS_ALPHA = np.array([0.0, 1.0, 1.0, 0.0, 0.0, 1.0])
_SIN_ALPHA = np.array([1.0, 0.0, 0.0, 1.0, -1.0, 0.0])
_CA, _SA = tuple(_COS_ALPHA.tolist()), tuple(_SIN_ALPHA.tolist())


@dataclass(frozen=True)
class URParams:
    """DH lengths (m) and joint limits (rad) of a UR arm; the alphas are common to every UR model."""

    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float
    lower: tuple[float, ...] = (-TWO_PI,) * 6
    upper: tuple[float, ...] = (TWO_PI,) * 6
    name: str = "UR"

    def __post_init__(self) -> None:
        if len(self.lower) != 6 or len(self.upper) != 6:
            raise ValueError(f"{self.name}: lower and upper need 6 joint limits each")
        if any(lo >= hi for lo, hi in zip(self.lower, self.upper, strict=True)):
            raise ValueError(f"{self.name}: every lower limit must be below its upper limit")
        if self.a2 * self.a3 <= 0:
            raise ValueError(f"{self.name}: a2 and a3 must be non-zero with the same sign")

    @property
    def d(self) -> Float:
        """DH offsets d1..d6 (m)."""
        return np.array([self.d1, 0.0, 0.0, self.d4, self.d5, self.d6])

    @property
    def a(self) -> Float:
        """DH lengths a1..a6 (m)."""
        return np.array([0.0, self.a2, self.a3, 0.0, 0.0, 0.0])

    @cached_property
    def limits(self) -> tuple[Float, Float]:
        """Lower and upper joint limits as read-only arrays (6,)."""
        lower, upper = np.array(self.lower), np.array(self.upper)
        lower.flags.writeable = upper.flags.writeable = False
        return lower, upper

    @property
    def wrist_reach(self) -> float:
        """Largest distance of the wrist centre (DH origin 5) from the shoulder (DH origin 1)."""
        return math.hypot(self.d4, abs(self.a2) + abs(self.a3) + self.d5)


UR10E = URParams(
    d1=0.1807,
    a2=-0.6127,
    a3=-0.57155,
    d4=0.17415,
    d5=0.11985,
    d6=0.11655,
    lower=(-TWO_PI, -TWO_PI, -math.pi, -TWO_PI, -TWO_PI, -TWO_PI),
    upper=(TWO_PI, TWO_PI, math.pi, TWO_PI, TWO_PI, TWO_PI),
    name="UR-10e",
)
"""The UR-10e: UR's published DH table; elbow +-pi, the other joints +-2 pi."""


class IKSolution(NamedTuple):
    """One inverse-kinematics solution: joint angles (6,), its branch (0..7), singular wrist."""

    q: Float
    branch: int
    wrist_singular: bool = False


class IKError(RoboasmError):
    """No configuration within the joint limits puts the flange on the target.

    ``reason`` is one of :data:`Reason`; ``distance`` and ``limit`` (m) say by how much a reach
    test failed (``None`` for the other reasons); ``target`` is the 4x4 flange pose asked for.
    """

    def __init__(
        self,
        reason: Reason,
        target: Float,
        detail: str,
        distance: float | None = None,
        limit: float | None = None,
    ) -> None:
        self.reason: Reason = reason
        self.target = np.array(target, dtype=np.float64)
        self.detail = detail
        self.distance = distance
        self.limit = limit
        super().__init__(f"{reason}: {detail}")


def _dh(q: Float, p: URParams) -> Float:
    """DH link transforms ``T_{i-1,i}``, shape (..., 6, 4, 4), for joint angles of shape (..., 6)."""
    c, s, a = np.cos(q), np.sin(q), p.a
    t = np.zeros((*q.shape, 4, 4))
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 2], t[..., 0, 3] = c, -s * _COS_ALPHA, s * _SIN_ALPHA, a * c
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 2], t[..., 1, 3] = s, c * _COS_ALPHA, -c * _SIN_ALPHA, a * s
    t[..., 2, 1], t[..., 2, 2], t[..., 2, 3] = _SIN_ALPHA, _COS_ALPHA, p.d
    t[..., 3, 3] = 1.0
    return t


def link_frames(q: ArrayLike, params: URParams = UR10E) -> Float:
    """Base frame and DH frames 1..6 in the base frame: shape (..., 7, 4, 4) for q of shape (..., 6)."""
    links = _dh(_joints(q, batch=True), params)
    frames = np.empty((*links.shape[:-3], 7, 4, 4))
    frames[..., 0, :, :] = np.eye(4)
    for i in range(6):
        frames[..., i + 1, :, :] = frames[..., i, :, :] @ links[..., i, :, :]
    return frames


def forward(q: ArrayLike, params: URParams = UR10E) -> Float:
    """Base-to-flange pose: (4, 4) for q of shape (6,), (..., 4, 4) for q of shape (..., 6).

    One configuration is composed in plain float arithmetic (a dozen numpy calls on 4x4 arrays
    cost several times more); a batch, vectorised through :func:`link_frames`.
    """
    j = np.asarray(q, dtype=np.float64)
    if j.ndim != 1:
        return link_frames(j, params)[..., 6, :, :]
    return np.array(_forward_one(_joints(j).tolist(), params))


def _forward_one(q: list[float], p: URParams) -> list[list[float]]:
    """Base-to-flange pose of one configuration: the DH product, one frame at a time, as floats."""
    ax = by = cz = 1.0  # the columns a, b, c and the origin t of the frame so far
    ay = az = bx = bz = cx = cy = tx = ty = tz = 0.0
    lengths, offsets = (0.0, p.a2, p.a3, 0.0, 0.0, 0.0), (p.d1, 0.0, 0.0, p.d4, p.d5, p.d6)
    for qi, a, d, ca, sa in zip(q, lengths, offsets, _CA, _SA, strict=True):
        c, s = math.cos(qi), math.sin(qi)
        # columns of Rz(q) Tz(d) Tx(a) Rx(alpha): x = (c, s, 0), y = (-s ca, c ca, sa), z = (s sa, -c sa, ca)
        tx, ty, tz = (
            tx + a * (ax * c + bx * s) + d * cx,
            ty + a * (ay * c + by * s) + d * cy,
            tz + a * (az * c + bz * s) + d * cz,
        )
        nx = (ax * c + bx * s, ay * c + by * s, az * c + bz * s)
        ny = (-ax * s + bx * c, -ay * s + by * c, -az * s + bz * c)
        bx, by, bz, cx, cy, cz = (
            ny[0] * ca + cx * sa,
            ny[1] * ca + cy * sa,
            ny[2] * ca + cz * sa,
            -ny[0] * sa + cx * ca,
            -ny[1] * sa + cy * ca,
            -ny[2] * sa + cz * ca,
        )
        ax, ay, az = nx
    return [[ax, bx, cx, tx], [ay, by, cy, ty], [az, bz, cz, tz], [0.0, 0.0, 0.0, 1.0]]


def branch_of(q: ArrayLike, params: URParams = UR10E) -> int:
    """The IK branch (0..7) a configuration lies on, as :func:`solve_all` numbers them."""
    j = _joints(q)
    q23, q234 = j[1] + j[2], j[1] + j[2] + j[3]
    along_x1 = params.a2 * math.cos(j[1]) + params.a3 * math.cos(q23) + params.d5 * math.sin(q234)
    return 4 * int(along_x1 < 0) + 2 * int(math.sin(j[4]) < 0) + int(math.sin(j[2]) < 0)


def reach_check(target: ArrayLike, params: URParams = UR10E) -> None:
    """Cheap proof of unreachability from the wrist centre alone; raises :class:`IKError`.

    The wrist centre (DH origin 5, ``d6`` behind the flange along its z-axis) must lie outside
    the cylinder of radius ``d4`` around the base axis (exact condition for a shoulder pan angle)
    and within :attr:`URParams.wrist_reach` of the shoulder (necessary condition). Passing does
    not prove reachability: the solver still tests the elbow and the joint limits per branch.
    """
    t = _pose(target)
    wc = t[:3, 3] - params.d6 * t[:3, 2]
    radial = math.hypot(wc[0], wc[1])
    if radial < params.d4 - _TOL:
        msg = f"wrist centre {radial:.4f} m from the base axis, the arm cannot come closer than d4"
        raise IKError("too close", t, f"{msg} = {params.d4:.4f} m", radial, params.d4)
    dist = math.hypot(radial, wc[2] - params.d1)
    if dist > params.wrist_reach + _TOL:
        msg = f"wrist centre {dist:.4f} m from the shoulder, max reach {params.wrist_reach:.4f} m"
        raise IKError("beyond reach", t, msg, dist, params.wrist_reach)


def _shoulder_pan(wc: list[float], p: URParams) -> list[tuple[int, float]]:
    """Shoulder bit and q1 of each root; a single root when the wrist centre is on the d4 cylinder."""
    side = math.sqrt(max(wc[0] ** 2 + wc[1] ** 2 - p.d4**2, 0.0))
    base = math.atan2(wc[1], wc[0])
    sides = ((0, side), (1, -side)) if side >= _COINCIDENT else ((0, 0.0),)
    return [(bit, base + math.atan2(p.d4, s)) for bit, s in sides]


def _wrist(r: list[list[float]], q1: float, q6_ref: float) -> list[tuple[int, float, float, float, bool]]:
    """Wrist bit, q5, q6, q234 and singular of each wrist root (one when singular) for pan q1."""
    c1, s1 = math.cos(q1), math.sin(q1)
    c5 = r[0][2] * s1 - r[1][2] * c1  # flange z . DH z1
    s5 = math.hypot(r[0][2] * c1 + r[1][2] * s1, r[2][2])
    singular = s5 < _SINGULAR
    roots = []
    for bit, sign in ((0, 1.0), (1, -1.0))[: 1 if singular else 2]:
        y6, x6 = -(r[0][1] * s1 - r[1][1] * c1) * sign, (r[0][0] * s1 - r[1][0] * c1) * sign
        q6 = q6_ref if singular else math.atan2(y6, x6)
        a, b, c = c5 * math.cos(q6), -c5 * math.sin(q6), -sign * s5  # DH x4 in the flange frame
        x4 = [row[0] * a + row[1] * b + row[2] * c for row in r]
        q234 = math.atan2(x4[2], x4[0] * c1 + x4[1] * s1)
        roots.append((bit, math.atan2(sign * s5, c5), q6, q234, singular))
    return roots


def _elbow(x: float, y: float, p: URParams) -> list[tuple[int, float, float]]:
    """Elbow bit, q2 and q3 of each root of the two-link arm reaching (x, y); none out of span."""
    r2, k = x * x + y * y, 2.0 * p.a2 * p.a3
    if not (abs(p.a2 - p.a3) - _TOL) ** 2 <= r2 <= (abs(p.a2 + p.a3) + _TOL) ** 2:
        return []
    s3 = math.sqrt(max(((p.a2 + p.a3) ** 2 - r2) * (r2 - (p.a2 - p.a3) ** 2), 0.0)) / k
    c3 = (r2 - p.a2**2 - p.a3**2) / k
    roots = []
    for bit, s in ((0, s3), (1, -s3)) if s3 >= _COINCIDENT else ((0, 0.0),):
        roots.append((bit, math.atan2(y, x) - math.atan2(p.a3 * s, p.a2 + p.a3 * c3), math.atan2(s, c3)))
    return roots


class _Geometric(NamedTuple):
    """Branches of the arm ignoring joint limits: angles (n, 6), branch numbers, singular flags."""

    q: Float
    branch: list[int]
    singular: list[bool]


def _geometric(t: Float, p: URParams, q6_ref: float) -> _Geometric:
    """Every geometric solution (angles not yet wrapped); raises IKError if none spans."""
    r = t[:3, :3].tolist()
    wc = (t[:3, 3] - p.d6 * t[:3, 2]).tolist()
    rows, branches, flags, spans = [], [], [], []
    for sh, q1 in _shoulder_pan(wc, p):
        c1, s1 = math.cos(q1), math.sin(q1)
        for wr, q5, q6, q234, singular in _wrist(r, q1, q6_ref):
            x = wc[0] * c1 + wc[1] * s1 - p.d5 * math.sin(q234)
            y = wc[2] + p.d5 * math.cos(q234) - p.d1
            spans.append(math.hypot(x, y))
            for el, q2, q3 in _elbow(x, y, p):
                rows.append((q1, q2, q3, q234 - q2 - q3, q5, q6))
                branches.append(4 * sh + 2 * wr + el)
                flags.append(singular)
    if not rows:
        raise _elbow_failure(t, p, spans)
    return _Geometric(np.array(rows), branches, flags)


def _elbow_failure(t: Float, p: URParams, spans: list[float]) -> IKError:
    """The error for a target the two-link arm cannot span on any branch."""
    far, near = abs(p.a2 + p.a3), abs(p.a2 - p.a3)
    r = min(spans, key=lambda s: max(s - far, near - s))
    what = f"wrist-1 axis {r:.4f} m from the shoulder-lift axis"
    if r > far:
        return IKError("beyond reach", t, f"{what}, the arm spans {far:.4f} m", r, far)
    return IKError("too close", t, f"{what}, the arm folds to {near:.4f} m", r, near)


def _wrap(q: Float, ref: Float, p: URParams) -> tuple[Float, NDArray[np.bool_]]:
    """Per joint, the 2 pi-representative closest to ``ref`` within the limits; and which rows fit."""
    lower, upper = p.limits
    q = q + TWO_PI * np.floor((ref - q) / TWO_PI + 0.5)
    q += TWO_PI * ((q < lower - _TOL).astype(np.float64) - (q > upper + _TOL))
    fits = np.asarray(((q >= lower - _TOL) & (q <= upper + _TOL)).all(axis=1), dtype=np.bool_)
    return np.minimum(np.maximum(q, lower), upper), fits


def _solve(t: Float, p: URParams, ref: Float, allow_singular: bool) -> _Geometric:
    """The distinct solutions within the limits, each joint closest to ``ref``; or IKError."""
    reach_check(t, p)
    geo = _geometric(t, p, float(ref[5]))
    q, keep = _wrap(geo.q, ref, p)
    if not keep.any():
        raise IKError("joint limits", t, _limits_detail(geo.q, p))
    keep &= np.array(geo.singular) <= allow_singular
    if not keep.any():
        raise IKError("wrist singular", t, "sin q5 = 0 on every branch within the limits")
    rows = np.flatnonzero(keep).tolist()
    return _Geometric(q[rows], [geo.branch[i] for i in rows], [geo.singular[i] for i in rows])


def _limits_detail(raw: Float, p: URParams) -> str:
    """Which joint keeps each geometric solution out of the limits, as one line."""
    lower, upper = p.limits
    parts = []
    for row in raw:
        w = (row - lower) % TWO_PI + lower  # smallest representative not below the lower limit
        j = int(np.argmax(w - upper))
        parts.append(f"q{j + 1}={w[j]:+.3f} not in [{lower[j]:+.3f}, {upper[j]:+.3f}]")
    return f"{len(raw)} geometric solutions, none within the {p.name} limits: " + "; ".join(parts)


def solve_all(
    target: ArrayLike,
    params: URParams = UR10E,
    q_ref: ArrayLike | None = None,
    allow_singular: bool = True,
) -> list[IKSolution]:
    """Every branch reaching ``target`` (base-to-flange, 4x4) within the joint limits, by branch.

    Each joint angle is the 2 pi-representative within the limits closest to ``q_ref`` (zeros by
    default), whose q6 is also taken at a wrist singularity. Branches that coincide exactly on a
    singularity are listed once, under the lower number. Never empty: raises
    :class:`IKError`. ``allow_singular=False`` drops the singular-wrist solutions.
    """
    ref = np.zeros(6) if q_ref is None else _joints(q_ref)
    sol = _solve(_pose(target), params, ref, allow_singular)
    return [IKSolution(q, b, s) for q, b, s in zip(sol.q, sol.branch, sol.singular, strict=True)]


def solve_nearest(
    target: ArrayLike,
    q_ref: ArrayLike,
    params: URParams = UR10E,
    weights: ArrayLike | None = None,
    allow_singular: bool = True,
) -> IKSolution:
    """The solution closest to ``q_ref``: least ``sum((weights * (q - q_ref)) ** 2)``, weights 1.

    Every branch and every 2 pi-representative within the limits is considered (the distance is
    separable, so the per-joint closest representative is optimal). Raises :class:`IKError`.
    """
    ref = _joints(q_ref)
    w = np.ones(6) if weights is None else np.asarray(weights, dtype=np.float64)
    sol = _solve(_pose(target), params, ref, allow_singular)
    i = int(np.argmin(np.sum((w * (sol.q - ref)) ** 2, axis=1)))
    return IKSolution(sol.q[i], sol.branch[i], sol.singular[i])


def joint_reaches(params: URParams = UR10E, tool_length: float = 0.0) -> Float:
    """Upper bound (m) of the distance from joint i's axis of any point moved by joint i, (6,).

    Counts the DH chain beyond the joint (offsets along the joint's own axis excluded) plus
    ``tool_length``, the radius of a ball around the flange origin holding tool and payload. Add
    the links' radius to it when the collision shapes are thick.
    """
    a2, a3, tail = abs(params.a2), abs(params.a3), params.d5 + params.d6 + tool_length
    r = [a2 + a3 + params.d4 + tail, a2 + a3 + tail, a3 + tail, tail, params.d6 + tool_length, tool_length]
    return np.array(r)


def joint_path(q0: ArrayLike, q1: ArrayLike, step: float, reach: ArrayLike | None = None) -> Float:
    """Waypoints (n + 1, 6) of a linear joint move, no point moving more than ``step`` m between two.

    ``n = ceil(sum_i |dq_i| * r_i / step - STEPS_SLACK)`` (at least 1), ``r_i`` from ``reach`` (default
    :func:`joint_reaches` of the UR-10e, no tool): a point's speed is at most
    ``sum_i |dq_i| * r_i``, so every segment moves every point by at most ``step``.
    """
    if not step > 0:
        raise ValueError(f"step must be positive, got {step}")
    a, b = _joints(q0), _joints(q1)
    r = joint_reaches() if reach is None else np.asarray(reach, dtype=np.float64)
    n = max(1, math.ceil(float(np.sum(np.abs(b - a) * r)) / step - STEPS_SLACK))
    path = a + (b - a) * np.linspace(0.0, 1.0, n + 1)[:, None]
    path[-1] = b
    return path


def _pose(target: ArrayLike) -> Float:
    """A finite 4x4 matrix as float64, or ValueError."""
    t = np.asarray(target, dtype=np.float64)
    if t.shape != (4, 4) or not np.isfinite(t).all():
        raise ValueError(f"target must be a finite 4x4 pose matrix, got shape {t.shape}")
    return t


def _joints(q: ArrayLike, batch: bool = False) -> Float:
    """Finite joint angles of shape (6,) (or (..., 6) with ``batch``) as float64, or ValueError."""
    j = np.asarray(q, dtype=np.float64)
    if (j.shape[-1:] != (6,) or (not batch and j.ndim != 1)) or not np.isfinite(j).all():
        raise ValueError(f"joint angles must be 6 finite values, got shape {j.shape}")
    return j
