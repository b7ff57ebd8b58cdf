"""Offscreen pictures of the cell on the CPU (MuJoCo with EGL, else OSMesa; shadows off)."""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.errors import InputError, valid_names

__all__ = ["png_bytes", "render_image", "write_png"]


def _ensure_gl() -> None:
    """Pick a headless GL backend before MuJoCo creates a context."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    if os.environ["MUJOCO_GL"] == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")


def render_image(
    model: Any, data: Any, camera: str = "overview", size: tuple[int, int] = (960, 720)
) -> NDArray[np.uint8]:
    """Render ``camera`` (a scene or wrist camera name) as an RGB array of ``size`` (w, h)."""
    _ensure_gl()
    import mujoco

    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, i) for i in range(model.ncam)]
    if camera not in names:
        raise InputError(f"unknown camera {camera!r}", "--camera", valid_names(n for n in names if n))
    width, height = size
    mujoco.mj_camlight(model, data)  # mj_kinematics leaves camera poses stale
    renderer = mujoco.Renderer(model, height, width)
    try:
        option = mujoco.MjvOption()
        option.geomgroup[:] = [1, 1, 1, 0, 0, 0]  # groups 0-2: no convex pieces
        renderer.update_scene(data, camera=camera, scene_option=option)
        return np.asarray(renderer.render(), dtype=np.uint8)
    finally:
        renderer.close()


def write_png(path: Path, image: NDArray[np.uint8]) -> None:
    """Write an RGB array as a PNG file (stdlib zlib; no imaging library needed)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(png_bytes(image))


def png_bytes(image: NDArray[np.uint8]) -> bytes:
    """An RGB array as the bytes of a PNG file."""
    height, width, _ = image.shape
    raw = b"".join(b"\x00" + image[row].tobytes() for row in range(height))

    def chunk(tag: bytes, body: bytes) -> bytes:
        return (
            struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)
        )

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw, 6))
        + chunk(b"IEND", b"")
    )
