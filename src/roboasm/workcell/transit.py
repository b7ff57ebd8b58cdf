"""Joint moves that find their way: the straight joint move when it is free, else a planned path.

``move_to``, ``home`` and the approach of a tool change go through :func:`transit`. When the
straight joint move collides, :func:`roboasm.planning.search_path` looks for a path in joint
space with the cell's own collision rules (:meth:`Cell.probe`: held parts, mounted tools, the
other robot where it stands, allowed contacts). Its edges are checked every
``[motion] resolution`` while searching; the path it returns is checked again segment by segment
at the straight move's :data:`~roboasm.workcell.motion.STEP` (and searched again, finer and with
the next seed, in the rare case that finds a contact the coarse check stepped over). The path's
corners become the log entry's via points, each with the largest blend radius (up to
``[motion] blend``) whose chord across the corner is collision-free too, so that the URScript
export's blends stay on checked ground.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import CollisionError, PlanningError
from roboasm.api.types import Via
from roboasm.planning import PathSettings, search_path
from roboasm.workcell import kinematics, motion
from roboasm.workcell.cell import Hit

if TYPE_CHECKING:
    from roboasm.workcell.sim import Simulation

__all__ = ["transit"]

Vec = NDArray[np.float64]
Joints = Sequence[float] | NDArray[np.float64]
Check = Callable[[Joints], Hit | None]

ENVELOPE_RADIUS = 0.046
"""Radius (m) of the wrist housings, the thinnest cylinders of the arm's collision envelope
(:mod:`roboasm.workcell.ur_model`): added to every joint's reach so that joint 6 moves the surface
of the wrist even with no tool."""
BLEND_SHARE = 0.4
"""A blend may take at most this share of the shorter segment at its corner, so two blends of one
segment never overlap (UR controllers refuse overlapping blends)."""
_FINEST = motion.STEP / 3
"""Searching edges finer than this has no point: the final check's step (4 mm) with the factor that
bounds scaled Euclidean distance by the weighted sum that :func:`motion.joint_waypoints` uses."""


def transit(sim: Simulation, robot: str, goal: Joints, path: list[Sequence[float]]) -> list[Via]:
    """Move ``robot`` to joints ``goal``: straight if that is free, else planned. The via points."""
    try:
        sim.move_joints(robot, goal, path)
        return []
    except CollisionError as exc:
        if exc.fraction == 0.0:
            raise  # the arm collides where it stands: no path starts there
        taken = at_target(sim, robot, goal)
        if taken is not None:
            raise taken from None
        block = (exc.body_a, exc.body_b, exc.kind, exc.depth)
        blocked = _Nearest(np.asarray(goal, dtype=float), _scale(sim, robot), block)
    return _planned(sim, robot, blocked, path)


def target_hit(sim: Simulation, robot: str, q: Joints) -> Hit | None:
    """The deepest forbidden contact of ``robot`` at joints ``q`` (None if free); nothing moves."""
    with sim.cell.probe(robot) as check:
        return check(q)


def at_target(sim: Simulation, robot: str, q: Joints) -> CollisionError | None:
    """The CollisionError of ``robot`` at target joints ``q`` (``at_target`` set), None if it is free."""
    hit = target_hit(sim, robot, q)
    if hit is None:
        return None
    joints = [float(v) for v in q]
    return CollisionError(hit.a, hit.b, hit.kind, hit.depth, 1.0, joints=joints, robot=robot, at_target=True)


def _scale(sim: Simulation, robot: str) -> Vec:
    return kinematics.joint_reaches(tool_length=sim.tool_length(robot)) + ENVELOPE_RADIUS


def _planned(sim: Simulation, robot: str, blocked: _Nearest, path: list[Sequence[float]]) -> list[Via]:
    cfg, start = sim.layout.config.motion, np.asarray(sim.cell.state.joints[robot], dtype=float)
    bounds, spent, resolution = sim.arms[robot].params.limits, 0, cfg.resolution
    retry = 0
    while spent < cfg.budget and resolution >= _FINEST:
        # each retry its own seed: with the last one's, the same samples pass the finer checks too
        # and give the same path again (a contact 1 mm wide along a 2 m edge slips between them)
        settings = PathSettings(cfg.budget - spent, resolution, cfg.seed + retry)
        with sim.cell.probe(robot) as check:
            found = search_path(
                start,
                blocked.goal,
                valid=blocked.wrap(check),
                bounds=bounds,
                scale=blocked.scale,
                settings=settings,
            )
        spent += found.states
        if found.path is None:
            break
        points = _dense(found.path, sim.tool_length(robot))
        try:
            sim.cell.check_motion(robot, points)
        except CollisionError:
            resolution, retry = resolution / 2, retry + 1
            continue
        path.extend(points.tolist())
        return _vias(sim, robot, found.path)
    raise PlanningError(robot, cfg.budget, spent, blocked.block, blocked.goal.tolist())


def _dense(vertices: Vec, tool_length: float) -> Vec:
    """Waypoints along the path's segments at the straight move's step (each vertex once)."""
    legs = [motion.joint_waypoints(a, b, tool_length) for a, b in itertools.pairwise(vertices)]
    return np.vstack([legs[0], *(leg[1:] for leg in legs[1:])])


def _vias(sim: Simulation, robot: str, vertices: Vec) -> list[Via]:
    """The path's corners, each with its blend radius (see :func:`_blend`)."""
    tcp = [sim.cell.flange(robot, q) @ sim.flange_to_tcp(robot) for q in vertices]
    out = []
    with sim.cell.probe(robot) as check:
        for k in range(1, len(vertices) - 1):
            blend = _blend(vertices[k - 1 : k + 2], [m[:3, 3] for m in tcp[k - 1 : k + 2]], sim, robot, check)
            out.append(Via(joints=tuple(float(v) for v in vertices[k]), blend=blend))
    return out


def _blend(q: Vec, p: list[Vec], sim: Simulation, robot: str, check: Check) -> float:
    """Blend radius at corner ``q[1]``: ``[motion] blend``, at most :data:`BLEND_SHARE` of the
    shorter leg (TCP distance), if the joint-space chord across the corner is free; else 0."""
    before, after = float(np.linalg.norm(p[1] - p[0])), float(np.linalg.norm(p[2] - p[1]))
    radius = min(sim.layout.config.motion.blend, BLEND_SHARE * min(before, after))
    if radius <= 0:
        return 0.0
    a = q[1] + (q[0] - q[1]) * (radius / before)
    b = q[1] + (q[2] - q[1]) * (radius / after)
    chord = motion.joint_waypoints(a, b, sim.tool_length(robot))
    return round(radius, 4) if all(check(c) is None for c in chord) else 0.0


class _Nearest:
    """Keeps the contact that blocked the checked state nearest the goal (the planning error's)."""

    def __init__(self, goal: Vec, scale: Vec, block: tuple[str, str, str, float]) -> None:
        self.goal, self.scale, self.block = goal, scale, block
        self._distance = float("inf")

    def wrap(self, check: Check) -> Callable[[Vec], bool]:
        def valid(q: Vec) -> bool:
            hit = check(q)
            if hit is not None:
                self._note(q, hit)
            return hit is None

        return valid

    def _note(self, q: Vec, hit: Hit) -> None:
        distance = float(np.linalg.norm((q - self.goal) * self.scale))
        if distance < self._distance:
            self._distance, self.block = distance, (hit.a, hit.b, hit.kind, hit.depth)
