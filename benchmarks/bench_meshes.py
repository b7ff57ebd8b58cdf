"""Time visual meshing + convex decomposition per shape, and the cached second call; then the
``fast`` profile on the parts of the generated designs, the old one (CoACD with ``FAST_SEARCH``)
against the new one (cut along the part's features).

Run: ``.venv/bin/python benchmarks/bench_meshes.py [--old-limit S | --no-old]``. The first table
(``fine`` profile): one row per shape with triangles of the visual mesh, collision pieces, the first
call (mesh + hull or CoACD) and the second call (re-mesh and hash only), then all shapes in one
folder. The second table: one row per distinct part of GENERATORS (seeds 0-3) and write_synthetic
(10, 50, 100 parts): seconds, pieces, points on hole axes inside a piece (of all such points), and
the pieces' total volume over the part's (CoACD's pieces may overlap: an upper bound of the union).
The old profile runs in a child process killed after ``--old-limit`` seconds (default 30).
"""

from __future__ import annotations

import argparse
import hashlib
import math
import multiprocessing
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakePrism
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt, gp_Vec

from roboasm.design import meshes
from roboasm.design.meshes import MeshFiles, export_meshes
from roboasm.design.pieces import Mesh, features, volume


def cut(a: Any, b: Any) -> Any:
    """Boolean difference a - b."""
    return BRepAlgoAPI_Cut(a, b).Shape()


def cylinder(r: float, h: float, z: float = 0.0) -> Any:
    """Cylinder of radius r, height h along z, base at height z (mm)."""
    return BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, z), gp_Dir(0, 0, 1)), r, h).Shape()


def hex_nut() -> Any:
    """M6-like nut: 11 mm across flats, 6.5 mm high, 6.8 mm bore."""
    polygon = BRepBuilderAPI_MakePolygon()
    for k in range(6):
        a = math.pi / 3 * k
        polygon.Add(gp_Pnt(6.35 * math.cos(a), 6.35 * math.sin(a), 0.0))
    polygon.Close()
    face = BRepBuilderAPI_MakeFace(polygon.Wire()).Face()
    return cut(BRepPrimAPI_MakePrism(face, gp_Vec(0, 0, 6.5)).Shape(), cylinder(3.4, 6.5))


def wheel() -> Any:
    """52 x 32 mm skateboard-like wheel: 22 mm bearing seats, 14 mm through bore."""
    body = cut(cylinder(26.0, 32.0), cylinder(7.0, 32.0))
    return cut(cut(body, cylinder(11.0, 7.0)), cylinder(11.0, 7.0, 25.0))


def bracket() -> Any:
    """An L bracket, 40 x 30 x 30 mm, 5 mm thick."""
    block = BRepPrimAPI_MakeBox(40.0, 30.0, 30.0).Shape()
    return cut(block, BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 5), gp_Pnt(40, 25, 30)).Shape())


SHAPES: dict[str, Callable[[], Any]] = {
    "box_20x10x5": lambda: BRepPrimAPI_MakeBox(20.0, 10.0, 5.0).Shape(),
    "pin_d8x30": lambda: cylinder(4.0, 30.0),
    "ring_608": lambda: cut(cylinder(11.0, 7.0), cylinder(4.0, 7.0)),
    "hex_nut_m6": hex_nut,
    "bracket_l": bracket,
    "wheel_52": wheel,
}


def timed(shapes: dict[str, Any], folder: Path) -> tuple[float, dict[str, MeshFiles]]:
    """Milliseconds taken by one export_meshes call, and its result."""
    start = time.perf_counter()
    files = export_meshes(shapes, folder)
    return (time.perf_counter() - start) * 1e3, files


def triangles(path: Path) -> int:
    """Triangle count of a binary STL from its size."""
    return (path.stat().st_size - 84) // 50


def fine_table() -> None:
    """Print the per-shape table and the all-shapes figures (``fine`` profile)."""
    shapes = {key: make() for key, make in SHAPES.items()}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        warm_up, _ = timed({"warm_up": shapes["box_20x10x5"]}, root / "warm_up")
        print(f"first call in the process (imports mujoco, coacd): {warm_up:.0f} ms")
        print(f"{'shape':<14}{'tris':>7}{'pieces':>8}{'first ms':>10}{'cached ms':>11}")
        for key, shape in shapes.items():
            first, files = timed({key: shape}, root / key)
            second, _ = timed({key: shape}, root / key)
            tris = triangles(root / key / files[key].mesh)
            pieces = len(files[key].collision)
            print(f"{key:<14}{tris:>7}{pieces:>8}{first:>10.0f}{second:>11.1f}")
        first, files = timed(shapes, root / "all")
        second, _ = timed(shapes, root / "all")
        total = sum(len(f.collision) for f in files.values())
        print(f"{'all together':<14}{'':>7}{total:>8}{first:>10.0f}{second:>11.1f}")


def generated_parts(root: Path) -> Iterator[tuple[str, Any, Mesh]]:
    """(label, shape, visual mesh in mm) of each distinct part of the generated designs."""
    from roboasm.design.generators import GENERATORS
    from roboasm.design.step_reader import read_step
    from roboasm.design.synthetic import write_synthetic

    paths = []
    for kind, write in sorted(GENERATORS.items()):
        for seed in range(4):
            write(root / f"{kind}_{seed}.step", seed)
            paths.append((f"{kind}/{seed}", root / f"{kind}_{seed}.step"))
    for n in (10, 50, 100):
        write_synthetic(root / f"synthetic_{n}.step", n, 0)
        paths.append((f"synthetic/{n}", root / f"synthetic_{n}.step"))
    seen: set[str] = set()
    for design, path in paths:
        for part in read_step(path).parts:
            mesh = meshes.triangulate(part.shape, "part")
            digest = hashlib.sha256(meshes._stl_bytes(mesh, 1.0)).hexdigest()
            if digest not in seen:
                seen.add(digest)
                yield f"{design} {part.product}", part.shape, mesh


def _old_child(mesh: Mesh, queue: Any) -> None:
    start = time.perf_counter()
    params = meshes._params(0, 0.05) | meshes.FAST_SEARCH
    pieces = meshes._collision_pieces(mesh, params)[1]
    queue.put((time.perf_counter() - start, pieces))


def old_fast(mesh: Mesh, limit: float) -> tuple[float, list[Mesh]] | None:
    """(seconds, pieces) of the old fast profile, or None if it took longer than ``limit``."""
    context = multiprocessing.get_context("spawn")  # CoACD ran in this process: no fork after OpenMP
    queue = context.Queue()
    child = context.Process(target=_old_child, args=(mesh, queue))
    child.start()
    try:
        seconds, pieces = queue.get(timeout=limit)
    except Exception:  # queue.Empty: still decomposing
        child.kill()
        return None
    finally:
        child.join()
    return seconds, pieces


def new_fast(shape: Any, mesh: Mesh) -> tuple[float, list[Mesh]]:
    """(seconds, pieces) of the fast profile as it is now."""
    start = time.perf_counter()
    _, pieces = meshes._cut(mesh, shape, meshes._params(0, 0.05) | meshes._FAST)
    return time.perf_counter() - start, pieces


def figures(pieces: list[Mesh], axes: np.ndarray, mesh: Mesh) -> str:
    """Pieces, hole-axis points inside a piece, total volume ratio."""
    inside = np.zeros(len(axes), dtype=bool)
    for piece in pieces:
        a, b, c = (piece.vertices[piece.faces[:, i]] for i in range(3))
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        offsets = axes @ n.T - np.einsum("ij,ij->i", n, a)
        inside |= np.all(offsets < -1e-6, axis=1)
    ratio = sum(volume(p) for p in pieces) / volume(mesh)
    return f"{len(pieces):>7}{f'{int(inside.sum())}/{len(axes)}':>9}{ratio:>7.3f}"


def generated_table(old_limit: float | None) -> None:
    """Old and new fast profile on every distinct part of the generated designs."""
    head = f"{'s':>8}{'pieces':>7}{'axis in':>9}{'vol':>7}"
    print(f"\n{'part':<58}{'tris':>6} | old fast{head[8:]} | new fast{head[8:]}")
    print(f"{'':<58}{'':>6} | {head[1:]} | {head[1:]}")
    worst = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for label, shape, mesh in generated_parts(Path(tmp)):
            axes = features(shape, mesh).axes
            old = old_fast(mesh, old_limit) if old_limit else None
            if old is None:
                old_text = f"{'> ' + str(int(old_limit)) if old_limit else 'skipped':>8}{'':>23}"
            else:
                old_text = f"{old[0]:>8.2f}{figures(old[1], axes, mesh)}"
            seconds, pieces = new_fast(shape, mesh)
            worst = max(worst, seconds)
            new_text = f"{seconds:>8.2f}{figures(pieces, axes, mesh)}"
            print(f"{label[:58]:<58}{len(mesh.faces):>6} |{old_text} |{new_text}", flush=True)
    print(f"worst part, new fast profile: {worst:.2f} s")


def main() -> None:
    """Print both tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old-limit", type=float, default=30.0, help="seconds per part for the old profile")
    parser.add_argument("--no-old", action="store_true", help="skip the old fast profile")
    args = parser.parse_args()
    fine_table()
    generated_table(None if args.no_old else args.old_limit)


if __name__ == "__main__":
    main()
