"""The kinematic cell: MuJoCo model + attachment tree, checked motions, exact rollback.

Driven kinematically (no dynamics): joint values are written to qpos, attachment chains
(flange -> tool -> held part -> parts mated to it) are composed in code, free joints of tools
and parts are written, then ``mj_kinematics`` and ``mj_collision``; MuJoCo is asked only for pairs
that may collide (:mod:`~roboasm.workcell.pairs`), and a contact is forbidden when it is deeper
than the tolerance between objects not allowed to touch. A motion is checked along its waypoints
(skipping those a clearance proves free, :mod:`~roboasm.workcell.sweep`); at the first bad one the
cell is restored to where it was and a :class:`~roboasm.api.errors.CollisionError` is raised.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import CollisionError
from roboasm.workcell import kinematics, pairs, sweep
from roboasm.workcell.cell_index import FIXTURES, CellIndex
from roboasm.workcell.layout import Layout
from roboasm.workcell.state import Attachment, CellState, ToolPlace

__all__ = ["PENETRATION_TOLERANCE", "Cell", "Hit", "initial_state"]

PENETRATION_TOLERANCE = 5e-4
"""Contacts shallower than this (m) are touching, not colliding."""

Mat = NDArray[np.float64]
JointsLike = Sequence[float] | NDArray[np.float64]
_Filter = tuple[NDArray[np.bool_], tuple[NDArray[np.int64], NDArray[np.int64]] | None]
"""The geoms that move in a motion, and the collision bit masks for it (see
:func:`~roboasm.workcell.pairs.filter_bits`)."""
_FIXED_PARENTS = ("world", "vise")
"""Attachment kinds whose parent frame never moves: a part written from the same attachment object
sits where it was written, so :meth:`Cell.apply` need not compose and write it again (a cell with a
hundred parts applies a state at every grasp, release and tool change)."""
_UNSKIPPABLE = 2
"""Motions of this many waypoints or fewer are checked at every one anyway (the first and the last
always are): they get no contact margin, whose near pairs would only cost."""


@dataclass(frozen=True)
class Hit:
    """A forbidden contact: the two objects, how deep (m), and its kind."""

    a: str
    b: str
    depth: float
    kind: str


def initial_state(layout: Layout, seed: int = 0) -> CellState:
    """The cell as configured: robots at home, tools in the rack or mounted, parts in the tray."""
    cfg = layout.config
    tools = {g.name: ToolPlace(pose=layout.tool_slots.get(g.name)) for g in cfg.grippers}
    for robot, tool in cfg.mounted.items():
        tools[tool] = ToolPlace(robot=robot)
    parts = {pid: Attachment(parent="world", pose=pose) for pid, pose in layout.part_start.items()}
    return CellState(
        joints={r.name: r.home for r in cfg.robots},
        tools=tools,
        fingers={g.name: 0.0 if g.grips == "bit" else g.stroke for g in cfg.grippers},
        parts=parts,
        vise_opening=cfg.vise.jaw_opening,
        seed=seed,
    )


class Cell:
    """One simulated workcell. Host side only: scripts never hold this object."""

    def __init__(self, layout: Layout, state: CellState | None = None) -> None:
        import mujoco

        from roboasm.workcell.scene import build_scene_xml

        self.layout = layout
        self.model = mujoco.MjModel.from_xml_string(build_scene_xml(layout))
        self.data = mujoco.MjData(self.model)
        self._mj = mujoco
        self._index = CellIndex(self.model, layout)
        self._contype = self.model.geom_contype.copy()
        self._conaffinity = self.model.geom_conaffinity.copy()
        self._filters: dict[tuple[frozenset[frozenset[str]], tuple[str, ...]], _Filter] = {}
        self.state = initial_state(layout) if state is None else state
        self._written: dict[str, Attachment] = {}
        """The attachment each part's free joint was last written from (attachments are frozen)."""
        self._allowed: frozenset[frozenset[str]] = frozenset()
        self._allowed_cache: list[list[bool]] | None = None
        self.apply(self.state)

    # --- poses ------------------------------------------------------------------------------
    def base(self, robot: str) -> Mat:
        """World pose of a robot's base."""
        return self._index.bases[robot]

    def flange(self, robot: str, joints: Sequence[float] | None = None) -> Mat:
        """World pose of a robot's flange at ``joints`` (default: its current joints)."""
        q = self.state.joints[robot] if joints is None else joints
        return self._index.bases[robot] @ kinematics.forward(np.asarray(q, dtype=float))

    def tool_frame(self, tool: str) -> Mat:
        """World pose of a tool's mount frame."""
        place = self.state.tools[tool]
        if place.robot is not None:
            return self.flange(place.robot) @ self._index.changer[place.robot]
        assert place.pose is not None
        return place.pose.matrix()

    def tcp(self, tool: str) -> Mat:
        """World pose of a tool's centre point."""
        return self.tool_frame(tool) @ self._index.tcp[tool]

    def changer(self, robot: str) -> Mat:
        """Flange -> tool mount frame of ``robot``'s tool changer."""
        return self._index.changer[robot]

    def tool_tcp(self, tool: str) -> Mat:
        """Mount frame -> centre point of ``tool``."""
        return self._index.tcp[tool]

    def design_contacts(self, part: str) -> frozenset[str]:
        """The parts ``part`` touches in the design (its mate pose's neighbours, piece overlaps too)."""
        return frozenset(self._index.design_contacts.get(part, set()))

    def poses_in(self, state: CellState, parts: Iterable[str] | None = None) -> dict[str, Mat]:
        """The world pose of every part (or of ``parts``) in ``state``, computed from the attachments
        (nothing is written to MuJoCo; the cell's own state is unchanged)."""
        now = self.state
        self.state = state
        try:
            return {part: self.part_pose(part) for part in (state.parts if parts is None else parts)}
        finally:
            self.state = now

    def part_pose(self, part: str) -> Mat:
        """World pose of a part, following its attachment chain."""
        att = self.state.parts[part]
        return self._parent_frame(att) @ att.pose.matrix()

    def _parent_frame(self, att: Attachment) -> Mat:
        kind, ref = att.kind, att.ref or ""
        if kind == "tcp":
            return self.tcp(ref)
        if kind == "part":
            return self.part_pose(ref)
        if kind == "vise":
            return self.layout.vise_top.matrix()
        return np.eye(4)

    # --- writing the model ------------------------------------------------------------------
    def apply(self, state: CellState) -> None:
        """Make ``state`` the cell's state and write every body pose into MuJoCo."""
        self.state = state
        self.allowed = self._allowed_pairs()
        for robot, q in state.joints.items():
            self.data.qpos[self._index.arm_qpos[robot]] = q
        for tool in state.tools:
            self._write_free(self._index.tool_qpos[tool], self.tool_frame(tool))
            self.data.qpos[self._index.finger_qpos[tool]] = (
                self._index.stroke[tool] / 2 - state.fingers[tool] / 2
            )
        for part, att in state.parts.items():
            if att.kind in _FIXED_PARENTS and self._written.get(part) is att:
                continue  # this very attachment was written, off a frame that never moves
            self._write_free(self._index.part_qpos[part], self.part_pose(part))
            self._written[part] = att
        jaw = (self.layout.config.vise.jaw_opening - state.vise_opening) / 2
        self.data.qpos[self._index.jaw_qpos] = -jaw
        self._mj.mj_kinematics(self.model, self.data)

    def _write_free(self, adr: int, m: Mat) -> None:
        self.data.qpos[adr : adr + 3] = m[:3, 3]
        quat = np.empty(4)
        self._mj.mju_mat2Quat(quat, m[:3, :3].ravel())
        self.data.qpos[adr + 3 : adr + 7] = quat

    # --- contacts ---------------------------------------------------------------------------
    def hits(self) -> list[Hit]:
        """Forbidden contacts in the current pose (the filter over ``data.contact``)."""
        return self._contacts()[0]

    def _contacts(self) -> tuple[list[Hit], float]:
        """Forbidden contacts, and how far any moving point may travel before a new one can appear:
        the smallest gap of a forbidden pair MuJoCo reported within the margin, plus the
        tolerance; the margin if none was (see :mod:`sweep`).

        Plain Python over the contact list: a checked waypoint reports a handful of contacts,
        where each numpy call would cost more than the loop.
        """
        self._mj.mj_collision(self.model, self.data)
        if self.data.ncon == 0:
            return [], sweep.MARGIN
        contact, objects = self.data.contact, self._index.geom_objects
        allowed, names = self._allowed_rows(), self._index.objects
        hits, clearance = [], sweep.MARGIN
        for (g1, g2), dist in zip(contact.geom.tolist(), contact.dist.tolist(), strict=True):
            a, b = objects[g1], objects[g2]
            if allowed[a][b]:
                continue
            if dist < -PENETRATION_TOLERANCE:
                hits.append(self._hit(names[a], names[b], -dist))
            clearance = min(clearance, dist + PENETRATION_TOLERANCE)
        return hits, clearance

    def _hit(self, a: str, b: str, depth: float) -> Hit:
        ca, cb = self._category(a), self._category(b)
        same_robot = ca == cb == "robot" and a.split("/", maxsplit=1)[0] == b.split("/", maxsplit=1)[0]
        return Hit(a, b, depth, "robot-self" if same_robot else f"{ca}-{cb}")

    def _category(self, name: str) -> str:
        if name.startswith("part/"):
            return "held part" if self.state.parts[name[5:]].kind == "tcp" else "part"
        if name.startswith("tool/"):
            return "tool"
        if name == "table":
            return "table"
        return "fixture" if name in FIXTURES else "robot"

    @property
    def allowed(self) -> frozenset[frozenset[str]]:
        """Object pairs allowed to touch in the current state (plus a motion's extras)."""
        return self._allowed

    @allowed.setter
    def allowed(self, pairs: Iterable[frozenset[str]]) -> None:
        new = frozenset(pairs)
        if new != self._allowed:
            self._allowed, self._allowed_cache = new, None

    def _allowed_rows(self) -> list[list[bool]]:
        """The allowed pairs as an object x object table of nested lists, for lookups one contact
        at a time (made once per allowed set)."""
        if self._allowed_cache is None:
            self._allowed_cache = self._index.allowed_matrix(self._allowed).tolist()
        return self._allowed_cache

    def _allowed_pairs(self) -> set[frozenset[str]]:
        """Contacts that are part of the state: tool on flange, part in fingers, part at rest."""
        pairs: set[frozenset[str]] = set()
        for tool, place in self.state.tools.items():
            if place.robot is not None:
                pairs |= {
                    frozenset((f"tool/{tool}", f"{place.robot}/{link}"))
                    for link in ("flange", "link6", "link5")
                }
            else:
                pairs.add(frozenset((f"tool/{tool}", "rack")))
        for part, att in self.state.parts.items():
            pairs |= self._part_pairs(part, att)
        pairs |= {frozenset((f"tool/{t}", f"part/{p}")) for t, p in self.state.gripping.items()}
        return pairs

    def _part_pairs(self, part: str, att: Attachment) -> set[frozenset[str]]:
        me = f"part/{part}"
        kind, ref = att.kind, att.ref
        if kind == "tcp":
            return {frozenset((me, f"tool/{ref}"))}
        if kind == "vise":
            return {frozenset((me, "vise"))}
        out = (
            {frozenset((me, "table")), frozenset((me, "tray")), frozenset((me, "bin"))}
            if kind == "world"
            else set()
        )
        if kind == "part":
            out.add(frozenset((me, f"part/{ref}")))
        neighbours = self._index.design_contacts.get(part, set())
        return out | {
            frozenset((me, f"part/{n}"))
            for n in neighbours
            if self.state.parts[n].reason in ("mated", "clamped")
        }

    # --- motions ----------------------------------------------------------------------------
    def check_motion(
        self, robot: str, waypoints: Iterable[Sequence[float]], extra: Iterable[frozenset[str]] = ()
    ) -> None:
        """Run ``robot`` through ``waypoints``; on the first forbidden contact restore and raise."""
        allowed = self.allowed
        self.allowed = allowed | set(extra)
        try:
            self._run(robot, _joint_rows(waypoints))
        finally:
            self.allowed = allowed

    @contextmanager
    def probe(self, robot: str) -> Iterator[Callable[[JointsLike], Hit | None]]:
        """Try ``robot`` at joint vectors without moving it: yields ``check(q)``, the deepest
        forbidden contact with the robot at ``q`` and what it carries (None if free).

        The same rules as :meth:`check_motion` (allowed pairs, only the robot's own geoms moving);
        afterwards the cell is exactly as it was (the state is never touched; only MuJoCo's copy
        of it moves).
        """
        chain = self._chain(robot)

        def check(q: JointsLike) -> Hit | None:
            joints = np.asarray(q, dtype=float)
            self._set_joints(robot, joints, chain, self._carried_at(robot, chain, joints))
            hits = self.hits()
            return max(hits, key=lambda h: h.depth) if hits else None

        saved = self.data.qpos.copy()
        try:
            with self._only_moving(robot):
                yield check
        finally:
            self._put_back(saved)

    def _run(self, robot: str, points: NDArray[np.float64]) -> None:
        """Check ``points`` (n, 6) in order, skipping those the last clearance proves free
        (:mod:`sweep`). The state changes only when all are free; MuJoCo's copy is restored from it
        on a collision."""
        if not len(points):
            return
        chain, saved = self._chain(robot), self.data.qpos.copy()
        carried = self._carried_qpos(robot, chain, points)
        skips = len(points) > _UNSKIPPABLE
        with self._only_moving(robot) as moving, self._margin(moving, skips):
            moved = sweep.travel(points, self._carried_radius(robot, moving)) if skips else None
            k = 0
            while True:
                self._set_joints(robot, points[k], chain, carried[k])
                hits, clearance = self._contacts()
                if hits and skips:
                    hits, clearance = self._unmargined(moving), 0.0
                if hits or k == len(points) - 1:
                    break
                k = k + 1 if moved is None else sweep.next_check(moved, k, clearance)
        if not hits:
            self._commit_joints(robot, points[-1])
            return
        worst = max(hits, key=lambda h: h.depth)
        self._put_back(saved)
        fraction = k / max(1, len(points) - 1)
        joints = tuple(points[k].tolist())
        raise CollisionError(worst.a, worst.b, worst.kind, worst.depth, fraction, joints=joints, robot=robot)

    def _put_back(self, qpos: NDArray[np.float64]) -> None:
        """MuJoCo's copy of the state as it was before a motion was tried: only joints and free
        bodies moved, so their coordinates are all there is to restore."""
        self.data.qpos[:] = qpos
        self._mj.mj_kinematics(self.model, self.data)

    @contextmanager
    def _margin(self, moving: NDArray[np.bool_], wanted: bool = True) -> Iterator[None]:
        """While a motion is checked, the moving geoms report forbidden pairs within :data:`sweep.MARGIN`
        (unless not ``wanted``: a motion with no waypoint to skip)."""
        if not wanted:
            yield
            return
        saved = (self.model.geom_margin.copy(), self.model.body_margin.copy())
        self.model.geom_margin[moving] = sweep.MARGIN
        # the broadphase tests bodies with their own margin, compiled from their geoms'
        self.model.body_margin[self.model.geom_bodyid[moving]] = sweep.MARGIN
        try:
            yield
        finally:
            self.model.geom_margin[:], self.model.body_margin[:] = saved

    def _unmargined(self, moving: NDArray[np.bool_]) -> list[Hit]:
        """The forbidden contacts here as a test without the margin reports them, the rule of
        :meth:`probe` (the planner's) and of a target check: MuJoCo's depth between two meshes is an
        estimate that moves with the margin (a held wheel by an axle: 0.59 mm with it, under the
        0.5 mm tolerance without), so a path the planner found free could fail its final check."""
        margins = self.model.geom_margin.copy(), self.model.body_margin.copy()
        self.model.geom_margin[moving] = 0.0  # the compiled model's own margin
        self.model.body_margin[self.model.geom_bodyid[moving]] = 0.0
        try:
            return self.hits()
        finally:
            self.model.geom_margin[:], self.model.body_margin[:] = margins

    def _carried_radius(self, robot: str, moving: NDArray[np.bool_]) -> float:
        """Radius (m) of the ball around the flange origin that holds the tool and what it carries."""
        carried = moving & ~self._index.robot_geoms[robot]
        if not carried.any():
            return 0.0
        offsets = np.linalg.norm(self.data.geom_xpos[carried] - self.flange(robot)[:3, 3], axis=1)
        return float(np.max(offsets + self.model.geom_rbound[carried]))

    @contextmanager
    def _only_moving(self, robot: str) -> Iterator[NDArray[np.bool_]]:
        """While ``robot`` moves, only its links, tool and carried parts can make new contacts, and
        only pairs that are not allowed are worth a narrow-phase test (:mod:`~roboasm.workcell.pairs`:
        still geoms never meet each other, a tool on its own flange or a part in its fingers is
        never tested), so the filter over ``data.contact`` sees the same forbidden pairs as before.
        The masks follow the allowed pairs as they are on entry: they must not change inside.
        """
        model = self.model
        saved = model.geom_contype.copy(), model.geom_conaffinity.copy()
        mounted = [f"tool/{t}" for t, p in self.state.tools.items() if p.robot == robot]
        carried = [f"part/{p}" for p in self._carried_by(robot)]
        moving, bits = self._filter(self._allowed, (f"{robot}/", *mounted, *carried))
        if bits is None:
            model.geom_conaffinity[~moving] = 0
        else:
            model.geom_contype[:], model.geom_conaffinity[:] = bits
        try:
            yield moving
        finally:
            model.geom_contype[:], model.geom_conaffinity[:] = saved

    def _filter(self, allowed: frozenset[frozenset[str]], movers: tuple[str, ...]) -> _Filter:
        """The moving geoms' mask and the :func:`~roboasm.workcell.pairs.filter_bits` for them (kept
        per allowed set and movers: a cell meets few combinations of what moves and what may touch)."""
        key = (allowed, movers)
        if key not in self._filters:
            moving = self._index.geoms_of(movers)
            colliding = (self._contype != 0) | (self._conaffinity != 0)
            matrix = self._index.allowed_matrix(allowed)
            self._filters[key] = moving, pairs.filter_bits(self._index.geom_object, moving, colliding, matrix)
        return self._filters[key]

    def _set_joints(self, robot: str, q: JointsLike, chain: _Chain, carried: NDArray[np.float64]) -> None:
        """Move one robot and everything hanging off it (fast path: state is written at the end).

        ``carried``: the free-joint coordinates of the chain's bodies, (bodies, 7), from
        :meth:`_carried_qpos`.
        """
        qpos = self.data.qpos
        qpos[self._index.arm_qpos[robot]] = q
        for adr, coordinates in zip(chain.qpos, carried, strict=True):
            qpos[adr : adr + 7] = coordinates
        self._mj.mj_kinematics(self.model, self.data)

    def _carried_qpos(self, robot: str, chain: _Chain, joints: NDArray[np.float64]) -> NDArray[np.float64]:
        """Free-joint coordinates (position, quaternion) of each body of ``chain`` with ``robot`` at
        each row of ``joints``: shape (len(joints), bodies, 7); computed for a whole motion at once."""
        if not chain.qpos:
            return np.empty((len(joints), 0, 7))
        flanges = self._index.bases[robot] @ kinematics.forward(joints)
        poses = flanges[:, None] @ chain.rel
        return np.concatenate([poses[..., :3, 3], _quaternions(poses[..., :3, :3])], axis=-1)

    def _carried_at(self, robot: str, chain: _Chain, joints: NDArray[np.float64]) -> NDArray[np.float64]:
        """:meth:`_carried_qpos` at one configuration, (bodies, 7): MuJoCo's own conversion per body
        (a batch conversion of one matrix costs more than it saves)."""
        out = np.empty((len(chain.qpos), 7))
        if not chain.qpos:
            return out
        poses = self._index.bases[robot] @ kinematics.forward(joints) @ chain.rel
        out[:, :3] = poses[:, :3, 3]
        for row, pose in zip(out, poses, strict=True):
            self._mj.mju_mat2Quat(row[3:], pose[:3, :3].ravel())
        return out

    def _chain(self, robot: str) -> _Chain:
        """What moves with ``robot`` and where it sits relative to the flange, for this motion."""
        inv = np.linalg.inv(self.flange(robot))
        tools = [t for t, p in self.state.tools.items() if p.robot == robot]
        parts = self._carried_by(robot)
        frames = [self.tool_frame(t) for t in tools] + [self.part_pose(p) for p in parts]
        qpos = [self._index.tool_qpos[t] for t in tools] + [self._index.part_qpos[p] for p in parts]
        return _Chain(qpos, np.array([inv @ f for f in frames]).reshape(-1, 4, 4))

    def _commit_joints(self, robot: str, q: NDArray[np.float64]) -> None:
        joints = dict(self.state.joints)
        joints[robot] = tuple(q.tolist())
        self.state = self.state.model_copy(update={"joints": joints})

    def _carried_by(self, robot: str) -> list[str]:
        tools = {t for t, p in self.state.tools.items() if p.robot == robot}
        carried = [p for p, a in self.state.parts.items() if a.kind == "tcp" and a.ref in tools]
        changed = True
        while changed:
            more = [
                p
                for p, a in self.state.parts.items()
                if a.kind == "part" and a.ref in carried and p not in carried
            ]
            carried += more
            changed = bool(more)
        return carried


def _joint_rows(waypoints: Iterable[Sequence[float]]) -> NDArray[np.float64]:
    """Waypoints as an (n, 6) array; ValueError for anything else (a caller's bug)."""
    rows = np.array(list(waypoints), dtype=float)
    if rows.size and (rows.ndim != 2 or rows.shape[1] != 6 or not np.isfinite(rows).all()):
        raise ValueError(f"waypoints must be rows of 6 finite joint angles, got shape {rows.shape}")
    return rows.reshape(-1, 6)


@dataclass(frozen=True)
class _Chain:
    """The tools and parts a robot carries: their free joints' qpos addresses and their poses
    relative to its flange, (bodies, 4, 4), in the same order."""

    qpos: list[int]
    rel: NDArray[np.float64]


def _quaternions(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternions (w, x, y, z) of rotation matrices (..., 3, 3), by Shepperd's method: each
    row of the symmetric 4x4 form is 4 q_k q; the one of the largest q_k is taken, so the result
    is exact at half turns too (a tool pointing down)."""
    m = r.reshape(-1, 3, 3)
    m00, m01, m02 = m[:, 0, 0], m[:, 0, 1], m[:, 0, 2]
    m10, m11, m12 = m[:, 1, 0], m[:, 1, 1], m[:, 1, 2]
    m20, m21, m22 = m[:, 2, 0], m[:, 2, 1], m[:, 2, 2]
    rows = np.array(
        [
            [1 + m00 + m11 + m22, m21 - m12, m02 - m20, m10 - m01],
            [m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20],
            [m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21],
            [m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22],
        ]
    )
    pick = np.argmax(np.stack([rows[k, k] for k in range(4)]), axis=0)
    q: NDArray[np.float64] = rows[pick, :, np.arange(len(m))]
    unit: NDArray[np.float64] = (q / np.linalg.norm(q, axis=1, keepdims=True)).reshape(*r.shape[:-2], 4)
    return unit
