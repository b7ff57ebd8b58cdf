"""CAD -> assembly information: read, re-express in the base part's frame (turned by ``up``), infer, describe.

:func:`extract_design` is what ``roboasm extract`` calls. It takes a STEP file, a Fusion 360
Gallery ``assembly.json`` or a design folder; sidecars (``design.toml``, ``descriptions.yaml``,
``sequence.yaml``) are read from the folder the CAD file sits in when it has a ``design.toml``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from roboasm.boxes import moved
from roboasm.design.folder import (
    DescriptionEntry,
    DesignConfig,
    DesignFolder,
    load_descriptions,
    load_sequence,
)
from roboasm.design.geometry import to_mm
from roboasm.design.model import (
    Assembly,
    BoundingBox,
    Contact,
    Part,
    SourceInfo,
    SubAssembly,
)
from roboasm.design.raw import RawAssembly, RawGeometry, RawPart
from roboasm.design.relations import RelationsMixin, r3, rounded
from roboasm.design.sequence import PartIndex, steps_from_file, steps_from_removals
from roboasm.errors import CadError, DesignError
from roboasm.types import ASSEMBLY_FRAME, Pose, part_id

if TYPE_CHECKING:
    from roboasm.design.disassembly import Holdable

__all__ = ["ExtractResult", "extract_design", "read_cad", "upright"]


@dataclass(frozen=True)
class ExtractResult:
    """The assembly information and, where there is one, the design folder it belongs to."""

    assembly: Assembly
    folder: DesignFolder | None
    shapes: dict[str, Any]
    """Product key -> OCP shape in the product's frame (mm), for mesh export; empty for Fusion."""


def read_cad(path: Path) -> RawAssembly:
    """Read a STEP file, a Fusion 360 Gallery file (chosen by content, not by extension) or a mesh
    assembly (its poses file, or the folder holding it)."""
    from roboasm.design.mesh_reader import is_mesh_assembly, read_meshes

    if not path.exists():
        raise CadError("file not found", str(path))
    if is_mesh_assembly(path):
        return read_meshes(path)
    if path.is_dir():
        raise CadError(
            "is a folder without design.toml",
            str(path),
            "give a .step/.stp/.json file, a design folder or a mesh folder with poses.yaml",
        )
    head = path.read_bytes()[:64].lstrip()
    if head.startswith(b"ISO-10303-21"):
        from roboasm.design.step_reader import read_step

        return read_step(path)
    if head.startswith((b"{", b"[")) or path.suffix.lower() == ".json":
        from roboasm.design.fusion_reader import read_fusion

        return read_fusion(path)
    raise CadError(
        "neither a STEP file nor a Fusion 360 Gallery JSON file",
        str(path),
        "expected .step/.stp (ISO-10303-21) or assembly.json",
    )


def extract_design(
    source: Path, derive_sequence: bool = True, holdable: Holdable | None = None
) -> ExtractResult:
    """Extract the assembly information of ``source`` (CAD file or design folder); ``holdable`` (part
    index in file order, insertion direction, parts present) steers the derived sequence toward
    orders in which every part can be held as it goes in."""
    folder = _folder_of(source)
    config = folder.config() if folder else None
    cad = folder.cad_file() if folder and source.is_dir() else source
    raw = read_cad(cad)
    return _Builder(raw, folder, config, derive_sequence, holdable).build()


def _folder_of(source: Path) -> DesignFolder | None:
    from roboasm.design.mesh_reader import is_mesh_assembly

    if source.is_dir() and not (source / "design.toml").is_file() and is_mesh_assembly(source):
        return None
    if source.is_dir():
        if not (source / "design.toml").is_file():
            raise DesignError(
                "folder has no design.toml",
                str(source),
                "a design folder needs design.toml naming its CAD file",
            )
        return DesignFolder(source)
    return DesignFolder(source.parent) if (source.parent / "design.toml").is_file() else None


class _Builder(RelationsMixin):
    """Turns one :class:`RawAssembly` into an :class:`Assembly`."""

    def __init__(
        self,
        raw: RawAssembly,
        folder: DesignFolder | None,
        config: DesignConfig | None,
        derive: bool,
        holdable: Holdable | None = None,
    ) -> None:
        self.raw, self.folder, self.config, self.derive = raw, folder, config, derive
        self.holdable = holdable
        self.ids = [part_id(k + 1, max(2, len(str(len(raw.parts))))) for k in range(len(raw.parts))]
        self.index = PartIndex(self.ids, [p.name for p in raw.parts], [p.path for p in raw.parts])
        self.warnings = list(raw.warnings)
        self.descriptions = self._descriptions()
        self.cylinders = None

    def build(self) -> ExtractResult:
        raw = self.raw
        densities = [self._material(p)[1] for p in raw.parts]
        props = self._props(np.eye(4))
        base = self._base(props, densities)
        turn = upright(self.config.up if self.config else "+z")
        to_asm: NDArray[np.float64] = turn @ np.asarray(np.linalg.inv(raw.parts[base].placement), dtype=float)
        self.to_asm = to_asm
        shapes = self._placed_shapes(to_asm)
        self.cylinders = self._placed_cylinders(to_asm)
        props = self._props(to_asm, shapes)
        contacts = self._contacts(shapes)
        fits = self._fits(shapes, contacts)
        parts = [self._part(k, p, props[k], to_asm) for k, p in enumerate(raw.parts)]
        joints = self._joints(fits, to_asm)
        steps, derived = self._sequence(shapes, base, contacts, fits)
        subs = self._subassemblies(to_asm)
        assembly = Assembly(
            name=self.config.name if self.config else raw.name,
            source=SourceInfo(
                file=Path(raw.file).name, format=raw.format, length_unit_in_file=raw.length_unit
            ),
            base_part=self.ids[base],
            parts=parts,
            subassemblies=subs,
            contacts=[c for c, _ in contacts],
            joints=joints,
            holes=self._holes(shapes, fits, to_asm),
            frames=self._frames(parts, subs),
            sequence=steps,
            sequence_derived=derived,
            warnings=self.warnings,
        )
        return ExtractResult(assembly, self.folder, self._product_shapes())

    # --- descriptions and materials -------------------------------------------------------
    def _descriptions(self) -> dict[str, DescriptionEntry]:
        if self.folder and self.folder.descriptions.is_file():
            return load_descriptions(self.folder.descriptions)
        return {}

    def _entry(self, p: RawPart) -> DescriptionEntry | None:
        return self.descriptions.get(p.name) or self.descriptions.get(p.product)

    def _material(self, p: RawPart) -> tuple[str, float]:
        from roboasm.design.materials import DEFAULT_MATERIAL, density_of

        entry = self._entry(p)
        if entry and entry.material:
            return entry.material, density_of(
                entry.material, str(self.folder.descriptions if self.folder else "")
            )
        if p.density:
            return p.material or "unknown", p.density
        return DEFAULT_MATERIAL, density_of(DEFAULT_MATERIAL)

    # --- frames and geometry --------------------------------------------------------------
    def _base(self, props: list[RawGeometry], densities: list[float]) -> int:
        if self.config and self.config.base_part:
            where = str(self.folder.design_toml) if self.folder else "design.toml"
            return self.index.resolve(self.config.base_part, f"{where}: base_part")
        masses = [pr.volume * d for pr, d in zip(props, densities, strict=True)]
        return int(np.argmax(masses))

    def _placed_shapes(self, to_asm: NDArray[np.float64]) -> list[Any] | None:
        from roboasm.design.geometry import place

        if any(p.shape is None for p in self.raw.parts):
            return None
        return [place(p.shape, to_mm(to_asm @ p.placement)) for p in self.raw.parts]

    def _placed_cylinders(self, to_asm: NDArray[np.float64]) -> list[list[Any] | None] | None:
        from roboasm.design.mesh_solids import placed_cylinders

        if all(p.cylinders is None for p in self.raw.parts):
            return None
        return [placed_cylinders(p.cylinders, to_mm(to_asm @ p.placement)) for p in self.raw.parts]

    def _props(self, to_asm: NDArray[np.float64], shapes: list[Any] | None = None) -> list[RawGeometry]:
        from roboasm.design.geometry import shape_props

        if shapes is not None:
            return [shape_props(s) for s in shapes]
        return [self._raw_props(p, to_asm) for p in self.raw.parts]

    def _raw_props(self, p: RawPart, to_asm: NDArray[np.float64]) -> RawGeometry:
        if p.geometry is None:
            if p.shape is None:
                raise CadError(f"part {p.path!r} has neither geometry nor mass properties", self.raw.file)
            from roboasm.design.geometry import place, shape_props

            return shape_props(place(p.shape, to_mm(to_asm @ p.placement)))
        g = p.geometry
        lo, hi = moved(g.bbox_min, g.bbox_max, to_asm)
        com = (to_asm @ np.append(g.center_of_mass, 1.0))[:3]
        return RawGeometry(g.volume, com, lo, hi)

    def _part(self, k: int, p: RawPart, pr: RawGeometry, to_asm: NDArray[np.float64]) -> Part:
        entry = self._entry(p)
        material, density = self._material(p)
        parent = self._node_ids().get(p.parent) if p.parent else None
        return Part(
            id=self.ids[k],
            name=p.name,
            product=p.product,
            path=p.path,
            parent=parent,
            description=entry.description if entry else None,
            description_is_guess=entry.guess if entry else False,
            part_class=entry.part_class if entry else "part",
            material=material,
            density=density,
            volume=rounded(pr.volume, 15),
            mass=rounded(pr.volume * density, 9),
            bbox=BoundingBox(min=r3(pr.bbox_min), max=r3(pr.bbox_max)),
            center_of_mass=r3(pr.center_of_mass),
            pose=Pose.from_matrix(to_asm @ p.placement, frame=ASSEMBLY_FRAME).rounded(9),
            mesh=f"meshes/{_product_key(p.product)}.stl" if p.shape is not None else None,
        )

    # --- hierarchy, frames, sequence ------------------------------------------------------
    def _node_ids(self) -> dict[str, str]:
        return {n.path: f"asm_{k + 1:02d}" for k, n in enumerate(self.raw.nodes)}

    def _subassemblies(self, to_asm: NDArray[np.float64]) -> list[SubAssembly]:
        ids = self._node_ids()
        out = []
        for n in self.raw.nodes:
            children = [ids[c.path] for c in self.raw.nodes if c.parent == n.path]
            children += [self.ids[k] for k, p in enumerate(self.raw.parts) if p.parent == n.path]
            pose = Pose.from_matrix(to_asm @ n.placement, frame=ASSEMBLY_FRAME).rounded(9)
            out.append(
                SubAssembly(
                    id=ids[n.path],
                    name=n.name,
                    path=n.path,
                    parent=ids.get(n.parent or ""),
                    children=children,
                    pose=pose,
                )
            )
        return out

    def _sequence(
        self,
        shapes: list[Any] | None,
        base: int,
        contacts: Sequence[tuple[Contact, tuple[int, int]]],
        fits: Sequence[Any],
    ) -> tuple[list[Any], bool]:
        if self.folder and self.folder.sequence.is_file():
            spec = load_sequence(self.folder.sequence)
            return steps_from_file(spec, self.index, str(self.folder.sequence)), False
        if not self.derive:
            return [], False
        if shapes is None:
            self.warnings.append("no sequence: none given and no B-rep geometry to derive one by disassembly")
            return [], False
        from roboasm.design.disassembly import derive_removals

        pairs = [pair for _, pair in contacts]
        instances = [(_product_key(p.product), to_mm(self.to_asm @ p.placement)) for p in self.raw.parts]
        removals, stuck = derive_removals(shapes, pairs, fits, base, instances, holdable=self.holdable)
        if stuck:
            names = ", ".join(f"{self.ids[i]} ({self.raw.parts[i].name})" for i in stuck)
            self.warnings.append(f"no collision-free single-part disassembly found; stuck parts: {names}")
            return [], False
        return steps_from_removals(base, removals, {frozenset(p) for p in pairs}, fits, self.ids), True

    def _product_shapes(self) -> dict[str, Any]:
        return {_product_key(p.product): p.shape for p in self.raw.parts if p.shape is not None}


def _product_key(product: str) -> str:
    """A safe, readable file stem for a product name."""
    key = "".join(c.lower() if c.isalnum() else "_" for c in product).strip("_")
    return "_".join(filter(None, key.split("_"))) or "part"


def upright(up: str) -> NDArray[np.float64]:
    """The 4 x 4 turn that brings the base part's axis ``up`` (``+x`` ... ``-z``) to +z: a quarter or
    half turn about a horizontal axis, so the base part's x or y stays horizontal."""
    sign, axis = (1.0 if up[0] == "+" else -1.0), "xyz".index(up[1])
    out = np.eye(4)
    if axis == 2:
        out[:3, :3] = np.diag([1.0, sign, sign])  # -z up: a half turn about x
    else:
        src = np.zeros(3)
        src[axis] = sign
        hinge = np.cross(src, [0.0, 0.0, 1.0])
        hinge /= np.linalg.norm(hinge)
        # a quarter turn about the hinge maps src to +z (Rodrigues with sin = 1, cos = 0)
        k = np.array([[0, -hinge[2], hinge[1]], [hinge[2], 0, -hinge[0]], [-hinge[1], hinge[0], 0]])
        out[:3, :3] = np.eye(3) + k + k @ k
    return out
