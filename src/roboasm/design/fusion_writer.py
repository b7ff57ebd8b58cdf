"""Write an assembly as a Fusion 360 Gallery export: ``assembly.json`` and one file per body.

The structure is the dataset's as real exports have it (``docs/assembly.md`` of
AutodeskAILab/Fusion360GalleryDataset): one component and one body per product, one occurrence
per part instance under ``tree.root``, lengths in cm, transforms as coordinate systems, and the
physical properties on the *occurrence* only (centre of mass in the root frame, area cm^2, volume
cm^3, density kg/cm^3, mass kg), as the public belt clamp example carries them. Each body's
``<uuid>.step`` is written in centimetres, and its ``<uuid>.obj`` (where asked) in the dataset's
cm, both in the body's own frame. Used by tests and benchmarks
to put any STEP-read design through the Fusion path.
"""

from __future__ import annotations

import json
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.raw import RawAssembly, RawPart

__all__ = ["write_fusion"]

_CM_PER_M = 100.0
_MM_PER_CM = 10.0
_STEEL_KG_PER_CM3 = 7.85e-3
"""Density written where a part has none: the design's default material (steel, 7850 kg/m^3)."""


def write_fusion(raw: RawAssembly, folder: Path, *, files: Sequence[str] = ("step",)) -> Path:
    """Write ``raw`` (read from STEP: every part has its shape) into ``folder`` as a Gallery
    export, with the body files named in ``files`` (``step``, ``obj``). Returns the
    ``assembly.json`` path."""
    folder.mkdir(parents=True, exist_ok=True)
    products = {p.product: p for p in raw.parts}
    body = {name: _uuid(raw.name, "body", name) for name in products}
    comp = {name: _uuid(raw.name, "component", name) for name in products}
    root = _uuid(raw.name, "component", "root")
    occurrences = {_uuid(raw.name, "occurrence", p.path): p for p in raw.parts}
    for name, part in products.items():
        if "step" in files:
            _write_step(part.shape, folder / f"{body[name]}.step")
        if "obj" in files:
            _write_obj(part.shape, name, folder / f"{body[name]}.obj")
    data = {
        "tree": {"root": {occ: {} for occ in occurrences}},
        "root": {"component": root, "bodies": {}},
        "occurrences": {
            occ: _occurrence(p, comp[p.product], body[p.product]) for occ, p in occurrences.items()
        },
        "components": {root: {"name": raw.name, "type": "Component", "part_number": raw.name, "bodies": []}}
        | {
            comp[n]: {"name": n, "type": "Component", "part_number": n, "bodies": [body[n]]} for n in products
        },
        "bodies": {body[n]: _body(body[n]) for n in products},
        "joints": {},
        "as_built_joints": {},
        "contacts": [],
        "holes": [],
        "properties": {"name": raw.name},
    }
    path = folder / "assembly.json"
    path.write_text(json.dumps(data, indent=1), encoding="utf-8")
    return path


def _uuid(design: str, kind: str, name: str) -> str:
    """A stable uuid for one entity, so a design always writes the same file."""
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"roboasm:{design}:{kind}:{name}"))


def _occurrence(part: RawPart, comp: str, body: str) -> dict[str, Any]:
    return {
        "bodies": {body: {"is_visible": True}},
        "component": comp,
        "is_grounded": False,
        "is_visible": True,
        "name": part.name,
        "physical_properties": _properties(part),
        "transform": _coordinate_system(part.placement),
        "type": "Occurrence",
    }


def _body(body: str) -> dict[str, Any]:
    files = {kind: f"{body}.{kind}" for kind in ("step", "obj", "smt", "png")}
    return {"name": "Body1", "type": "BRepBody", "material": {"name": "Steel"}} | files


def _properties(part: RawPart) -> dict[str, Any]:
    """Root-frame mass properties in Fusion's units, from the part's shape."""
    from roboasm.design.geometry import place, shape_props, to_mm

    placed = shape_props(place(part.shape, to_mm(part.placement)))
    volume = placed.volume * _CM_PER_M**3
    density = part.density * 1e-6 if part.density else _STEEL_KG_PER_CM3
    return {
        "center_of_mass": _point(placed.center_of_mass * _CM_PER_M),
        "volume": volume,
        "density": density,
        "mass": volume * density,
    }


def _coordinate_system(m: NDArray[np.float64]) -> dict[str, Any]:
    axes = {name: _point(m[:3, k]) for k, name in enumerate(("x_axis", "y_axis", "z_axis"))}
    return {"origin": _point(m[:3, 3] * _CM_PER_M)} | axes


def _point(v: NDArray[np.float64]) -> dict[str, float]:
    return {c: float(x) for c, x in zip("xyz", v, strict=True)}


def _write_obj(shape: Any, key: str, path: Path) -> None:
    """One body's triangulation as OBJ in centimetres (the dataset's unit), no unit in the file."""
    import trimesh

    from roboasm.design.meshes import triangulate

    mesh = triangulate(shape, key)
    trimesh.Trimesh(mesh.vertices / _MM_PER_CM, mesh.faces, process=False).export(path)


def _write_step(shape: Any, path: Path) -> None:
    """One body's solid as STEP in centimetres (Fusion's unit)."""
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_StepModelType, STEPControl_Writer

    from roboasm.design.step_reader import quiet_occt

    quiet_occt()
    Interface_Static.SetCVal_s("write.step.unit", "CM")
    writer = STEPControl_Writer()
    writer.Transfer(shape, STEPControl_StepModelType.STEPControl_AsIs)
    status = writer.Write(str(path))
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    if status != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise OSError(f"could not write STEP file {path}")
