"""Closed-form UR-10e kinematics: forward against a generic DH product, IK round trips, edge cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roboasm.workcell.kinematics import (
    UR10E,
    IKError,
    URParams,
    branch_of,
    forward,
    joint_path,
    joint_reaches,
    link_frames,
    reach_check,
    solve_all,
    solve_nearest,
)

DH_D = [0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655]
DH_A = [0.0, -0.6127, -0.57155, 0.0, 0.0, 0.0]
DH_ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]
LOWER, UPPER = np.array(UR10E.lower), np.array(UR10E.upper)


def dh_matrix(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """The textbook standard DH transform Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_product(q: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    for i in range(6):
        t = t @ dh_matrix(q[i], DH_D[i], DH_A[i], DH_ALPHA[i])
    return t


def position_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3]))


def rotation_error(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation between two frames, well conditioned near zero."""
    chord = np.linalg.norm(a[:3, :3] - b[:3, :3]) / (2.0 * math.sqrt(2.0))
    return 2.0 * math.asin(min(1.0, chord))


def same_pose(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    return position_error(a, b) < tol and rotation_error(a, b) < tol


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(LOWER, UPPER, size=(n, 6))


def regular(q: np.ndarray, margin: float = 0.05) -> bool:
    """Away from the wrist, elbow and shoulder singularities."""
    frames = link_frames(q)
    wrist_centre = frames[5, :3, 3]
    shoulder_side = math.hypot(*wrist_centre[:2]) ** 2 - UR10E.d4**2
    return abs(math.sin(q[4])) > margin and abs(math.sin(q[2])) > margin and shoulder_side > margin**2


# -- forward ---------------------------------------------------------------------------------------


def test_forward_matches_generic_dh_product() -> None:
    qs = random_q(np.random.default_rng(1), 200)
    for q in qs:
        np.testing.assert_allclose(forward(q), dh_product(q), atol=1e-12)
    np.testing.assert_allclose(forward(qs), np.stack([dh_product(q) for q in qs]), atol=1e-12)


def test_home_pose_by_hand() -> None:
    # q = 0: the arm is stretched along -x (a2 + a3), d4 and d6 point along -y, d5 points down.
    home = forward(np.zeros(6))
    np.testing.assert_allclose(home[:3, 3], [-1.18425, -0.2907, 0.06085], atol=1e-12)
    np.testing.assert_allclose(home[:3, :3], [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12)


def test_link_frames_are_the_partial_products() -> None:
    q = random_q(np.random.default_rng(2), 1)[0]
    frames = link_frames(q)
    assert frames.shape == (7, 4, 4)
    np.testing.assert_allclose(frames[0], np.eye(4))
    np.testing.assert_allclose(frames[1][:3, 3], [0.0, 0.0, 0.1807], atol=1e-12)
    partial = np.eye(4)
    for i in range(6):
        partial = partial @ dh_matrix(q[i], DH_D[i], DH_A[i], DH_ALPHA[i])
        np.testing.assert_allclose(frames[i + 1], partial, atol=1e-12)
    assert link_frames(np.zeros((3, 2, 6))).shape == (3, 2, 7, 4, 4)


# -- inverse: round trips --------------------------------------------------------------------------


def test_round_trip_1000_random_configurations() -> None:
    qs = random_q(np.random.default_rng(3), 1000)
    for q in qs:
        target = forward(q)
        solutions = solve_all(target)
        assert solutions
        for s in solutions:
            assert same_pose(forward(s.q), target), (q, s)
            assert np.all(s.q >= LOWER) and np.all(s.q <= UPPER)
        own = [s for s in solutions if s.branch == branch_of(q)]
        assert len(own) == 1
        assert np.max(angle_diff(own[0].q, q)) < 1e-7


def test_solve_nearest_returns_the_configuration_itself() -> None:
    qs = [q for q in random_q(np.random.default_rng(4), 600) if regular(q)]
    assert len(qs) > 300
    for q in qs:
        best = solve_nearest(forward(q), q)
        np.testing.assert_allclose(best.q, q, atol=1e-7)  # the very representative, not only mod 2 pi
        assert best.branch == branch_of(q)
        assert not best.wrist_singular


def test_generic_pose_has_eight_distinct_branches() -> None:
    q = np.array([0.4, -1.2, 1.5, -1.9, -1.3, 0.6])
    solutions = solve_all(forward(q))
    assert [s.branch for s in solutions] == list(range(8))
    qs = np.stack([s.q for s in solutions])
    assert min(np.max(np.abs(qs[i] - qs[j])) for i in range(8) for j in range(i)) > 0.1


def test_representatives_follow_the_reference() -> None:
    q = np.array([5.0, -1.2, 1.5, -5.5, -1.3, 4.0])
    target = forward(q)
    near_zero = solve_all(target)
    assert len(near_zero) == 8 and all(np.all(np.abs(s.q[[0, 3, 5]]) <= math.pi + 1e-9) for s in near_zero)
    near_q = next(s for s in solve_all(target, q_ref=q) if s.branch == branch_of(q))
    np.testing.assert_allclose(near_q.q, q, atol=1e-9)


def test_the_closest_representative_outside_the_limits_gives_way_to_the_next() -> None:
    q = np.array([0.3, -1.2, 3.0, -1.9, -1.3, 0.6])
    ref = q.copy()
    ref[0], ref[2] = 6.2, -3.0  # nearest to 6.2 is 0.3 + 2 pi > 2 pi; to -3.0 is 3.0 - 2 pi < -pi
    own = next(s for s in solve_all(forward(q), q_ref=ref) if s.branch == branch_of(q))
    np.testing.assert_allclose(own.q, q, atol=1e-9)


def test_weights_change_the_nearest_branch() -> None:
    q = np.array([0.4, -1.2, 1.5, -1.9, -1.3, 0.6])
    solutions = solve_all(forward(q))
    ref = solutions[5].q + 0.3  # close to branch 5 in every joint
    assert solve_nearest(forward(q), ref).branch == 5
    other = solutions[4].q
    ref[0] = other[0]  # move the shoulder pan onto branch 4 and weigh it a thousand times more
    weights = [1000.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    picked = solve_nearest(forward(q), ref, weights=weights)
    assert abs(picked.q[0] - other[0]) < 1e-9


# -- inverse: unreachable --------------------------------------------------------------------------


def pose_at(position: list[float]) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = position
    return t


def test_target_two_metres_away_is_beyond_reach() -> None:
    target = pose_at([2.0, 0.0, 0.1807])
    with pytest.raises(IKError) as err:
        solve_nearest(target, np.zeros(6))
    assert err.value.reason == "beyond reach"
    assert err.value.distance == pytest.approx(math.hypot(2.0, 0.11655), abs=1e-9)
    assert err.value.limit == pytest.approx(math.hypot(0.17415, 0.6127 + 0.57155 + 0.11985), abs=1e-9)
    assert "2.0034 m" in str(err.value)
    np.testing.assert_array_equal(err.value.target, target)


def test_wrist_centre_inside_the_base_cylinder_is_too_close() -> None:
    target = pose_at([0.05, 0.05, 0.5 + 0.11655])  # wrist centre at (0.05, 0.05, 0.5)
    with pytest.raises(IKError) as err:
        reach_check(target)
    assert err.value.reason == "too close"
    assert err.value.distance == pytest.approx(math.hypot(0.05, 0.05), abs=1e-9)
    assert err.value.limit == 0.17415
    with pytest.raises(IKError, match="too close"):
        solve_all(target)


SPAN = 0.6127 + 0.57155  # |a2 + a3|: the shoulder-lift to wrist-1 axis distance at full stretch


def level_target(span: float, pan: float = 0.4) -> np.ndarray:
    """A flange pose whose wrist-1 axis is ``span`` from the shoulder-lift axis on every branch.

    The wrist centre is at shoulder height, the flange z-axis horizontal in the arm plane, so
    DH z4 is vertical on every branch and the wrist-1 axis sits d5 above or below the centre.
    """
    x1 = np.array([math.cos(pan), math.sin(pan), 0.0])
    z1 = np.array([math.sin(pan), -math.cos(pan), 0.0])
    side = math.sqrt(span**2 - 0.11985**2)
    wrist_centre = 0.17415 * z1 + side * x1 + [0.0, 0.0, 0.1807]
    t = np.eye(4)
    t[:3, 0], t[:3, 1], t[:3, 2] = [0.0, 0.0, 1.0], np.cross(x1, [0.0, 0.0, 1.0]), x1
    t[:3, 3] = wrist_centre + 0.11655 * x1
    return t


def test_level_target_construction_is_right() -> None:
    solutions = solve_all(level_target(SPAN - 0.05))
    assert len(solutions) == 8
    for s in solutions:
        frames = link_frames(s.q)
        planar = frames[4, :3, 3] - frames[1, :3, 3]
        planar -= np.dot(planar, frames[1, :3, 2]) * frames[1, :3, 2]
        assert np.linalg.norm(planar) == pytest.approx(SPAN - 0.05, abs=1e-9)


def test_overstretched_elbow_passes_the_cheap_check_but_not_the_solver() -> None:
    target = level_target(SPAN + 0.01)
    reach_check(target)  # the wrist centre is well inside the reach sphere
    with pytest.raises(IKError) as err:
        solve_all(target)
    assert err.value.reason == "beyond reach"
    assert err.value.distance == pytest.approx(SPAN + 0.01, abs=1e-9)
    assert err.value.limit == pytest.approx(SPAN, abs=1e-12)
    assert "wrist-1 axis" in str(err.value)


def test_rounding_beyond_full_stretch_is_tolerated_but_a_micrometre_is_not() -> None:
    for extra in (0.0, 1e-12, -1e-12):
        solutions = solve_all(level_target(SPAN + extra))
        assert solutions and all(np.isfinite(s.q).all() for s in solutions)
        assert all(same_pose(forward(s.q), level_target(SPAN + extra), tol=1e-8) for s in solutions)
        # the elbow roots coincide at full stretch (listed once); 1e-12 m short, q3 = +-2.6e-6
        assert len(solutions) == (8 if extra < 0 else 4)
    with pytest.raises(IKError, match="beyond reach"):
        solve_all(level_target(SPAN + 1e-6))


def test_reachable_only_outside_tight_limits() -> None:
    tight = URParams(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655, (-0.5,) * 6, (0.5,) * 6, "tight")
    target = forward([2.0, -1.0, 1.0, -1.0, 1.0, 0.0])
    assert solve_all(target)  # reachable for the real UR-10e
    with pytest.raises(IKError) as err:
        solve_nearest(target, np.zeros(6), params=tight)
    assert err.value.reason == "joint limits"
    assert "tight limits" in str(err.value)


def test_tight_limits_keep_the_branches_that_fit() -> None:
    q = np.array([0.2, -1.2, 1.5, -1.9, -1.3, 0.6])
    lower = tuple(float(v) - 0.1 for v in q)
    upper = tuple(float(v) + 0.1 for v in q)
    box = URParams(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655, lower, upper, "box")
    solutions = solve_all(forward(q), params=box)
    assert [s.branch for s in solutions] == [branch_of(q)]
    np.testing.assert_allclose(solutions[0].q, q, atol=1e-9)


# -- inverse: singular and edge cases --------------------------------------------------------------


@pytest.mark.parametrize("q5", [0.0, math.pi, -math.pi, 1e-12, 1e-9, 3e-9])
def test_wrist_singularity_uses_the_reference_q6(q5: float) -> None:
    q = np.array([0.7, -1.1, 1.3, -0.8, q5, 0.9])
    target = forward(q)
    solutions = solve_all(target, q_ref=q)
    assert solutions and all(np.isfinite(s.q).all() for s in solutions)
    shoulder = branch_of(q) & 4
    singular = [s for s in solutions if s.wrist_singular]
    assert {s.branch & 4 for s in singular} == {shoulder}  # singular on the shoulder branch of q only
    assert len(singular) == 2  # elbow up and down; the two wrist branches coincide: listed once
    for s in solutions:
        assert same_pose(forward(s.q), target, tol=1e-8)
    for s in singular:
        assert s.q[5] == pytest.approx(0.9, abs=1e-12)
    best = solve_nearest(target, q)
    assert best.wrist_singular
    assert np.max(angle_diff(best.q, q)) < 1e-7
    regular_only = solve_all(target, allow_singular=False)
    assert regular_only and all(s.branch & 4 != shoulder for s in regular_only)


def test_only_singular_solutions_within_the_limits_can_be_refused() -> None:
    q = np.array([0.2, -1.2, 1.5, -1.9, 0.0, 0.6])
    lower = tuple(float(v) - 0.1 for v in q)
    upper = tuple(float(v) + 0.1 for v in q)
    box = URParams(0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655, lower, upper, "box")
    assert solve_nearest(forward(q), q, params=box).wrist_singular
    with pytest.raises(IKError) as err:
        solve_nearest(forward(q), q, params=box, allow_singular=False)
    assert err.value.reason == "wrist singular"


@pytest.mark.parametrize("q5", [1e-7, 1e-5, 1e-3])
def test_near_singular_wrist_is_solved_exactly(q5: float) -> None:
    q = np.array([0.7, -1.1, 1.3, -0.8, q5, 0.9])
    target = forward(q)
    solutions = solve_all(target)
    assert len(solutions) == 8 and not any(s.wrist_singular for s in solutions)
    assert all(same_pose(forward(s.q), target, tol=1e-9) for s in solutions)


@pytest.mark.parametrize(
    "q",
    [
        [0.3, -0.4, 0.0, 0.9, 1.1, 0.2],  # elbow straight
        [0.3, -math.pi / 2, 0.0, math.pi / 2, 0.7, 0.2],  # wrist centre on the d4 cylinder
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # all three at once, and the wrist too
        [1.0, -2.0, math.pi, 0.5, 1.0, 0.0],  # elbow folded back
    ],
)
def test_boundary_configurations_give_finite_exact_solutions(q: list[float]) -> None:
    target = forward(q)
    solutions = solve_all(target)
    assert solutions
    for s in solutions:
        assert np.isfinite(s.q).all()
        assert same_pose(forward(s.q), target, tol=1e-8)


def test_bad_input_is_refused() -> None:
    with pytest.raises(ValueError):
        solve_all(np.eye(3))
    with pytest.raises(ValueError):
        forward([0.0] * 5)
    with pytest.raises(ValueError):
        URParams(0.1, -0.5, -0.4, 0.1, 0.1, 0.1, (0.0,) * 6, (0.0,) * 6)


# -- joint paths -----------------------------------------------------------------------------------


def test_joint_reaches_from_the_dh_lengths() -> None:
    r = joint_reaches(tool_length=0.2)
    tail = 0.11985 + 0.11655 + 0.2
    np.testing.assert_allclose(
        r, [1.18425 + 0.17415 + tail, 1.18425 + tail, 0.57155 + tail, tail, 0.31655, 0.2]
    )


def test_waypoint_count_grows_with_the_move() -> None:
    q0 = np.array([0.0, -1.5, 1.5, -1.5, -1.5, 0.0])
    counts = [len(joint_path(q0, q0 + d, 0.005)) for d in (0.0, 0.01, 0.1, 1.0)]
    assert counts[0] == 2
    assert counts == sorted(counts) and len(set(counts)) == 4
    # a 0.1 rad shoulder pan sweeps r1 * 0.1 = 0.159 m, so 32 steps of 5 mm
    assert len(joint_path(q0, q0 + np.array([0.1, 0, 0, 0, 0, 0]), 0.005)) == 32 + 1


def test_no_point_moves_more_than_a_step() -> None:
    rng = np.random.default_rng(5)
    step, tool = 0.004, 0.15
    for _ in range(20):
        q0, q1 = random_q(rng, 2) * 0.5
        path = joint_path(q0, q1, step, joint_reaches(tool_length=tool))
        np.testing.assert_array_equal(path[0], q0)
        np.testing.assert_array_equal(path[-1], q1)
        frames = link_frames(path)
        tip = frames[:, 6, :3, 3] + tool * frames[:, 6, :3, 0]  # a tool point off the flange axis
        for points in [frames[:, k, :3, 3] for k in range(7)] + [tip]:
            assert np.max(np.linalg.norm(np.diff(points, axis=0), axis=1)) <= step + 1e-12
        flange = forward(path)[:, :3, 3]
        assert np.max(np.linalg.norm(np.diff(flange, axis=0), axis=1)) <= step


def test_joint_path_refuses_a_bad_step() -> None:
    with pytest.raises(ValueError):
        joint_path(np.zeros(6), np.ones(6), 0.0)
