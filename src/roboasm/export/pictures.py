"""Pictures of the cell for a run report: one PNG per verified subtask, in the state it left.

One MuJoCo model and one offscreen renderer serve every picture (the renderer's GL context is what
costs time to make); each state is written into the model, the scene is updated and rendered.
Rendering is optional: without a headless GL backend (EGL, or OSMesa with ``MUJOCO_GL=osmesa``)
:func:`render_steps` raises :class:`PictureError`, and the report is written without pictures.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import ValidationError

from roboasm.errors import RoboasmError, valid_names
from roboasm.records import RunRecord
from roboasm.workcell.cell import Cell
from roboasm.workcell.layout import Layout
from roboasm.workcell.render import write_png
from roboasm.workcell.state import CellState

__all__ = ["INITIAL", "PictureError", "render_steps"]

INITIAL = "initial"
"""The key (and file stem) of the picture of the cell before the first subtask."""

_GEOM_GROUPS = (1, 1, 1, 0, 0, 0)
"""Visible geom groups: the visual meshes (0-2), not the convex collision pieces."""


_MAX_SIDE = 4096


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
    with _renderer(cell.model, size) as draw:
        for key, data in states.items():
            cell.apply(_state(key, data))
            paths[key] = folder / f"{key}.png"
            write_png(paths[key], draw(cell.data, camera))
    return paths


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

    def draw(data: Any, camera: str) -> NDArray[np.uint8]:
        """Render ``data`` from ``camera``."""
        mujoco.mj_camlight(model, data)  # mj_kinematics leaves camera poses stale
        renderer.update_scene(data, camera=camera, scene_option=option)
        return np.asarray(renderer.render(), dtype=np.uint8)

    try:
        yield draw
    finally:
        renderer.close()
