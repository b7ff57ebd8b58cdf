"""IK along a path gives what ``solve_nearest`` gives one target at a time, errors included."""

from __future__ import annotations

import numpy as np
import pytest

from roboasm.workcell import kinematics
from roboasm.workcell.ik_along import nearest_along


def _one_by_one(targets: np.ndarray, q_ref: np.ndarray) -> tuple[list[np.ndarray], str | None]:
    out, ref = [], q_ref
    try:
        for t in targets:
            ref = kinematics.solve_nearest(t, ref).q
            out.append(ref)
    except kinematics.IKError as exc:
        return out, str(exc)
    return out, None


def _along(targets: np.ndarray, q_ref: np.ndarray) -> tuple[list[np.ndarray], str | None]:
    out = []
    try:
        out.extend(nearest_along(targets, q_ref))
    except kinematics.IKError as exc:
        return out, str(exc)
    return out, None


def _same(targets: np.ndarray, q_ref: np.ndarray) -> str | None:
    (a, error_a), (b, error_b) = _one_by_one(targets, q_ref), _along(targets, q_ref)
    assert error_a == error_b and len(a) == len(b)
    if a:
        assert np.abs(np.array(a) - np.array(b)).max() < 1e-9
    return error_a


def test_joint_lines_are_solved_as_one_target_at_a_time() -> None:
    rng = np.random.default_rng(0)
    for _ in range(60):
        q0 = rng.uniform(-3, 3, 6)
        line = q0 + np.linspace(0, 1, 30)[:, None] * rng.uniform(-0.6, 0.6, 6)
        assert _same(kinematics.forward(line), q0 + rng.normal(0, 0.05, 6)) is None


def test_a_path_leaving_the_workspace_fails_at_the_same_target_with_the_same_error() -> None:
    rng = np.random.default_rng(1)
    reasons = set()
    for _ in range(120):
        q0 = rng.uniform(-3, 3, 6)
        start = kinematics.forward(q0)
        end = start[:3, 3] * rng.uniform(0.0, 2.5) + rng.normal(0, 0.3, 3)
        targets = np.repeat(start[None], 30, axis=0)
        targets[:, :3, 3] = start[:3, 3] + np.linspace(0, 1, 30)[:, None] * (end - start[:3, 3])
        error = _same(targets, q0)
        reasons.add(None if error is None else error.split(":")[0])
    assert {None, "beyond reach", "too close"} <= reasons


def test_a_singular_wrist_on_the_way_takes_the_reference_wrist_angle() -> None:
    q = np.array([0.3, -1.2, 1.4, -1.7, 0.0, 0.2])
    targets = kinematics.forward(np.stack([q + 1e-3, q, q - 1e-3]))
    solved = list(nearest_along(targets, q + 2e-3))
    assert solved[1][5] == pytest.approx(solved[0][5])
    assert _same(targets, q + 2e-3) is None


def test_a_stretched_elbow_on_the_way_is_one_root_as_one_at_a_time() -> None:
    q = np.array([0.3, -1.2, 0.0, -1.7, 0.8, 0.2])
    targets = kinematics.forward(np.stack([q + 1e-3, q, q - 1e-3]))
    assert _same(targets, q + 2e-3) is None


def test_a_line_of_whole_steps_has_that_many_whatever_its_last_bits() -> None:
    """A 10 cm line at the 2 mm linear step is 50 steps (51 waypoints) from any start, though its
    length in floats is a hair above or below 0.1 m."""
    from roboasm.workcell import motion

    arm, rng = motion.ArmModel("r", np.eye(4)), np.random.default_rng(4)
    flange_to_tcp = np.eye(4)
    counts = set()
    for _ in range(40):
        q0 = np.array([0.3, -1.2, 1.4, -1.7, -1.5, 0.2]) + rng.normal(0, 0.05, 6)
        start = kinematics.forward(q0)
        end = start.copy()
        direction = rng.normal(size=3)
        end[:3, 3] += 0.1 * direction / np.linalg.norm(direction)
        counts.add(len(motion.linear_waypoints(arm, start, end, flange_to_tcp, q0)))
    assert counts == {51}
