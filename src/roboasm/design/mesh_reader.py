"""Read a mesh-only assembly: one mesh file per part (OBJ, STL, PLY, GLB) and a poses file.

Two poses files are read:

* ``poses.yaml``, this project's::

      units: mm              # of the meshes and positions: mm, cm, m or in (else inferred)
      parts:
        - name: Base-Plate   # the part's name (default: the mesh file's stem)
          mesh: base.obj     # beside poses.yaml
          position: [0, 0, 0]
          rotation: [0, 0, 1.5708]   # radians about fixed x, then y, then z; or
          # quaternion: [w, x, y, z]

* ASAP's ``config.json`` (yunshengtian/ASAP, ``assets/*/original/``): per mesh stem a
  ``final_state`` ``[x, y, z]`` or ``[x, y, z, rx, ry, rz]`` (the same fixed-axis x-y-z angles);
  every ``.obj`` in the folder is a part, one the file does not list stays where its mesh is.

Where no unit is given, the one that makes the assembly's size nearest 10 cm is taken (the middle,
on a log scale, of the 1 cm to 1 m that a two-UR-10e cell with a bench vise assembles) and named in
a warning. Each closed mesh becomes a solid with its cylinders fitted (:mod:`mesh_solids`), so
contacts, fits, holes and the sequence come from the geometry as for a STEP file; an open mesh is
a warning, and then no part's solid is used.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from roboasm.design.raw import RawAssembly, RawGeometry, RawPart
from roboasm.errors import CadError, valid_names

__all__ = ["MESH_SUFFIXES", "is_mesh_assembly", "mesh_files", "poses_file", "read_meshes"]

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb")
_UNITS_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}
_TYPICAL_SIZE_MM = 100.0
"""The size an unlabelled assembly is taken to be nearest (log scale): 10 cm, the middle of 1 cm to
1 m, what a two-UR-10e cell with a bench vise assembles."""
_POSES = "poses.yaml"
_ASAP = "config.json"


def is_mesh_assembly(path: Path) -> bool:
    """True for a poses file (``poses.yaml``, ASAP ``config.json``) or a folder holding one."""
    file = _poses_file(path)
    return file is not None and (file.name == _POSES or _is_asap(file))


def mesh_files(poses: Path) -> list[Path]:
    """The poses file and every mesh file it places (to copy a design)."""
    return [poses, *(file for _, file, _ in _entries(poses))]


def poses_file(path: Path) -> Path:
    """The poses file of a mesh assembly (``path`` itself, or in the folder ``path``)."""
    poses = _poses_file(path)
    if poses is None:
        raise CadError("no poses file", str(path), f"a mesh assembly folder holds {_POSES} or {_ASAP}")
    return poses


def read_meshes(path: Path) -> RawAssembly:
    """Read the mesh assembly of a poses file (or the folder holding it); lengths in metres."""
    poses = poses_file(path)
    warnings: list[str] = []
    entries = _entries(poses)
    loaded = {file: _load(file) for _, file, _ in entries}  # a file several parts share: read once
    meshes = [loaded[file] for _, file, _ in entries]
    to_mm = _unit_mm(poses, meshes, entries, warnings)
    closed = all(m.is_watertight for m in meshes)
    for (_, file, _), m in zip(entries, meshes, strict=True):
        if not m.is_watertight:
            warnings.append(
                f"{file.name}: mesh not closed: no part's solid is used (no contacts or sequence)"
            )
    name = poses.parent.resolve().name
    solids = {file: _solid(m, to_mm) if closed else (None, None) for file, m in loaded.items()}
    parts = [_part(name, e, m, to_mm, solids[e[1]]) for e, m in zip(entries, meshes, strict=True)]
    return RawAssembly(name, str(poses), "mesh", _unit_name(to_mm), parts, warnings=warnings)


def _poses_file(path: Path) -> Path | None:
    if path.is_dir():
        return next((path / n for n in (_POSES, _ASAP) if (path / n).is_file()), None)
    return path if path.is_file() and path.name in (_POSES, _ASAP) else None


def _is_asap(file: Path) -> bool:
    try:
        data = json.loads(file.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError):
        return False
    return (
        isinstance(data, dict)
        and bool(data)
        and all(isinstance(v, dict) and "final_state" in v for v in data.values())
    )


_Entry = tuple[str, Path, NDArray[np.float64]]  # name, mesh file, pose (unit of the file)


def _entries(poses: Path) -> list[_Entry]:
    return _asap_entries(poses) if poses.name == _ASAP else _yaml_entries(poses)


def _asap_entries(poses: Path) -> list[_Entry]:
    data = json.loads(poses.read_text(encoding="utf-8"))
    files = sorted(f for f in poses.parent.iterdir() if f.suffix.lower() == ".obj")
    return [
        (f.stem, f, _state(data.get(f.stem, {}).get("final_state"), f"{poses}: {f.stem}.final_state"))
        for f in files
    ]


def _state(state: Any, where: str) -> NDArray[np.float64]:
    if state is None:
        return np.eye(4)
    if (
        not isinstance(state, list)
        or len(state) not in (3, 6)
        or not all(isinstance(v, int | float) for v in state)
    ):
        raise CadError("a state must be [x, y, z] or [x, y, z, rx, ry, rz]", where)
    return _pose([float(v) for v in state[:3]], [float(v) for v in state[3:]] or [0.0, 0.0, 0.0], None)


def _yaml_entries(poses: Path) -> list[_Entry]:
    where = str(poses)
    try:
        data = yaml.safe_load(poses.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise CadError(f"not valid YAML: {str(exc).splitlines()[0]}", where) from None
    parts = data.get("parts") if isinstance(data, dict) else None
    if not isinstance(parts, list) or not parts:
        raise CadError("no parts: a list 'parts' of {name, mesh, position, rotation} is needed", where)
    return [_yaml_entry(poses, p, f"{where}: parts[{k}]") for k, p in enumerate(parts)]


def _yaml_entry(poses: Path, entry: Any, where: str) -> _Entry:
    if not isinstance(entry, dict) or not isinstance(entry.get("mesh"), str):
        raise CadError("each part needs 'mesh' (a file beside the poses file)", where)
    file = poses.parent / entry["mesh"]
    if file.suffix.lower() not in MESH_SUFFIXES or not file.is_file():
        raise CadError(
            f"mesh {entry['mesh']!r} not found or not a mesh file",
            where,
            f"valid: {', '.join(MESH_SUFFIXES)}",
        )
    pose = _pose(
        _vector(entry.get("position", [0, 0, 0]), 3, f"{where}.position"),
        _vector(entry.get("rotation", [0, 0, 0]), 3, f"{where}.rotation"),
        None if entry.get("quaternion") is None else _vector(entry["quaternion"], 4, f"{where}.quaternion"),
    )
    return str(entry.get("name") or file.stem), file, pose


def _vector(value: Any, n: int, where: str) -> list[float]:
    if not isinstance(value, list) or len(value) != n or not all(isinstance(v, int | float) for v in value):
        raise CadError(f"must be a list of {n} numbers", where)
    return [float(v) for v in value]


def _pose(position: list[float], angles: list[float], quaternion: list[float] | None) -> NDArray[np.float64]:
    """4 x 4 from a position and fixed-axis x-y-z angles (rad), or a quaternion [w, x, y, z]."""
    out = np.eye(4)
    if quaternion is not None:
        from roboasm.types import Pose

        out[:3, :3] = Pose(position=(0.0, 0.0, 0.0), quaternion=tuple(quaternion)).matrix()[:3, :3]
    else:
        for axis, angle in zip(range(3), angles, strict=True):
            out[:3, :3] = _turn(axis, angle) @ out[:3, :3]
    out[:3, 3] = position
    return out


def _turn(axis: int, angle: float) -> NDArray[np.float64]:
    """The right-handed turn by ``angle`` about axis ``axis`` (0, 1, 2: x, y, z)."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3  # cyclic: y-z about x, z-x about y, x-y about z
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def _load(file: Path) -> Any:
    import trimesh

    try:
        mesh: Any = trimesh.load(file, force="mesh")
    except Exception as exc:  # trimesh raises many types on bad files
        raise CadError(f"not a readable mesh: {exc}", str(file)) from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise CadError("holds no triangles", str(file), f"a mesh file: {', '.join(MESH_SUFFIXES)}")
    mesh.merge_vertices()
    return mesh


def _unit_mm(poses: Path, meshes: list[Any], entries: list[_Entry], warnings: list[str]) -> float:
    """Millimetres per unit of the files: declared, else inferred from the assembly's size."""
    declared = _declared_unit(poses)
    if declared is not None:
        return _UNITS_MM[declared]
    corners = np.concatenate(
        [m.bounds @ e[2][:3, :3].T + e[2][:3, 3] for m, e in zip(meshes, entries, strict=True)]
    )
    size = float(np.linalg.norm(corners.max(axis=0) - corners.min(axis=0)))
    unit = min(_UNITS_MM, key=lambda u: abs(math.log(max(size, 1e-12) * _UNITS_MM[u] / _TYPICAL_SIZE_MM)))
    warnings.append(
        f"{poses.name}: no 'units'; taken as {unit} "
        f"(the assembly is then {size * _UNITS_MM[unit]:.0f} mm across)"
    )
    return _UNITS_MM[unit]


def _declared_unit(poses: Path) -> str | None:
    if poses.name != _POSES:
        return None
    data = yaml.safe_load(poses.read_text(encoding="utf-8")) or {}
    unit = data.get("units") if isinstance(data, dict) else None
    if unit is not None and unit not in _UNITS_MM:
        raise CadError(f"units {unit!r} is not a known length unit", str(poses), valid_names(_UNITS_MM))
    return None if unit is None else str(unit)


def _unit_name(to_mm: float) -> str:
    return next(u for u, f in _UNITS_MM.items() if f == to_mm)


def _solid(mesh: Any, to_mm: float) -> tuple[Any, list[Any]]:
    """A closed mesh's solid and fitted cylinders (mm, its own frame)."""
    from roboasm.design.mesh_solids import mesh_cylinders, solid_from_mesh

    vertices = np.asarray(mesh.vertices, dtype=np.float64) * to_mm
    faces = np.asarray(mesh.faces, dtype=np.int64)
    return solid_from_mesh(vertices, faces), mesh_cylinders(vertices, faces)


def _part(
    design: str, entry: _Entry, mesh: Any, to_mm: float, solid: tuple[Any, list[Any] | None]
) -> RawPart:
    name, file, pose = entry
    shape, cylinders = solid
    placement = pose.copy()
    placement[:3, 3] *= to_mm * 1e-3
    return RawPart(
        name,
        file.stem,
        f"/{design}/{name}",
        None,
        placement,
        shape,
        _geometry(mesh, to_mm, placement),
        cylinders=cylinders,
    )


def _geometry(mesh: Any, to_mm: float, placement: NDArray[np.float64]) -> RawGeometry:
    """Root-frame mass properties (m, m^3) from the mesh (the centroid where it is open)."""
    from roboasm.boxes import moved

    scale = to_mm * 1e-3
    com = (mesh.center_mass if mesh.is_watertight else mesh.centroid) * scale
    lo, hi = moved(mesh.bounds[0] * scale, mesh.bounds[1] * scale, placement)
    return RawGeometry(abs(float(mesh.volume)) * scale**3, (placement @ np.append(com, 1.0))[:3], lo, hi)
