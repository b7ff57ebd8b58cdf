"""The suggestions for the problems: which fixture to move, how far, where.

A target no robot reaches is a problem; each problem gets a suggestion with numbers. Targets out
of every robot's reach (no IK solution): the least straight table-plane move of their fixture
toward a robot (or of the robot's base toward the fixture) after which that robot has an IK
solution for each (collisions not tested). Targets blocked on every branch: what they hit, and the
move of their fixture that takes its box clear of the static obstacle (or, with no obstacle to
clear, what to change instead).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from roboasm.planning.reach.checks import Checker
from roboasm.planning.reach.report import Collision, ReachRow
from roboasm.planning.reach.targets import Mat, Target, Targets
from roboasm.workcell import kinematics

__all__ = ["MARGIN", "Suggester"]

MARGIN = 0.05
"""Reach (m) a suggested move leaves in hand beyond the least that works."""

_STATIC = ("rack", "vise", "tray", "bin")
_SCAN_STEP, _SCAN_SPAN = 0.01, 1.5


class Suggester:
    """A suggestion for each problem of the checked targets, from their fixtures and the robots."""

    def __init__(self, targets: Targets, checker: Checker) -> None:
        self.targets = targets
        self.checker = checker
        self.layout = targets.layout
        self.sim = targets.sim

    def suggestions(self, targets: list[Target], rows: Sequence[ReachRow]) -> list[str]:
        """One suggestion per fixture for its targets out of reach, one per blocked target group."""
        bad_names = {r.target for r in rows} - {r.target for r in rows if r.ok}
        bad = [(t, r) for t, r in zip(targets, rows, strict=True) if r.target in bad_names]
        out = []
        for fixture in dict.fromkeys(r.fixture for _, r in bad):
            mine = [(t, r) for t, r in bad if r.fixture == fixture]
            far = [t for t, r in mine if not any(a.solutions for a in r.robots)]
            blocked = [r for _, r in mine if any(a.solutions for a in r.robots)]
            if far:
                out.append(self._reach_suggestion(fixture, far))
            by_obstacle = [r for r in blocked if self._row_obstacles(r)]
            for group in (by_obstacle, [r for r in blocked if r not in by_obstacle]):
                if group:
                    out.append(self._clear_suggestion(fixture, group))
        return out

    def _row_obstacles(self, row: ReachRow) -> set[str]:
        """The static bodies (other than the row's own fixture and the table) its robots meet."""
        found = {n for a in row.robots for h in a.collisions for n in self._obstacles(row, a.robot, h)}
        return found - {row.fixture, "table"}

    def _reach_suggestion(self, fixture: str, targets: list[Target]) -> str:
        """Move ``fixture`` toward the robot that needs the least move to reach all ``targets``."""
        names = _names(t.name for t in targets)
        centre = self._centre(fixture)
        options: list[tuple[float, str, Mat]] = []
        for name in (r.name for r in self.layout.config.robots):
            u = _unit(self._shoulder(name)[:2] - centre)
            shift = self._shift(name, targets, u)
            if shift is not None:
                options.append((shift, name, u))
        if not options:
            return f"{names}: out of every robot's reach, and no straight move of the {fixture} helps"
        shift, robot, u = min(options, key=lambda o: o[0])
        d = math.ceil((shift + MARGIN) * 100) / 100
        return (
            f"{names}: out of reach; move the {fixture} {d:.2f} m toward {robot} ({_direction(u)}), "
            f"or {robot}'s base {d:.2f} m toward the {fixture} ({_direction(-u)})"
        )

    def _shift(self, robot: str, targets: list[Target], u: Mat) -> float | None:
        """The least move (m) along the table-plane unit ``u`` after which ``robot`` solves every target."""
        bounds = [self._wrist_bound(robot, t, u) for t in targets]
        if any(b is None for b in bounds):
            return None
        first = max(b for b in bounds if b is not None)
        for s in np.arange(first, first + _SCAN_SPAN, _SCAN_STEP):
            vec = np.array([u[0], u[1], 0.0]) * s
            if all(self._solves(robot, t, vec) for t in targets):
                return float(s)
        return None

    def _solves(self, robot: str, target: Target, shift: Mat) -> bool:
        """True if ``robot`` has an IK solution for the target moved by ``shift`` (collisions not tested)."""
        try:
            self.checker.solve(robot, target, shift)
        except kinematics.IKError:
            return False
        return True

    def _wrist_bound(self, robot: str, target: Target, u: Mat) -> float | None:
        """Least move along ``u`` that brings the wrist centre within the arm's span (None: never)."""
        arm = self.sim.arms[robot]
        flange = target.tcp @ np.linalg.inv(self.targets.flange_to_tcp(robot, target))
        wrist = flange[:3, 3] - arm.params.d6 * flange[:3, 2]
        d = self._shoulder(robot) - wrist
        b = float(d[:2] @ u)
        c = float(d @ d) - arm.params.wrist_reach**2
        if c <= 0:
            return 0.0
        if b <= 0 or b * b < c:
            return None
        return b - math.sqrt(b * b - c)

    def _clear_suggestion(self, fixture: str, rows: list[ReachRow]) -> str:
        """What the blocked targets hit, and the move of ``fixture`` that clears a static obstacle."""
        names = _names(r.target for r in rows)
        per_row = [
            [(h, self._obstacles(r, a.robot, h)) for a in r.robots for h in a.collisions] for r in rows
        ]
        hits = [hit for found in per_row for hit in found]
        obstacles = sorted({n for _, found in hits for n in found} - {fixture, "table"})
        if not obstacles:
            nearest = min((h for h, _ in hits), key=lambda h: h.depth_mm)
            return (
                f"{names}: blocked on every branch (nearest miss {nearest.text()}); {_hint(nearest, fixture)}"
            )
        on_obstacles = [[h for h, found in row if set(found) & set(obstacles)] for row in per_row]
        nearest = min((h for row in on_obstacles for h in row), key=lambda h: h.depth_mm)
        head = f"{names}: blocked on every branch by {', '.join(obstacles)} (nearest miss {nearest.text()})"
        depth = max((min(h.depth_mm for h in row) for row in on_obstacles if row), default=0.0) / 1e3
        move = self._separation(fixture, obstacles, depth)
        if move is None:
            return f"{head}; move the {fixture} clear of {', '.join(obstacles)}"
        return f"{head}; move the {fixture} {move[0]:.2f} m {move[1]} to clear {', '.join(obstacles)}"

    def _obstacles(self, row: ReachRow, robot: str, hit: Collision) -> list[str]:
        """The static bodies of a contact: fixtures and tools resting in the rack."""
        mine = {f"tool/{row.tool}", f"part/{row.part}"}
        out = []
        for name in (hit.a, hit.b):
            if name.startswith(f"{robot}/") or name in mine:
                continue
            if name in _STATIC or name == "table" or name.startswith("tool/"):
                out.append(name)
        return out

    def _separation(self, fixture: str, obstacles: list[str], depth: float) -> tuple[float, str] | None:
        """The shortest table-plane move (m, axis) that takes the fixture's box clear of the obstacles'.

        Boxes already apart (the arm, not the fixture, meets the obstacle): at least ``depth`` (m),
        how deep the nearest miss of the worst target goes, along the axis they are most apart on.
        """
        self.sim.cell.apply(self.targets.start)
        own, other = self._aabb([fixture]), self._aabb(obstacles)
        if own is None or other is None:
            return None
        moves = {
            "+x": other[1][0] - own[0][0],
            "-x": own[1][0] - other[0][0],
            "+y": other[1][1] - own[0][1],
            "-y": own[1][1] - other[0][1],
        }
        axis = min(moves, key=lambda k: moves[k])
        return math.ceil((max(moves[axis], depth) + MARGIN) * 100) / 100, axis

    def _aabb(self, names: list[str]) -> tuple[Mat, Mat] | None:
        """World axis-aligned box of the colliding geoms of the named objects (current poses)."""
        model, data = self.sim.cell.model, self.sim.cell.data
        corners = []
        for g in range(model.ngeom):
            body, geom = model.body(int(model.geom_bodyid[g])).name, model.geom(g).name
            if model.geom_contype[g] == 0 or not any(_within(x, n) for x in (body, geom) for n in names):
                continue
            box = np.asarray(model.geom_aabb[g])
            signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
            local = box[:3] + signs * box[3:]
            corners.append(
                np.asarray(data.geom_xpos[g]) + local @ np.asarray(data.geom_xmat[g]).reshape(3, 3).T
            )
        if not corners:
            return None
        pts = np.concatenate(corners)
        return pts.min(axis=0), pts.max(axis=0)

    def _centre(self, fixture: str) -> Mat:
        """Table-plane position of a fixture's frame."""
        cfg = self.layout.config
        spec = {"tray": cfg.tray, "bin": cfg.bin, "vise": cfg.vise, "rack": cfg.rack}[fixture]
        assert spec is not None
        return np.asarray(spec.pose.position[:2], dtype=float)

    def _shoulder(self, robot: str) -> Mat:
        """World position of a robot's shoulder (DH origin 1)."""
        arm = self.sim.arms[robot]
        return np.asarray(arm.base[:3, :3] @ np.array([0.0, 0.0, arm.params.d1]) + arm.base[:3, 3])


def _hint(hit: Collision, fixture: str) -> str:
    """What to change for a contact no fixture move clears."""
    names = (hit.a, hit.b)
    if "table" in names:
        return f"the arm or tool meets the table: raise the {fixture} or change the grasp"
    if any(n.startswith("part/") for n in names):
        return "the tool meets a neighbouring part: spread the slots or change the grasp"
    if fixture in names:
        return f"the arm or tool meets the {fixture} itself: change the slot's pose or the grasp"
    return f"another robot at its home pose is in the way: change its home or move the {fixture} away"


def _names(names: Iterable[str], most: int = 4) -> str:
    """Up to ``most`` distinct names, then how many more."""
    unique = list(dict.fromkeys(names))
    more = f" and {len(unique) - most} more" if len(unique) > most else ""
    return ", ".join(unique[:most]) + more


def _unit(v: Mat) -> Mat:
    """``v`` scaled to length 1 (+x for a zero vector)."""
    n = float(np.linalg.norm(v))
    return np.array([1.0, 0.0]) if n < 1e-12 else np.asarray(v / n)


def _direction(u: Mat) -> str:
    """A table-plane direction: ``-x`` when it is nearly along an axis, else its components."""
    for k, axis in enumerate("xy"):
        if abs(u[k]) >= 0.95:
            return f"{'+' if u[k] > 0 else '-'}{axis}"
    return f"{u[0]:+.2f} x, {u[1]:+.2f} y"


def _within(name: str, prefix: str) -> bool:
    """True if ``name`` is the object ``prefix`` or one of its sub-bodies (``prefix/...``)."""
    return name == prefix or name.startswith(prefix + "/")
