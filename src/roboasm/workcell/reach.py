"""The reachability report: can the cell's robots reach every place the job needs, before any planning?

Targets: each part's tray slot (the TCP at the slot composed with the grasp, once per tool that
has a grasp for the part), the point :data:`CLEARANCE` above it, its mate pose (for the base part
its place in the vise, target ``vise``) and its ``approach:<part>`` frame, the last three with the
part held; and each tool's rack slot, where the bare flange's mount frame docks as in
``pick_tool``.

For each target and each robot, every inverse-kinematics branch within the joint limits is tested
for collisions as one configuration: the robot carries the tool (and the part) among the cell as
it is at that moment of the job: fixtures, tools in the rack, parts at rest in their slots, the
parts assembled before this one in place at the vise, the other robots at their home poses. No
motion is planned, so a path between two reachable poses is not proven. A target no robot reaches
is a problem; each problem gets a suggestion with numbers (which fixture to move, how far, where).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import CollisionError
from roboasm.boxes import moved
from roboasm.constants import END_MARGIN, SLENDER  # held as the built-in planner holds them
from roboasm.types import Pose, Vec3
from roboasm.workcell import kinematics
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import Attachment, CellState, ToolPlace

__all__ = [
    "CLEARANCE",
    "MARGIN",
    "OPEN_MARGIN",
    "Collision",
    "Kind",
    "ReachReport",
    "ReachRow",
    "RobotReach",
    "reachability",
]

CLEARANCE = 0.1
"""Height (m) above a slot that the TCP passes through with the part, as the planner's pick does."""
MARGIN = 0.05
"""Reach (m) a suggested move leaves in hand beyond the least that works."""
OPEN_MARGIN = 0.012
"""The fingers open this much (m) wider than the part before a pick, as the planner's pick does."""

Kind = Literal["slot", "above", "vise", "mate", "approach", "rack"]
Mat = NDArray[np.float64]
_PARKED = Pose(position=(0.0, 0.0, -10.0))
"""Where a tool without a rack slot is put when it is not on a robot: far out of the scene."""
_STATIC = ("rack", "vise", "tray", "bin")
_SCAN_STEP, _SCAN_SPAN = 0.01, 1.5


@dataclass(frozen=True)
class Collision:
    """A forbidden contact at one configuration: the two bodies and how deep (mm)."""

    a: str
    b: str
    depth_mm: float

    def text(self) -> str:
        """``a - b 3.2 mm``."""
        return f"{self.a} - {self.b} {self.depth_mm:.1f} mm"


@dataclass(frozen=True)
class RobotReach:
    """Whether one robot reaches one target, with the numbers behind the answer.

    ``solutions``: IK branches within the joint limits; ``branches``: of them, those free of
    collisions. ``distance``: the TCP from the shoulder; ``reach``: the farthest the TCP gets from
    it with this tool (m). ``cause`` is ``""`` when ok, else an IK reason or ``"collision"``.
    """

    robot: str
    ok: bool
    branches: int
    solutions: int
    distance: float
    reach: float
    cause: str
    reason: str
    collisions: tuple[Collision, ...] = ()

    def text(self) -> str:
        """``robot_left ok (4 branches)`` or ``robot_right no: <reason>``."""
        if not self.ok:
            return f"{self.robot} no: {self.reason}"
        of = "" if self.branches == self.solutions else f" of {self.solutions}"
        return f"{self.robot} ok ({self.branches}{of} branch{'' if self.solutions == 1 else 'es'})"


@dataclass(frozen=True)
class ReachRow:
    """One target (with one tool) and, per robot, whether it is reached.

    ``position``: the TCP (for a rack slot: the tool's mount frame) in the world (m);
    ``grasp_offset``: how far (m) the grasp was moved from the configured one toward the part's
    trailing end, as the built-in planner holds slender parts (0: the configured grasp).
    """

    target: str
    kind: Kind
    part: str | None
    tool: str | None
    fixture: str
    position: Vec3
    robots: tuple[RobotReach, ...]
    grasp_offset: float = 0.0

    @property
    def ok(self) -> bool:
        """True if at least one robot reaches the target."""
        return any(r.ok for r in self.robots)

    def line(self, width: int = 0) -> str:
        """The row as one line: the target, then each robot's answer."""
        return "  ".join([f"{self.target:<{width}}", *(r.text() for r in self.robots)])


@dataclass(frozen=True)
class ReachReport:
    """Every target with every robot's answer, the problems and a suggestion for each."""

    rows: tuple[ReachRow, ...]
    suggestions: tuple[str, ...]
    notes: tuple[str, ...]
    seconds: float

    def reached_by(self, target: str) -> list[str]:
        """The robots that reach ``target`` (with any of its tools)."""
        names = {r.robot for row in self.rows if row.target == target for r in row.robots if r.ok}
        return sorted(names)

    def unreachable(self) -> list[str]:
        """Names of the targets no robot reaches, in report order."""
        names = dict.fromkeys(row.target for row in self.rows)
        return [n for n in names if not self.reached_by(n)]

    def problems(self) -> list[str]:
        """One sentence per target no robot reaches (and per part that cannot be checked)."""
        out = []
        for name in self.unreachable():
            row = next(r for r in self.rows if r.target == name)
            why = "; ".join(f"{r.robot}: {r.reason}" for r in row.robots)
            out.append(f"{name}: no robot reaches it ({why})")
        return out + list(self.notes)

    def lines(self) -> list[str]:
        """A readable table, one line per target, then a summary and the suggestions."""
        width = max((len(r.target) for r in self.rows), default=0)
        out = [row.line(width) for row in self.rows]
        bad = self.unreachable()
        if bad or self.notes:
            out.append(f"{len(bad)} of {len(dict.fromkeys(r.target for r in self.rows))} targets unreached")
            out += [f"problem: {p}" for p in self.notes]
        else:
            out.append(f"every target is reached by at least one robot ({self.seconds:.2f} s)")
        return out + [f"suggestion: {s}" for s in self.suggestions]

    def to_json(self) -> str:
        """The whole report as JSON (rows, problems, suggestions, notes, seconds)."""
        data = {
            "rows": [asdict(r) for r in self.rows],
            "problems": self.problems(),
            "suggestions": list(self.suggestions),
            "notes": list(self.notes),
            "seconds": round(self.seconds, 3),
        }
        return json.dumps(data, indent=2) + "\n"


@dataclass(frozen=True)
class _Target:
    """One pose to reach: the TCP (for a rack slot: the mount frame) in the world, and its moment."""

    name: str
    kind: Kind
    part: str | None
    tool: str | None
    tcp: Mat
    held: bool
    extra: frozenset[frozenset[str]]
    grasp: Mat | None = None
    grasp_offset: float = 0.0


def reachability(layout: Layout) -> ReachReport:
    """Which robot reaches each slot, lift point, mate pose, approach frame and rack slot of ``layout``."""
    start = time.perf_counter()
    checker = _Checker(layout)
    targets, notes = checker.targets()
    rows = tuple(checker.row(t) for t in targets)
    suggestions = checker.suggestions(targets, rows)
    return ReachReport(rows, tuple(suggestions), tuple(notes), time.perf_counter() - start)


class _Checker:
    """Inverse kinematics and single-configuration collision tests on one simulated cell."""

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self.sim = Simulation(layout)
        self.start = self.sim.snapshot()
        self.homes = {r.name: r.home for r in layout.config.robots}
        self.built = self._built()

    # --- targets ----------------------------------------------------------------------------
    def targets(self) -> tuple[list[_Target], list[str]]:
        """Every target of the job, and a note for each part without any grasp."""
        out: list[_Target] = []
        notes: list[str] = []
        for part in self._part_order():
            tools = [t for (p, t) in self.layout.grasps if p == part]
            if not tools:
                name = self.layout.assembly.part(part).name
                notes.append(f"{part} ({name}) has no grasp for any tool in workcell.toml: not checked")
            for tool in tools:
                out += self._part_targets(part, tool)
        for tool, slot in self.layout.tool_slots.items():
            out.append(_Target(f"rack:{tool}", "rack", None, tool, slot.matrix(), False, frozenset()))
        return out, notes

    def _part_order(self) -> list[str]:
        """Parts in assembly-sequence order, then any the sequence leaves out."""
        order = [s.part for s in self.layout.assembly.sequence]
        return order + [p.id for p in self.layout.assembly.parts if p.id not in order]

    def _part_targets(self, part: str, tool: str) -> list[_Target]:
        """The slot, the point above it, the mate pose and the approach frame of ``part``."""
        grasp, offset = self._grasp(part, tool)
        slot = self.layout.part_start[part].matrix() @ grasp
        above = slot.copy()
        above[2, 3] += CLEARANCE
        mate = self.layout.part_mate[part].matrix() @ grasp
        approach = self.sim.frame(f"approach:{part}").matrix() @ grasp
        base = part == self.layout.assembly.base_part
        mate_kind: Kind = "vise" if base else "mate"
        mate_name = "vise" if base else f"mate:{part}"
        none: frozenset[frozenset[str]] = frozenset()
        specs: list[tuple[str, Kind, Mat, bool, frozenset[frozenset[str]]]] = [
            (f"slot:{part}", "slot", slot, False, none),
            (f"above:{part}", "above", above, True, none),
            (mate_name, mate_kind, mate, True, self._mate_contacts(part)),
            (f"approach:{part}", "approach", approach, True, none),
        ]
        return [
            _Target(n, k, part, tool, tcp, held, extra, grasp, offset) for n, k, tcp, held, extra in specs
        ]

    def _grasp(self, part: str, tool: str) -> tuple[Mat, float]:
        """The grasp the built-in planner's pick uses, and how far it moved from the configured one.

        A slender part inserted into a host, gripped across its axis, is held :data:`END_MARGIN`
        from the end that goes in last (as ``pick.py.j2`` does); any other grasp is as configured.
        """
        grasp = self.layout.grasps[(part, tool)].matrix()
        step = self.sim.handler.step.get(part)
        lo, hi = self.sim.handler.local_box[part]
        size = hi - lo
        if step is None or step.host is None or step.direction is None or max(size) < SLENDER * min(size):
            return grasp, 0.0
        base = self.layout.part_mate[self.layout.assembly.base_part].rotation_matrix()
        local = self.layout.part_mate[part].rotation_matrix().T @ (base @ np.asarray(step.direction))
        if abs(float(grasp[:3, 2] @ local)) > 0.5:
            return grasp, 0.0
        offset = float(np.abs(local) @ size) / 2 - END_MARGIN
        shift = np.eye(4)
        shift[:3, 3] = -offset * local
        return shift @ grasp, offset

    def _mate_contacts(self, part: str) -> frozenset[frozenset[str]]:
        """Contacts a part at its mate pose may make: its design neighbours, the vise for the base."""
        me = f"part/{part}"
        neighbours = self.sim.cell.design_contacts(part)
        pairs = {frozenset((me, f"part/{n}")) for n in neighbours}
        if part == self.layout.assembly.base_part:
            pairs.add(frozenset((me, "vise")))
        return frozenset(pairs)

    def fixture(self, kind: Kind) -> str:
        """The fixture that carries a target of ``kind`` (the one a suggestion moves)."""
        if kind in ("slot", "above"):
            return "tray" if self.layout.config.tray is not None else "bin"
        return "rack" if kind == "rack" else "vise"

    # --- states -----------------------------------------------------------------------------
    def _built(self) -> dict[str, CellState]:
        """Per part, the cell when it is picked: the parts before it in sequence at the vise."""
        out: dict[str, CellState] = {}
        state = self.start
        for step in self.layout.assembly.sequence:
            out[step.part] = state
            state = self._placed(state, step.part)
        return out

    def _placed(self, state: CellState, part: str) -> CellState:
        """``state`` with ``part`` at its mate pose (the base part clamped in the vise)."""
        mate = self.layout.part_mate[part]
        parts = dict(state.parts) | {part: Attachment(parent="world", pose=mate, reason="mated")}
        placed = state.model_copy(update={"parts": parts})
        if part != self.layout.assembly.base_part:
            return placed
        self.sim.cell.apply(placed)
        self.sim.handler.clamp()
        return self.sim.snapshot()

    def state(self, target: _Target, robot: str) -> CellState:
        """The cell at the target's moment with ``robot`` carrying what the target needs."""
        base = self.built.get(target.part, self.start) if target.part else self.start
        mount = None if target.kind == "rack" else target.tool
        tools = dict(base.tools)
        for name, place in base.tools.items():
            if place.robot == robot or name == target.tool:
                tools[name] = ToolPlace(pose=self.layout.tool_slots.get(name, _PARKED))
        if mount is not None:
            tools[mount] = ToolPlace(robot=robot)
        update = {"tools": tools, "joints": dict(self.homes)}
        if mount is not None and target.part is not None:
            update |= self._hand(base, target, mount)
        return base.model_copy(update=update)

    def _hand(self, base: CellState, target: _Target, tool: str) -> dict[str, object]:
        """Fingers (and the held part) for a part target: open over the slot, closed on the part."""
        assert target.part is not None
        part, stroke = target.part, self.layout.config.gripper(tool).stroke
        lo, hi = self.sim.handler.local_box[part]
        if not target.held:
            opening = min(stroke, float(max(hi[0] - lo[0], hi[1] - lo[1])) + OPEN_MARGIN)
            return {"fingers": dict(base.fingers) | {tool: opening}}
        assert target.grasp is not None
        rel = np.asarray(np.linalg.inv(target.grasp), dtype=np.float64)
        across = _box_in(lo, hi, rel)
        held = Attachment.held(tool, rel)
        width = min(stroke, max(0.0, float(across[1][0] - across[0][0])))
        return {"parts": dict(base.parts) | {part: held}, "fingers": dict(base.fingers) | {tool: width}}

    # --- checks -----------------------------------------------------------------------------
    def flange_to_tcp(self, robot: str, target: _Target) -> Mat:
        """Flange -> the target's frame: the tool changer, then the tool's TCP (not for the rack)."""
        cfg = self.layout.config
        length = next(r.tool_changer_length for r in cfg.robots if r.name == robot)
        m = np.eye(4)
        m[2, 3] = length
        if target.kind == "rack" or target.tool is None:
            return m
        return m @ cfg.gripper(target.tool).tcp.pose().matrix()

    def solve(self, robot: str, target: _Target, shift: Mat | None = None) -> list[kinematics.IKSolution]:
        """Every IK branch within the limits for the target (moved by ``shift``); raises IKError."""
        arm = self.sim.arms[robot]
        tcp = target.tcp.copy()
        if shift is not None:
            tcp[:3, 3] += shift
        flange = arm.flange_target(tcp, self.flange_to_tcp(robot, target))
        return kinematics.solve_all(flange, arm.params, q_ref=np.asarray(self.homes[robot]))

    def row(self, target: _Target) -> ReachRow:
        """The target's row: every robot's answer."""
        answers = tuple(self._check(target, r.name) for r in self.layout.config.robots)
        position = (
            round(float(target.tcp[0, 3]), 6),
            round(float(target.tcp[1, 3]), 6),
            round(float(target.tcp[2, 3]), 6),
        )
        fixture = self.fixture(target.kind)
        offset = round(target.grasp_offset, 4)
        return ReachRow(
            target.name, target.kind, target.part, target.tool, fixture, position, answers, offset
        )

    def _check(self, target: _Target, robot: str) -> RobotReach:
        """IK on every branch, then a collision test of each branch's configuration."""
        arm = self.sim.arms[robot]
        f2t = self.flange_to_tcp(robot, target)
        distance = round(arm.shoulder_distance(target.tcp), 4)
        reach = round(arm.params.wrist_reach + float(np.linalg.norm(f2t[:3, 3])) + arm.params.d6, 4)
        try:
            solutions = self.solve(robot, target)
        except kinematics.IKError as exc:
            return RobotReach(
                robot, False, 0, 0, distance, reach, exc.reason, _ik_reason(exc, distance, reach)
            )
        hits = self._collisions(robot, self.state(target, robot), [s.q for s in solutions], target.extra)
        free = len(solutions) - len(hits)
        if free:
            return RobotReach(robot, True, free, len(solutions), distance, reach, "", "")
        pairs = _distinct(hits)
        listed = "; ".join(h.text() for h in pairs[:3])
        branches = f"all {len(hits)} branches" if len(hits) > 1 else "its only branch"
        reason = f"collides on {branches}: {listed}"
        return RobotReach(robot, False, 0, len(solutions), distance, reach, "collision", reason, tuple(pairs))

    def _collisions(
        self, robot: str, state: CellState, qs: Sequence[Mat], extra: Iterable[frozenset[str]]
    ) -> list[Collision]:
        """The deepest forbidden contact of each colliding configuration of ``robot``."""
        self.sim.cell.apply(state)
        hits = []
        for q in qs:
            try:
                self.sim.cell.check_motion(robot, [tuple(float(v) for v in q)], extra)
            except CollisionError as exc:
                hits.append(Collision(exc.body_a, exc.body_b, exc.depth * 1e3))
        return hits

    # --- suggestions ------------------------------------------------------------------------
    def suggestions(self, targets: list[_Target], rows: Sequence[ReachRow]) -> list[str]:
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

    def _reach_suggestion(self, fixture: str, targets: list[_Target]) -> str:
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

    def _shift(self, robot: str, targets: list[_Target], u: Mat) -> float | None:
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

    def _solves(self, robot: str, target: _Target, shift: Mat) -> bool:
        """True if ``robot`` has an IK solution for the target moved by ``shift`` (collisions not tested)."""
        try:
            self.solve(robot, target, shift)
        except kinematics.IKError:
            return False
        return True

    def _wrist_bound(self, robot: str, target: _Target, u: Mat) -> float | None:
        """Least move along ``u`` that brings the wrist centre within the arm's span (None: never)."""
        arm = self.sim.arms[robot]
        flange = target.tcp @ np.linalg.inv(self.flange_to_tcp(robot, target))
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
        self.sim.cell.apply(self.start)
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


def _ik_reason(exc: kinematics.IKError, distance: float, reach: float) -> str:
    """An IK failure as a short reason with numbers."""
    if exc.reason == "beyond reach":
        if distance > reach:
            return f"{distance:.2f} m from the shoulder, reach {reach:.2f} m"
        return f"{distance:.2f} m from the shoulder, out of reach in this orientation ({exc.detail})"
    if exc.reason == "too close":
        return f"too close to its base ({exc.detail})"
    if exc.reason == "joint limits":
        head, _, rest = exc.detail.partition(": ")
        return f"outside the joint limits ({head}: {'; '.join(rest.split('; ')[:2])})"
    return f"{exc.reason}: {exc.detail}"


def _distinct(hits: list[Collision]) -> list[Collision]:
    """One entry per body pair (its deepest), shallowest first: the nearest miss leads."""
    best: dict[frozenset[str], Collision] = {}
    for h in hits:
        key = frozenset((h.a, h.b))
        if key not in best or h.depth_mm > best[key].depth_mm:
            best[key] = h
    return sorted(best.values(), key=lambda h: h.depth_mm)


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


def _box_in(lo: Mat, hi: Mat, m: Mat) -> tuple[Mat, Mat]:
    """Axis-aligned bounds of the box ``lo``..``hi`` after the transform ``m``."""
    return moved(lo, hi, m)
