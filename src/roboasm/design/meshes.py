"""Per-part visual meshes and convex collision pieces, computed once and cached in a design folder.

Shapes are OCP B-reps in each product's own frame in millimetres; files are binary STL in metres
in that frame: ``meshes/<key>.stl`` (visual) and ``collision/<key>_NN.stl`` (convex pieces for
MuJoCo, which collides every mesh geom as its convex hull: the hull itself for a convex part,
else the hulls of a decomposition). Two collision profiles: ``fine`` (CoACD with its defaults, the
bundled examples) and ``fast`` (cut along the part's own holes and faces, see
:mod:`roboasm.design.pieces`: milliseconds per part, holes kept open; CoACD only for a part with a
hole whose axis is not an axis of its frame). ``collision/manifest.json`` records per key the
SHA-256 of the visual mesh bytes, the decomposition parameters and the outputs: an unchanged key
with its files present is not decomposed again, and files of dropped keys are removed.
Deterministic throughout (serial meshing of a fresh copy, sorted welding, seeded CoACD); hulls come
from MuJoCo's own qhull, and files are rewritten only when their bytes change.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.pieces import CUT_VERSION, Mesh, convex_hull, cut_pieces, features, volume
from roboasm.errors import CadError

__all__ = [
    "ANGULAR_DEFLECTION",
    "COLLISION_DIR",
    "CONVEX_TOLERANCE",
    "MANIFEST_NAME",
    "MAX_CONVEX_HULLS",
    "MAX_CUT_PIECES",
    "MESH_DIR",
    "MeshFiles",
    "export_meshes",
    "triangulate",
]

_log = logging.getLogger(__name__)

MESH_DIR = "meshes"
COLLISION_DIR = "collision"
MANIFEST_NAME = "manifest.json"
_MANIFEST_FORMAT = 1

ANGULAR_DEFLECTION = 0.3
"""Max angle (rad) between adjacent facet normals: at least ~21 segments on any circle."""

# Linear (chordal) deflection: 0.2 % of the bounding-box diagonal, clamped to 0.01-0.1 mm.
_RELATIVE_DEFLECTION = 0.002
_DEFLECTION_RANGE_MM = (0.01, 0.1)

CONVEX_TOLERANCE = 0.01
"""A part whose hull volume exceeds its mesh volume by at most this fraction counts as convex."""

MAX_CONVEX_HULLS = 32
"""Cap on CoACD pieces per part (bearings and nuts need 9-11, a wheel with seats hits it):
MuJoCo's narrow phase runs per overlapping piece pair, so the cap bounds the cost of a contact.
The ``fast`` profile halves its pieces around holes only while the part stays within it."""

MAX_CUT_PIECES = 160
"""Cap on the ``fast`` profile's pieces per part, above :data:`MAX_CONVEX_HULLS`: the cut pieces are
small boxes, so a contact overlaps only the few near it (MuJoCo tests the geom pairs whose bounding
boxes overlap). A base plate with 51 stations needs 148 to keep every hole open; with all 100 parts
of that design assembled on it, ``mj_collision`` then takes about 1.3-1.4x as long as with the plate
as one hull (3.5 ms, 4,000 contacts), and no longer with the parts off the plate. Past the cap,
neighbours merge regardless."""

_SCALE = 0.001
_WELD_GRID_MM = 1e-6
_KEY = re.compile(r"\w[\w.-]*")
_OWNED = re.compile(rf"({MESH_DIR}|{COLLISION_DIR})/\w[\w.-]*\.stl")
_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
_STL_HEADER = b"roboasm binary STL, metres".ljust(80, b" ")


@dataclass(frozen=True)
class MeshFiles:
    """Files of one product, relative to the design folder (metres, product frame)."""

    mesh: str
    collision: list[str]
    reused: bool = False
    """True if the convex pieces were still valid and the decomposition was skipped."""


_Mesh = Mesh  # indexed triangle mesh: (n, 3) vertices and (m, 3) outward-wound faces


FAST_SEARCH = {"mcts_iterations": 30, "mcts_max_depth": 2, "mcts_nodes": 10, "resolution": 500}
"""CoACD search settings of the ``fast`` collision profile, for a part the cutting cannot open (a
hole off the frame axes): about 5x faster than CoACD's defaults, which ``fine`` uses."""


def export_meshes(
    shapes: Mapping[str, Any],
    folder: Path,
    *,
    seed: int = 0,
    threshold: float = 0.05,
    profile: str = "fine",
) -> dict[str, MeshFiles]:
    """Write visual meshes and convex collision pieces of ``shapes`` (mm) into ``folder`` (m).

    ``shapes`` maps a product key (a safe file stem) to an OCP ``TopoDS_Shape``. ``seed`` and
    ``threshold`` (CoACD concavity, relative to the part size) go to the decomposition;
    ``profile`` ``fast`` cuts along the part's features (:mod:`roboasm.design.pieces`, CoACD with
    :data:`FAST_SEARCH` only where that cannot open a hole), ``fine`` runs CoACD with its defaults.
    Raises ``ValueError`` for an unsafe key and :class:`CadError` for a shape without faces.
    """
    folder = Path(folder)
    params = _params(seed, threshold) | (_FAST if profile == "fast" else {})
    old = _read_manifest(folder)
    entries = {key: _export_one(key, shapes[key], folder, params, old.get(key)) for key in shapes}
    _remove_stale(folder, old, entries)
    manifest = {"format": _MANIFEST_FORMAT, "parts": dict(sorted(entries.items()))}
    text = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
    _write_if_changed(folder / COLLISION_DIR / MANIFEST_NAME, text.encode())
    return {
        key: MeshFiles(e["mesh"], list(e["collision"]), reused=e is old.get(key))
        for key, e in entries.items()
    }


_FAST = FAST_SEARCH | {"cut": CUT_VERSION, "max_cut_pieces": MAX_CUT_PIECES}


def _params(seed: int, threshold: float) -> dict[str, Any]:
    """Everything besides the visual mesh that decides the collision pieces."""
    return {
        "coacd": version("coacd"),
        "seed": int(seed),
        "threshold": float(threshold),
        "max_convex_hull": MAX_CONVEX_HULLS,
        "convex_tolerance": CONVEX_TOLERANCE,
    }


def _export_one(
    key: str, shape: Any, folder: Path, params: dict[str, Any], old: dict[str, Any] | None
) -> dict[str, Any]:
    """Mesh one product; decompose it unless the manifest entry ``old`` is still valid."""
    if not _KEY.fullmatch(key):
        raise ValueError(f"product key {key!r} is not a safe file stem")
    mesh = triangulate(shape, key)
    data = _stl_bytes(mesh, _SCALE)
    mesh_rel = f"{MESH_DIR}/{key}.stl"
    _write_if_changed(folder / mesh_rel, data)
    digest = hashlib.sha256(data).hexdigest()
    if old is not None and _is_current(old, digest, params, folder):
        _log.debug("%s: collision pieces unchanged, decomposition skipped", key)
        return old
    convex, pieces = _cut(mesh, shape, params) if "cut" in params else _collision_pieces(mesh, params)
    rels = [f"{COLLISION_DIR}/{key}_{i:02d}.stl" for i in range(len(pieces))]
    for rel, piece in zip(rels, pieces, strict=True):
        _write_if_changed(folder / rel, _stl_bytes(piece, _SCALE))
    _log.info("%s: %d collision piece(s)", key, len(pieces))
    return {
        "mesh_sha256": digest,
        "params": params,
        "mesh": mesh_rel,
        "convex": convex,
        "collision": rels,
    }


def _is_current(old: dict[str, Any], digest: str, params: dict[str, Any], folder: Path) -> bool:
    """True if ``old`` was made from the same mesh and parameters and its files all exist."""
    files = _listed_files(old)
    return (
        old.get("mesh_sha256") == digest
        and old.get("params") == params
        and bool(files)
        and all(_OWNED.fullmatch(f) for f in files)
        and all((folder / f).is_file() for f in files)
    )


def _listed_files(entry: Mapping[str, Any]) -> list[str]:
    """The mesh and collision paths a manifest entry lists (ignoring malformed values)."""
    pieces = entry.get("collision")
    listed = [entry.get("mesh"), *(pieces if isinstance(pieces, list) else [])]
    return [f for f in listed if isinstance(f, str)]


def triangulate(shape: Any, key: str) -> _Mesh:
    """Closed, outward-wound triangle mesh (mm) of ``shape``, with welded vertices."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Copy
    from OCP.BRepMesh import BRepMesh_IncrementalMesh

    # Mesh a geometry-only copy: an existing triangulation on the caller's shape would be reused
    # by BRepMesh, making the result depend on history. Serial meshing for reproducibility.
    fresh = BRepBuilderAPI_Copy(shape, True, False).Shape()
    BRepMesh_IncrementalMesh(fresh, _linear_deflection(fresh), False, ANGULAR_DEFLECTION, False)
    chunks = _face_triangles(fresh)
    if not chunks:
        raise CadError("the shape has no faces to mesh", where=key)
    offsets = np.cumsum([0] + [len(v) for v, _ in chunks[:-1]])
    points = np.concatenate([v for v, _ in chunks])
    faces = np.concatenate([f + o for (_, f), o in zip(chunks, offsets, strict=True)])
    return _weld(points, faces)


def _linear_deflection(shape: Any) -> float:
    """Chordal deflection (mm) scaled to the part: fine on small parts, bounded on big ones."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    if box.IsVoid():  # nothing to mesh: the caller reports the missing faces
        return _DEFLECTION_RANGE_MM[1]
    lo, hi = box.CornerMin(), box.CornerMax()
    diagonal = float(np.linalg.norm([hi.X() - lo.X(), hi.Y() - lo.Y(), hi.Z() - lo.Z()]))
    return float(np.clip(_RELATIVE_DEFLECTION * diagonal, *_DEFLECTION_RANGE_MM))


def _face_triangles(shape: Any) -> list[tuple[NDArray[np.float64], NDArray[np.int64]]]:
    """Per face: its nodes in the shape frame and its 0-based triangles, outward wound."""
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    chunks = []
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(face, loc)
        if tri is not None and tri.NbTriangles() > 0:
            chunk = _poly_arrays(tri, loc.Transformation())
            flip = face.Orientation() == TopAbs_REVERSED
            chunks.append((chunk[0], chunk[1][:, ::-1] if flip else chunk[1]))
        explorer.Next()
    return chunks


def _poly_arrays(tri: Any, trsf: Any) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Nodes (transformed by ``trsf``) and 0-based triangles of a ``Poly_Triangulation``."""
    nodes = [tri.Node(i).Transformed(trsf) for i in range(1, tri.NbNodes() + 1)]
    points = np.array([(p.X(), p.Y(), p.Z()) for p in nodes], dtype=np.float64)
    faces = [tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)]
    return points, np.array(faces, dtype=np.int64).reshape(-1, 3) - 1


def _weld(points: NDArray[np.float64], faces: NDArray[np.int64]) -> _Mesh:
    """Merge coincident nodes (faces share their edge nodes) and drop degenerate triangles."""
    grid = np.round(points / _WELD_GRID_MM).astype(np.int64)
    _, first, inverse = np.unique(grid, axis=0, return_index=True, return_inverse=True)
    welded = inverse.reshape(-1)[faces]
    keep = np.all(np.diff(np.sort(welded, axis=1), axis=1) > 0, axis=1)
    return _Mesh(points[first], welded[keep])


_volume = volume
_convex_hull = convex_hull


def _cut(mesh: _Mesh, shape: Any, params: dict[str, Any]) -> tuple[bool, list[_Mesh]]:
    """(convex?, pieces in mm) of the ``fast`` profile: cut along the part's features, or CoACD
    (:func:`_collision_pieces`) if a hole's axis is not a frame axis."""
    feats = features(shape, mesh)
    if not feats.aligned:
        _log.info("a hole off the frame axes: CoACD instead of cutting")
        return _collision_pieces(mesh, params)
    pieces = cut_pieces(mesh, feats, params["max_cut_pieces"], params["max_convex_hull"])
    if not pieces:
        raise CadError("convex decomposition produced no solid piece")
    return len(pieces) == 1, pieces


def _collision_pieces(mesh: _Mesh, params: dict[str, Any]) -> tuple[bool, list[_Mesh]]:
    """Return (convex?, hull pieces in mm): the mesh's hull if convex, else CoACD's pieces."""
    hull = _convex_hull(mesh.vertices)
    if hull is not None and _volume(hull) <= (1.0 + CONVEX_TOLERANCE) * _volume(mesh):
        return True, [hull]
    pieces = [_convex_hull(v) for v in _decompose(mesh, params)]
    kept = [p for p in pieces if p is not None]
    if len(kept) < len(pieces):
        _log.warning("dropped %d degenerate (flat) collision piece(s)", len(pieces) - len(kept))
    if not kept:
        raise CadError("convex decomposition produced no solid piece")
    return False, kept


def _decompose(mesh: _Mesh, params: dict[str, Any]) -> list[NDArray[np.float64]]:
    """Vertices of each CoACD piece (same units as ``mesh``)."""
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(mesh.vertices, mesh.faces.astype(np.int32)),
        threshold=params["threshold"],
        max_convex_hull=params["max_convex_hull"],
        seed=params["seed"],
        **{k: params[k] for k in FAST_SEARCH if k in params},
    )
    return [np.asarray(vertices, dtype=np.float64) for vertices, _ in parts]


def _stl_bytes(mesh: _Mesh, scale: float) -> bytes:
    """Binary STL of ``mesh`` scaled by ``scale``: fixed header, float32, unit normals."""
    tri = mesh.vertices[mesh.faces] * scale
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    records = np.zeros(len(tri), dtype=_STL_RECORD)
    records["normal"] = np.divide(normals, lengths, out=np.zeros_like(normals), where=lengths > 0)
    records["vertices"] = tri
    count = np.array([len(tri)], dtype="<u4").tobytes()
    return _STL_HEADER + count + records.tobytes()


def _write_if_changed(path: Path, data: bytes) -> None:
    """Write ``data`` atomically unless the file already holds exactly these bytes."""
    if path.is_file() and path.read_bytes() == data:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _read_manifest(folder: Path) -> dict[str, dict[str, Any]]:
    """Entries of the existing manifest, or none if it is missing, unreadable or outdated."""
    path = folder / COLLISION_DIR / MANIFEST_NAME
    if not path.is_file():
        return {}
    try:
        manifest = json.loads(path.read_text())
    except (OSError, ValueError):
        _log.warning("%s: unreadable manifest, recomputing all collision pieces", path)
        return {}
    current = isinstance(manifest, dict) and manifest.get("format") == _MANIFEST_FORMAT
    parts = manifest.get("parts") if current else None
    if not isinstance(parts, dict):
        return {}
    return {k: v for k, v in parts.items() if isinstance(v, dict)}


def _remove_stale(folder: Path, old: Mapping[str, dict[str, Any]], new: Mapping[str, dict[str, Any]]) -> None:
    """Delete files the old manifest lists and the new one does not (only our own files)."""
    keep = {f for entry in new.values() for f in _listed_files(entry)}
    for entry in old.values():
        for rel in _listed_files(entry):
            if rel not in keep and _OWNED.fullmatch(rel):
                (folder / rel).unlink(missing_ok=True)
