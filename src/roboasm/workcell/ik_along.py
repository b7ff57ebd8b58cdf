"""Inverse kinematics along a path: :func:`~roboasm.workcell.kinematics.solve_nearest` at each of
many targets, each from the solution before it, with the branch arithmetic done for all at once.

A straight TCP line is solved at every 2 mm; one solve costs a few hundred microseconds of Python,
most of it the eight branches. Here the branches of every target are computed as numpy arrays in
one pass, with the same formulas as :mod:`~roboasm.workcell.kinematics`; the choice of the
nearest solution, which depends on the previous one, stays a short loop. Targets where the
closed form needs its special cases (wrist singular, two roots coinciding, out of reach) go to
:func:`~roboasm.workcell.kinematics.solve_nearest` itself, which also raises its errors.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from roboasm.workcell import kinematics
from roboasm.workcell.kinematics import _COINCIDENT, _SINGULAR, _TOL, UR10E, URParams, _joints, _wrap

__all__ = ["nearest_along"]

Float = NDArray[np.float64]


def nearest_along(targets: Float, q_ref: ArrayLike, params: URParams = UR10E) -> Iterator[Float]:
    """For each base-to-flange target (n, 4, 4) in turn, the solution nearest the one before it
    (``q_ref`` for the first), as :func:`~roboasm.workcell.kinematics.solve_nearest` gives it.

    A generator: it raises :class:`~roboasm.workcell.kinematics.IKError` at the first target
    without a solution, after yielding the ones before it.
    """
    if not len(targets):
        return
    raw, ok, special = _branches(np.asarray(targets, dtype=np.float64), params)
    ref = _joints(q_ref)
    for k, target in enumerate(targets):
        chosen = None if special[k] else _nearest(raw[k][ok[k]], ref, params)
        ref = kinematics.solve_nearest(target, ref, params).q if chosen is None else chosen
        yield ref


def _nearest(candidates: Float, ref: Float, params: URParams) -> Float | None:
    """The candidate (wrapped next to ``ref``, within the limits) nearest ``ref``; None if none fits."""
    if not len(candidates):
        return None
    q, fits = _wrap(candidates, ref, params)
    if not fits.any():
        return None
    inside = q[fits]
    return np.asarray(inside[int(np.argmin(np.sum((inside - ref) ** 2, axis=1)))])


def _branches(t: Float, p: URParams) -> tuple[Float, NDArray[np.bool_], NDArray[np.bool_]]:
    """Every geometric solution of each target: angles (n, 8, 6) by branch number, which span
    (n, 8), and which targets need the scalar solver's special cases (n,)."""
    r, wc = t[:, :3, :3], t[:, :3, 3] - p.d6 * t[:, :3, 2]
    radial = np.hypot(wc[:, 0], wc[:, 1])
    special = (radial < p.d4 - _TOL) | (np.hypot(radial, wc[:, 2] - p.d1) > p.wrist_reach + _TOL)
    side = np.sqrt(np.maximum(wc[:, 0] ** 2 + wc[:, 1] ** 2 - p.d4**2, 0.0))
    special |= side < _COINCIDENT
    q1 = np.arctan2(wc[:, 1], wc[:, 0])[:, None] + np.arctan2(p.d4, np.stack([side, -side], axis=1))
    c1, s1 = np.cos(q1), np.sin(q1)  # (n, shoulder)
    q5, q6, q234, singular = _wrist(r, c1, s1)
    special |= singular
    x = (wc[:, 0, None] * c1 + wc[:, 1, None] * s1)[..., None] - p.d5 * np.sin(q234)
    y = wc[:, 2, None, None] + p.d5 * np.cos(q234) - p.d1
    q2, q3, spans, coincident = _elbow(x, y, p)
    special |= coincident
    shape = q2.shape  # (n, shoulder, wrist, elbow)
    q4 = q234[..., None] - q2 - q3
    angles = (q1[:, :, None, None], q2, q3, q4, q5[..., None], q6[..., None])
    raw = np.stack([np.broadcast_to(a, shape) for a in angles], axis=-1).reshape(len(t), 8, 6)
    return raw, np.broadcast_to(spans, shape).reshape(len(t), 8), special


def _wrist(r: Float, c1: Float, s1: Float) -> tuple[Float, Float, Float, NDArray[np.bool_]]:
    """q5, q6, q234 per shoulder and wrist root (n, 2, 2), and which targets are singular (n,)."""
    c5 = r[:, 0, 2, None] * s1 - r[:, 1, 2, None] * c1
    s5 = np.hypot(r[:, 0, 2, None] * c1 + r[:, 1, 2, None] * s1, r[:, 2, 2, None])
    sign = np.array([1.0, -1.0])
    y6 = -(r[:, 0, 1, None] * s1 - r[:, 1, 1, None] * c1)[..., None] * sign
    x6 = (r[:, 0, 0, None] * s1 - r[:, 1, 0, None] * c1)[..., None] * sign
    q6 = np.arctan2(y6, x6)
    a, b, c = c5[..., None] * np.cos(q6), -c5[..., None] * np.sin(q6), -sign * s5[..., None]
    x4 = [
        r[:, i, 0, None, None] * a + r[:, i, 1, None, None] * b + r[:, i, 2, None, None] * c for i in range(3)
    ]
    q234 = np.arctan2(x4[2], x4[0] * c1[..., None] + x4[1] * s1[..., None])
    q5 = np.arctan2(sign * s5[..., None], c5[..., None])
    singular: NDArray[np.bool_] = np.asarray((s5 < _SINGULAR).any(axis=1))
    return q5, q6, q234, singular


def _elbow(x: Float, y: Float, p: URParams) -> tuple[Float, Float, NDArray[np.bool_], NDArray[np.bool_]]:
    """q2, q3 per root (..., 2), which spans (...), and which targets have coinciding roots (n,)."""
    r2, k = x * x + y * y, 2.0 * p.a2 * p.a3
    spans = ((abs(p.a2 - p.a3) - _TOL) ** 2 <= r2) & (r2 <= (abs(p.a2 + p.a3) + _TOL) ** 2)
    s3 = np.sqrt(np.maximum(((p.a2 + p.a3) ** 2 - r2) * (r2 - (p.a2 - p.a3) ** 2), 0.0)) / k
    c3 = (r2 - p.a2**2 - p.a3**2) / k
    s = s3[..., None] * np.array([1.0, -1.0])
    q2 = np.arctan2(y, x)[..., None] - np.arctan2(p.a3 * s, p.a2 + p.a3 * c3[..., None])
    q3 = np.arctan2(s, c3[..., None])
    coincident: NDArray[np.bool_] = np.asarray((spans & (s3 < _COINCIDENT)).reshape(len(x), -1).any(axis=1))
    return q2, q3, spans[..., None], coincident
