"""Write an assembly as a mesh-only one: one mesh file per product and a poses file.

Two layouts, the two :mod:`roboasm.design.mesh_reader` reads: ``poses.yaml`` (this project's:
units, then per part its name, mesh, position and quaternion) and ASAP's ``config.json`` (one
``<k>.obj`` per part instance, a ``final_state`` of position and fixed-axis x-y-z angles each, no
unit). Used by tests and benchmarks to put any STEP-read design through the mesh path.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Literal

import numpy as np
import trimesh
import yaml
from numpy.typing import NDArray

from roboasm.design.meshes import triangulate
from roboasm.design.raw import RawAssembly
from roboasm.types import Pose

__all__ = ["write_meshes"]


def write_meshes(
    raw: RawAssembly, folder: Path, *, layout: Literal["poses", "asap"] = "poses", suffix: str = ".stl"
) -> Path:
    """Write ``raw`` (read from STEP: every part has its shape) into ``folder``, lengths in mm;
    returns the poses file. ``suffix`` is the mesh format of the ``poses`` layout (ASAP's is OBJ)."""
    folder.mkdir(parents=True, exist_ok=True)
    if layout == "asap":
        return _asap(raw, folder)
    parts = []
    for p in raw.parts:
        file = folder / f"{p.product}{suffix}"
        if not file.exists():
            _mesh(p.shape, p.product).export(file)
        quaternion = Pose.from_matrix(p.placement).quaternion
        parts.append(
            {
                "name": p.name,
                "mesh": file.name,
                "position": [round(float(v) * 1e3, 9) for v in p.placement[:3, 3]],
                "quaternion": [float(v) for v in quaternion],
            }
        )
    path = folder / "poses.yaml"
    path.write_text(yaml.safe_dump({"units": "mm", "parts": parts}, sort_keys=False), encoding="utf-8")
    return path


def _asap(raw: RawAssembly, folder: Path) -> Path:
    config = {}
    for k, p in enumerate(raw.parts):
        _mesh(p.shape, p.product).export(folder / f"{k}.obj")
        position = [float(v) * 1e3 for v in p.placement[:3, 3]]
        config[str(k)] = {"final_state": position + _angles(p.placement[:3, :3])}
    path = folder / "config.json"
    path.write_text(json.dumps(config, indent=1), encoding="utf-8")
    return path


def _mesh(shape: object, key: str) -> trimesh.Trimesh:
    mesh = triangulate(shape, key)
    return trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)


def _angles(r: NDArray[np.float64]) -> list[float]:
    """Fixed-axis x-y-z angles (rad) of a rotation: ``r = Rz(c) Ry(b) Rx(a)``."""
    b = math.asin(-max(-1.0, min(1.0, float(r[2, 0]))))
    if abs(math.cos(b)) < 1e-9:  # gimbal lock: put all of the turn about z into x
        return [math.atan2(-float(r[1, 2]), float(r[1, 1])), b, 0.0]
    return [math.atan2(float(r[2, 1]), float(r[2, 2])), b, math.atan2(float(r[1, 0]), float(r[0, 0]))]
