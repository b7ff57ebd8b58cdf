"""``roboasm view``: a run's verified motion played in 3D, in one self-contained web page.

The scene is the run's own MuJoCo model: every visual geom (groups 0-2, not the convex collision
pieces) with its body, local pose, colour and, for a mesh, its triangles. The motion is the
verified steps' motion logs, replayed on that model: each command's joint path moves its robot,
sampled every :data:`STEP` rad at most. What the commands did to parts is replayed from their
effects: a part grasped goes with the tool's TCP, one released or seated stays where it is. A tool
is taken from or left in its rack where the path passes nearest its slot. At each subtask's end the
cell is set to the state the run stored, so any drift stops there. Each frame holds every body's
world pose.

The page inlines three.js (``vendor/three.cjs``, MIT, from the npm registry) and the data, and
loads nothing from anywhere. It exposes ``window.roboasmView`` (frames, subtask marks,
``setFrame(k)``, ``bodyPosition(name)``, ``colorOf(name)``), so a browser test can read what it
shows. With ``attempts``, each failed attempt that moved follows the verified run as its own
segment: its subtask's start, its commands to the failing one, its robot at the joints the error
names, where the colliding pair is drawn magenta.
"""

from __future__ import annotations

import base64
import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.api.types import LogEntry
from roboasm.records import AttemptRecord, RunRecord, StepRecord
from roboasm.templating import strict_environment
from roboasm.workcell.cell import Cell
from roboasm.workcell.layout import Layout
from roboasm.workcell.state import Attachment, CellState, ToolPlace

__all__ = ["STEP", "ViewData", "view_data", "write_view"]

STEP = 0.05
"""Largest joint change (rad) between two frames: 3 degrees, smooth at 30 frames a second."""
_VISUAL_GROUPS = (0, 1, 2)
"""The visual geoms: the convex collision pieces are group 3."""
_GEOM_NAMES = {0: "plane", 2: "sphere", 3: "capsule", 4: "ellipsoid", 5: "cylinder", 6: "box", 7: "mesh"}


@dataclass
class ViewData:
    """What the page shows: the scene, one pose per body per frame, the subtasks' first frames."""

    bodies: list[str]
    geoms: list[dict[str, Any]]
    meshes: list[dict[str, str]]
    frames: list[NDArray[np.float32]] = field(default_factory=list)
    marks: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> str:
        """The page's data: poses as base64 float32 (x, y, z, qw, qx, qy, qz per body per frame)."""
        poses = (
            np.stack(self.frames).astype(np.float32) if self.frames else np.zeros((0, len(self.bodies), 7))
        )
        data = {
            "bodies": self.bodies,
            "geoms": self.geoms,
            "meshes": self.meshes,
            "frames": len(self.frames),
            "poses": base64.b64encode(np.ascontiguousarray(poses, dtype=np.float32).tobytes()).decode(),
            "marks": self.marks,
        }
        return json.dumps(data, separators=(",", ":")).replace("</", "<\\/")


def view_data(record: RunRecord, layout: Layout, *, attempts: bool = False) -> ViewData:
    """The scene of ``layout`` and the verified motion of ``record`` on it; with ``attempts``, then
    each failed attempt that moved, from its subtask's start to where it failed."""
    cell = Cell(layout)
    view = _scene(cell)
    state = CellState.model_validate(record.initial_state) if record.initial_state else cell.state
    cell.apply(state)
    view.frames.append(_poses(cell))
    for step in record.verified():
        view.marks.append(_mark(step.subtask, step.script or "", len(view.frames)))
        for entry in step.log:
            state = _replay(cell, state, entry, view)
        if step.state_after is not None:
            state = CellState.model_validate(step.state_after)
            cell.apply(state)
            view.frames.append(_poses(cell))
    if attempts:
        for before, step, attempt in _failed(record, cell.state):
            _play_attempt(cell, view, before, step.subtask, attempt)
    return view


def _failed(record: RunRecord, first: CellState) -> list[tuple[CellState, StepRecord, AttemptRecord]]:
    """Each failed attempt with a motion log, with the state its subtask started from."""
    return [
        (CellState.model_validate(before) if before is not None else first, step, a)
        for before, step in record.starts()
        for a in step.attempts
        if not a.passed and a.log
    ]


def _play_attempt(
    cell: Cell, view: ViewData, before: CellState, subtask: Any, attempt: AttemptRecord
) -> None:
    """A failed attempt's segment: its commands replayed, then its robot at the failing joints."""
    cell.apply(before)
    mark = _mark(subtask, attempt.script or "", len(view.frames))
    fields = (attempt.failure or {}).get("fields") or {}
    pair = [str(fields[k]) for k in ("body_a", "body_b") if k in fields]
    view.marks.append(
        mark | {"attempt": attempt.attempt, "failure": attempt.feedback.split("\n")[0], "pair": pair}
    )
    view.frames.append(_poses(cell))
    state = before
    for entry in attempt.log:
        state = _replay(cell, state, entry, view)
    if "robot" in fields and "joints" in fields:
        joints = tuple(float(v) for v in fields["joints"])
        cell.apply(state.model_copy(update={"joints": state.joints | {str(fields["robot"]): joints}}))
        view.frames.append(_poses(cell))


def write_view(record: RunRecord, layout: Layout, folder: Path, *, attempts: bool = False) -> Path:
    """Write ``folder/index.html``, the run's 3D view (with ``attempts``, the failed attempts
    too); returns its path."""
    page = strict_environment("roboasm.export", "templates").get_template("view.html.j2")
    three = resources.files("roboasm.export").joinpath("vendor/three.cjs").read_text(encoding="utf-8")
    html = page.render(
        title=f"roboasm view: {record.run_id}",
        three=three,
        data=view_data(record, layout, attempts=attempts).to_json(),
    )
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "index.html"
    path.write_text(html, encoding="utf-8")
    return path


def _mark(subtask: Any, script: str, frame: int) -> dict[str, Any]:
    return {
        "id": subtask.id,
        "behavior": subtask.behavior.value,
        "description": subtask.description,
        "frame": frame,
        "script": script,
        "attempt": None,
        "pair": [],
    }


# --- the scene ----------------------------------------------------------------------------------
def _scene(cell: Cell) -> ViewData:
    import mujoco

    m = cell.model
    bodies = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in range(m.nbody)]
    geoms = [_geom(m, g) for g in range(m.ngeom) if int(m.geom_group[g]) in _VISUAL_GROUPS]
    used = sorted({g["mesh"] for g in geoms if g["mesh"] is not None})
    index = {mesh: k for k, mesh in enumerate(used)}
    for g in geoms:
        g["mesh"] = index.get(g["mesh"]) if g["mesh"] is not None else None
    return ViewData(
        bodies, [g for g in geoms if g["type"] in _GEOM_NAMES.values()], [_mesh(m, k) for k in used]
    )


def _geom(m: Any, g: int) -> dict[str, Any]:
    mat = int(m.geom_matid[g])
    rgba = m.mat_rgba[mat] if mat >= 0 else m.geom_rgba[g]
    kind = _GEOM_NAMES.get(int(m.geom_type[g]), "other")
    import mujoco

    return {
        "name": mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "",
        "body": int(m.geom_bodyid[g]),
        "type": kind,
        "size": [round(float(v), 6) for v in m.geom_size[g]],
        "pos": [round(float(v), 6) for v in m.geom_pos[g]],
        "quat": [round(float(v), 6) for v in m.geom_quat[g]],
        "rgba": [round(float(v), 3) for v in rgba],
        "mesh": int(m.geom_dataid[g]) if kind == "mesh" else None,
    }


def _mesh(m: Any, k: int) -> dict[str, str]:
    v0, nv = int(m.mesh_vertadr[k]), int(m.mesh_vertnum[k])
    f0, nf = int(m.mesh_faceadr[k]), int(m.mesh_facenum[k])
    vertices = np.ascontiguousarray(m.mesh_vert[v0 : v0 + nv], dtype=np.float32)
    faces = np.ascontiguousarray(m.mesh_face[f0 : f0 + nf], dtype=np.int32)
    return {
        "v": base64.b64encode(vertices.tobytes()).decode(),
        "f": base64.b64encode(faces.tobytes()).decode(),
    }


def _poses(cell: Cell) -> NDArray[np.float32]:
    return np.hstack([cell.data.xpos, cell.data.xquat]).astype(np.float32)


# --- the motion ---------------------------------------------------------------------------------
def _replay(cell: Cell, state: CellState, entry: LogEntry, view: ViewData) -> CellState:
    """Play one command's joint path into ``view``; the state it leaves."""
    if entry.result != "ok" or entry.robot is None:
        return state
    robot = entry.robot
    path = _sampled(entry.joint_path)
    change = _tool_change(cell, state, entry, path)
    for k, q in enumerate(path):
        state = state.model_copy(update={"joints": state.joints | {robot: tuple(float(v) for v in q)}})
        if change is not None and k == change[0]:
            state = change[1](state)
        cell.apply(state)
        view.frames.append(_poses(cell))
    return _effects(cell, state, entry)


def _sampled(path: list[tuple[float, ...]]) -> list[NDArray[np.float64]]:
    """The path's waypoints, thinned so that no joint moves more than :data:`STEP` between two."""
    out: list[NDArray[np.float64]] = []
    for q in (np.asarray(p, dtype=float) for p in path):
        if not out or float(np.abs(q - out[-1]).max()) >= STEP:
            out.append(q)
    if path and (not out or not np.allclose(out[-1], path[-1])):
        out.append(np.asarray(path[-1], dtype=float))
    return out


def _tool_change(
    cell: Cell, state: CellState, entry: LogEntry, path: list[NDArray[np.float64]]
) -> tuple[int, Any] | None:
    """(waypoint, state change) of a tool taken or left: where the flange passes nearest the slot."""
    robot = entry.robot or ""
    if entry.command == "pick_tool" and entry.args.get("tool") in state.tools:
        tool = entry.args["tool"]
        slot = state.tools[tool].pose
        assert slot is not None
        return _nearest(cell, robot, path, slot.matrix()), lambda s: _mounted(s, tool, ToolPlace(robot=robot))
    mounted = next((t for t, p in state.tools.items() if p.robot == robot), None)
    if entry.command == "return_tool" and mounted is not None:
        rack = cell.layout.tool_slots[mounted]
        return _nearest(cell, robot, path, rack.matrix()), lambda s: _mounted(
            s, mounted, ToolPlace(pose=rack)
        )
    return None


def _nearest(cell: Cell, robot: str, path: list[NDArray[np.float64]], slot: NDArray[np.float64]) -> int:
    mount = cell.changer(robot)
    gaps = [
        float(np.linalg.norm((cell.flange(robot, q.tolist()) @ mount)[:3, 3] - slot[:3, 3])) for q in path
    ]
    return int(np.argmin(gaps)) if gaps else 0


def _mounted(state: CellState, tool: str, place: ToolPlace) -> CellState:
    return state.model_copy(update={"tools": state.tools | {tool: place}})


def _effects(cell: Cell, state: CellState, entry: LogEntry) -> CellState:
    """What the command did to parts: grasped goes with the TCP, released or seated stays put."""
    tool = next((t for t, p in state.tools.items() if p.robot == entry.robot), None)
    parts = dict(state.parts)
    effects = entry.effects
    if (part := effects.get("grasped")) in parts and tool is not None:
        rel = np.linalg.inv(cell.tcp(tool)) @ cell.part_pose(part)
        parts[part] = Attachment.held(tool, rel)
    if (part := effects.get("released")) in parts and effects.get("rest") != "mated":
        parts[part] = Attachment.resting(cell.part_pose(part))
    if (part := effects.get("seated")) in parts and (host := effects.get("host")) in parts:
        parts[part] = Attachment.mated(host, np.linalg.inv(cell.part_pose(host)) @ cell.part_pose(part))
    return state.model_copy(update={"parts": parts})
