"""The geometry files a Fusion 360 Gallery body has beside its JSON: ``.step`` B-rep, ``.obj`` mesh.

The dataset names each file after the body's uuid; a body's ``step`` / ``obj`` key, where present,
gives the file name. Geometry is in the body's component frame and the occurrence transforms place
it, as for the JSON's body data (the dataset's own graph tool applies the composed occurrence
transform to each body file). A ``.step`` file declares its own length unit, and OCCT reads it in
millimetres. An ``.obj`` has no unit: the JSON's (cm) applies. A body with no ``.step`` file but a
closed ``.obj`` mesh gets a solid made from the mesh.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.errors import CadError

__all__ = ["MeshProps", "body_file", "body_files", "mesh_props", "mesh_solid", "read_body_step"]

_Vec = NDArray[np.float64]
MeshProps = tuple[float | None, _Vec | None, tuple[_Vec, _Vec] | None]
"""Volume (m^3), centre of mass and box (m, body frame); None where the file gives nothing."""


def body_file(folder: Path, body: dict[str, Any], body_id: str, kind: str) -> Path | None:
    """The body's ``kind`` file (``step`` or ``obj``) beside the JSON, if it is there: the name the
    body's ``kind`` key gives, else ``<uuid>.<kind>``."""
    name = body.get(kind)
    file = folder / (name if isinstance(name, str) and name.strip() else f"{body_id}.{kind}")
    return file if file.is_file() else None


def body_files(json_file: Path) -> list[Path]:
    """Every ``.step`` and ``.obj`` body file a Gallery JSON (already read once) has beside it."""
    import json

    bodies = json.loads(json_file.read_text(encoding="utf-8")).get("bodies") or {}
    found = (body_file(json_file.parent, b, k, kind) for k, b in bodies.items() for kind in ("step", "obj"))
    return [f for f in found if f is not None]


def read_body_step(file: Path) -> Any:
    """The solids of one body's STEP file as one OCP shape in millimetres, in the body's frame.

    Raises :class:`CadError` naming the file for one OCCT cannot read or one without a solid.
    """
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    from roboasm.design.step_reader import quiet_occt

    quiet_occt()
    reader = STEPControl_Reader()
    if reader.ReadFile(str(file)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise CadError("body file is not a readable STEP file", str(file), "expected ISO-10303-21 content")
    reader.TransferRoots()
    shape = reader.OneShape()
    if shape.IsNull() or not TopExp_Explorer(shape, TopAbs_SOLID).More():
        raise CadError("body STEP file holds no solid", str(file), "export the body as a solid")
    return shape


def mesh_solid(file: Path, scale: float) -> tuple[Any, list[Any]] | None:
    """A body's ``.obj`` mesh (lengths ``scale`` metres each) made a solid in millimetres, with the
    cylinders fitted to its facets (:mod:`roboasm.design.mesh_solids`); None where the mesh is
    not closed (the dataset's meshes are not guaranteed to be) or not readable."""
    import trimesh

    from roboasm.design.mesh_solids import mesh_cylinders, solid_from_mesh

    try:
        mesh: Any = trimesh.load(file, force="mesh")
    except Exception:  # trimesh raises many types on bad files; mesh_props says so
        return None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        return None
    mesh.merge_vertices()
    if not mesh.is_watertight:
        return None
    vertices = np.asarray(mesh.vertices, dtype=np.float64) * scale * 1e3
    faces = np.asarray(mesh.faces, dtype=np.int64)
    return solid_from_mesh(vertices, faces), mesh_cylinders(vertices, faces)


def mesh_props(file: Path, scale: float, warnings: list[str]) -> MeshProps:
    """Volume, centre of mass and bounds (m, body frame) of a body's ``.obj`` mesh, whose lengths
    are in the JSON's unit (``scale`` metres each); an unreadable or open mesh is a warning."""
    import trimesh

    try:
        mesh: Any = trimesh.load(file, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types on bad files
        mesh = exc
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        warnings.append(f"{file.name}: no readable triangle mesh ({mesh})")
        return None, None, None
    if not mesh.is_watertight:
        warnings.append(f"{file.name}: mesh not closed; volume and centre approximate")
    com = mesh.center_mass if mesh.is_watertight else mesh.centroid
    lo, hi, com_m = (np.asarray(v, dtype=np.float64) * scale for v in (*mesh.bounds, com))
    return abs(float(mesh.volume)) * scale**3, com_m, (lo, hi)
