"""Pictures of the cell for a run report: per verified subtask, in the state it left, an overview
and a close-up of where it happened.

The close-up looks at the subtask's part (its box centre), else the TCP of the subtask's tool or
robot, from the overview's side and 30 degrees above, from far enough that the part's box
spans a third of the picture's height. Robot parts and tools stay in view around small parts
(never nearer than 12 cm).

One MuJoCo model and one offscreen renderer serve every picture (the renderer's GL context is what
costs time to make); each state is written into the model, the scene is updated and rendered.
Rendering is optional: without a headless GL backend (EGL, or OSMesa with ``MUJOCO_GL=osmesa``)
:func:`render_steps` raises :class:`PictureError`, and the report is written without pictures.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import ValidationError

from roboasm.errors import RoboasmError, valid_names
from roboasm.records import RunRecord
from roboasm.types import Subtask
from roboasm.workcell.cell import Cell
from roboasm.workcell.layout import Layout
from roboasm.workcell.render import write_png
from roboasm.workcell.state import CellState

__all__ = ["CLOSE_UP", "INITIAL", "PictureError", "close_up", "collision_png", "failure_key", "render_steps"]

INITIAL = "initial"
"""The key (and file stem) of the picture of the cell before the first subtask."""

_GEOM_GROUPS = (1, 1, 1, 0, 0, 0)
"""Visible geom groups: the visual meshes (0-2), not the convex collision pieces."""


_MAX_SIDE = 4096

CLOSE_UP = "-close"
"""The suffix of a step's close-up picture key (and file stem): ``s03-close``."""
_SPAN = 1 / 3
"""The part's box spans this much of the close-up's height."""
_NEAREST = 0.12
"""No nearer (m): the gripper holding a small part stays in the picture."""
_TOOL_SIZE = 0.12
"""What is framed at a TCP (m): a tool, the default rack's largest body being 12 cm long."""
_PICTURED = frozenset({"robot", "joints", "body_a", "body_b"})
"""The fields a collision needs for its picture: where the robot was and what it hit."""
_MARKED = (0.95, 0.0, 0.95, 1.0)
"""The colour a colliding pair is drawn in: magenta, which nothing in the cell is (the tray is red)."""
_AZIMUTH, _ELEVATION = 90.0, -30.0
"""From the front, where the overview camera stands (-y), 30 degrees above: MuJoCo's free camera
angles (degrees)."""


class PictureError(RoboasmError):
    """The pictures cannot be made (no headless GL, an unknown camera, a state that does not fit)."""


def render_steps(
    record: RunRecord,
    layout: Layout,
    folder: Path,
    *,
    size: tuple[int, int] = (640, 480),
    camera: str = "overview",
) -> dict[str, Path]:
    """Render ``initial.png`` and ``<step id>.png`` per verified step into ``folder``; key -> path.

    ``size`` is (width, height) in pixels; ``camera`` a scene camera of the layout (``overview``,
    ``top``) or a wrist camera. Raises :class:`PictureError` if no picture can be rendered.
    """
    states = _states(record)
    if not states:
        return {}
    cell = Cell(layout)
    _check_camera(cell.model, camera)
    folder.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    subtasks = {s.subtask.id: s.subtask for s in record.steps}
    with _renderer(cell.model, size) as draw:
        for key, data in states.items():
            cell.apply(_state(key, data))
            paths[key] = folder / f"{key}.png"
            write_png(paths[key], draw(cell.data, camera))
            if key in subtasks:
                paths[key + CLOSE_UP] = folder / f"{key}{CLOSE_UP}.png"
                write_png(paths[key + CLOSE_UP], draw(cell.data, close_up(cell, subtasks[key])))
        for key, (state, fields) in _collisions(record).items():
            paths[key] = folder / f"{key}.png"
            write_png(paths[key], _collision_picture(cell, draw, _state(key, state), fields))
    return paths


def collision_png(
    layout: Layout, state: CellState, fields: dict[str, Any], size: tuple[int, int] = (640, 480)
) -> bytes | None:
    """The picture of a collision (see :func:`render_steps`) as PNG bytes, from the state its
    subtask started in; None if the failure names no robot, joints and pair."""
    from roboasm.workcell.render import png_bytes

    if not set(fields) >= _PICTURED:
        return None
    cell = Cell(layout)
    with _renderer(cell.model, size) as draw:
        return png_bytes(_collision_picture(cell, draw, state, fields))


def failure_key(step: str, attempt: int) -> str:
    """The picture key (and file stem) of a failed attempt's collision: ``s03-a1``."""
    return f"{step}-a{attempt}"


def _collisions(record: RunRecord) -> dict[str, tuple[dict[str, Any], dict[str, Any]]]:
    """Picture key -> (the cell state the subtask started from, the collision's fields), for each
    attempt that failed on a collision whose robot and joints it names."""
    return {
        failure_key(step.subtask.id, a.attempt): (before, fields)
        for before, step in record.starts()
        for a in step.attempts
        if before is not None and set(fields := (a.failure or {}).get("fields") or {}) >= _PICTURED
    }


def _collision_picture(cell: Cell, draw: Any, state: CellState, fields: dict[str, Any]) -> NDArray[np.uint8]:
    """The cell as the subtask started, the failing robot at the joints where it collided, the
    colliding pair drawn magenta, seen close up between the two."""

    robot, joints = str(fields["robot"]), tuple(float(v) for v in fields["joints"])
    cell.apply(state.model_copy(update={"joints": state.joints | {robot: joints}}))
    m = cell.model
    geoms = [g for name in (fields["body_a"], fields["body_b"]) for g in _geoms_of(m, str(name))]
    saved = m.geom_rgba[geoms].copy(), m.geom_matid[geoms].copy()
    m.geom_rgba[geoms], m.geom_matid[geoms] = _MARKED, -1
    try:
        at = np.mean([cell.data.geom_xpos[g] for g in geoms], axis=0) if geoms else np.zeros(3)
        return np.asarray(draw(cell.data, _camera(m, at, 2 * _TOOL_SIZE)))
    finally:
        m.geom_rgba[geoms], m.geom_matid[geoms] = saved


def _geoms_of(m: Any, name: str) -> list[int]:
    """The visual geoms of body ``name``, or the geom of that name (the table is one)."""
    import mujoco

    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
    if body >= 0:
        return [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_group[g] <= 2]
    geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, name)
    return [geom] if geom >= 0 else []


def close_up(cell: Cell, subtask: Subtask) -> Any:
    """A MuJoCo free camera (``mujoco.MjvCamera``) on where ``subtask`` happened, in the cell's
    present state: its part's box centre, else its tool's or robot's TCP."""
    return _camera(cell.model, *_focus(cell, subtask))


def _camera(model: Any, at: NDArray[np.float64], size: float) -> Any:
    """A free camera on ``at`` from the front and above, far enough that ``size`` (m) spans
    :data:`_SPAN` of the picture's height (never nearer than :data:`_NEAREST`)."""
    import mujoco

    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = at
    fovy = math.radians(float(model.vis.global_.fovy))
    camera.distance = max(_NEAREST, size / _SPAN / (2 * math.tan(fovy / 2)))
    camera.azimuth, camera.elevation = _AZIMUTH, _ELEVATION
    return camera


def _focus(cell: Cell, subtask: Subtask) -> tuple[NDArray[np.float64], float]:
    """The point to look at (world, m) and the size (m) to frame."""
    if subtask.part is not None and subtask.part in cell.state.parts:
        part = cell.layout.assembly.part(subtask.part)
        lo, hi = np.asarray(part.bbox.min), np.asarray(part.bbox.max)
        centre = np.linalg.inv(part.pose.matrix()) @ np.append((lo + hi) / 2, 1.0)
        return (cell.part_pose(subtask.part) @ centre)[:3], float(np.linalg.norm(hi - lo))
    tool = subtask.tool or _mounted(cell, subtask.robot)
    if tool is not None:
        return cell.tcp(tool)[:3, 3], _TOOL_SIZE
    robot = subtask.robot or next(iter(cell.state.joints))
    return cell.flange(robot)[:3, 3], _TOOL_SIZE


def _mounted(cell: Cell, robot: str | None) -> str | None:
    return next((t for t, place in cell.state.tools.items() if robot and place.robot == robot), None)


def _states(record: RunRecord) -> dict[str, dict[str, Any]]:
    """Picture key -> cell state JSON: the initial state (if recorded), then each verified step's."""
    states = {} if record.initial_state is None else {INITIAL: record.initial_state}
    for step in record.verified():
        if step.state_after is not None:
            states[step.subtask.id] = step.state_after
    return states


def _state(key: str, data: dict[str, Any]) -> CellState:
    """The cell state ``data`` of picture ``key``; an invalid one is a :class:`PictureError`."""
    try:
        return CellState.model_validate(data)
    except ValidationError as exc:
        raise PictureError(f"{key}: the recorded cell state is not valid: {exc.errors()[0]['msg']}") from None


def _check_camera(model: Any, camera: str) -> None:
    """``camera`` must be one of the model's cameras."""
    import mujoco

    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]
    if camera not in names:
        raise PictureError(f"unknown camera {camera!r} ({valid_names(n for n in names if n)})")


@contextmanager
def _renderer(model: Any, size: tuple[int, int]) -> Iterator[Any]:
    """A function ``draw(data, camera) -> RGB array`` on one offscreen renderer, closed afterwards."""
    import mujoco

    width, height = size
    if not (16 <= width <= _MAX_SIDE and 16 <= height <= _MAX_SIDE):
        raise PictureError(f"bad picture size {width}x{height}: 16..{_MAX_SIDE} pixels each")
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)  # the offscreen buffer
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    try:
        renderer = mujoco.Renderer(model, height, width)
    except Exception as exc:  # ImportError, RuntimeError, OSError, mujoco.FatalError: no usable GL
        raise PictureError(
            f"cannot render offscreen ({type(exc).__name__}: {exc}); the pictures need a headless GL "
            "backend: EGL (libEGL, the default) or OSMesa (set MUJOCO_GL=osmesa)"
        ) from exc
    option = mujoco.MjvOption()
    option.geomgroup[:] = _GEOM_GROUPS

    def draw(data: Any, camera: Any) -> NDArray[np.uint8]:
        """Render ``data`` from ``camera`` (a camera name, or a ``mujoco.MjvCamera``)."""
        mujoco.mj_camlight(model, data)  # mj_kinematics leaves camera poses stale
        renderer.update_scene(data, camera=camera, scene_option=option)
        return np.asarray(renderer.render(), dtype=np.uint8)

    try:
        yield draw
    finally:
        renderer.close()
