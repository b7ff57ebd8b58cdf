"""MuJoCo is asked for exactly the geom pairs the contact filter would not throw away.

While one robot moves, :meth:`Cell._only_moving` writes ``contype``/``conaffinity`` so that MuJoCo's
broad phase drops every pair of still geoms and every pair of objects allowed to touch (a tool on
its flange, a part in its fingers). The references are the rule itself over random inputs, and the
full model (every pair tested, then filtered) on the real truck cell.
"""

from __future__ import annotations

import numpy as np

from roboasm.workcell.cell import _quaternions
from roboasm.workcell.layout import Layout
from roboasm.workcell.pairs import filter_bits
from roboasm.workcell.sim import Simulation

ROBOT = "robot_left"


def _tested(contype: np.ndarray, conaffinity: np.ndarray) -> np.ndarray:
    """MuJoCo's rule: geoms i and j are tested when contype of one meets conaffinity of the other."""
    return ((contype[:, None] & conaffinity[None, :]) | (contype[None, :] & conaffinity[:, None])) != 0


def _random_case(rng: np.random.Generator, objects: int) -> tuple[np.ndarray, ...]:
    geom_object = rng.integers(0, objects, 60)
    moving = np.isin(geom_object, rng.choice(objects, 4, replace=False))
    colliding = rng.random(60) < 0.85
    allowed = np.eye(objects, dtype=bool) | (rng.random((objects, objects)) < 0.15)
    return geom_object, moving, colliding, allowed | allowed.T


def test_exactly_the_pairs_that_may_collide_are_tested() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        geom_object, moving, colliding, allowed = _random_case(rng, 12)
        bits = filter_bits(geom_object, moving, colliding, allowed)
        assert bits is not None
        wanted = (moving[:, None] | moving[None, :]) & colliding[:, None] & colliding[None, :]
        wanted &= ~allowed[geom_object[:, None], geom_object[None, :]]
        assert np.array_equal(_tested(*bits), wanted)


def test_too_many_objects_for_the_mask_fall_back() -> None:
    objects = 40
    geom_object = np.arange(objects)
    moving = geom_object < 20
    allowed = np.eye(objects, dtype=bool)
    allowed[np.arange(20), np.arange(20, 40)] = allowed[np.arange(20, 40), np.arange(20)] = True
    assert filter_bits(geom_object, moving, np.ones(objects, dtype=bool), allowed) is None


def test_a_probe_finds_what_the_full_model_finds(layout: Layout) -> None:
    """Random poses of the arm carrying its gripper: the deepest forbidden contact with the pair
    filter equals the one from testing every pair of the whole cell."""
    sim = Simulation(layout)
    cell, rng = sim.cell, np.random.default_rng(11)
    home, start = np.array(cell.state.joints[ROBOT]), cell.state.copy_deep()
    outcomes = set()
    for _ in range(60):
        q = home + rng.uniform(-1.5, 1.5, 6)
        with cell.probe(ROBOT) as check:
            hit = check(q)
        cell.apply(start.model_copy(update={"joints": {**start.joints, ROBOT: tuple(q)}}))
        full = max(cell.hits(), key=lambda h: h.depth, default=None)
        cell.apply(start)
        assert (hit is None) == (full is None)
        if hit is not None and full is not None:
            assert {hit.a, hit.b} == {full.a, full.b}
            assert abs(hit.depth - full.depth) < 1e-9
        outcomes.add(hit is None)
    assert outcomes == {True, False}


def test_carried_bodies_get_the_quaternions_mujoco_would_give() -> None:
    """The batch conversion of a motion's carried poses agrees with ``mju_mat2Quat`` (up to sign),
    half turns included (a tool pointing straight down)."""
    import mujoco

    rng = np.random.default_rng(5)
    quats = rng.normal(size=(200, 4))
    half_turns = np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 1, -1, 0], [0, 0.6, 0, -0.8]])
    quats = np.vstack([quats, half_turns]) / np.linalg.norm(np.vstack([quats, half_turns]), axis=1)[:, None]
    mats = np.empty((len(quats), 9))
    for q, m in zip(quats, mats, strict=True):
        mujoco.mju_quat2Mat(m, q)
    got = _quaternions(mats.reshape(-1, 3, 3))
    expected = np.empty(4)
    for g, m in zip(got, mats, strict=True):
        mujoco.mju_mat2Quat(expected, m)
        assert abs(abs(float(g @ expected)) - 1.0) < 1e-12
