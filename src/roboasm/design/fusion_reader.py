"""Read a Fusion 360 Gallery *assembly* JSON file into a :class:`RawAssembly`.

Format: the Assembly Dataset of AutodeskAILab/Fusion360GalleryDataset (``docs/assembly.md``; sample
parser ``tools/assembly_graph/assembly_graph.py``). Every key is treated as optional: files drift.

* Lengths are cm (the format has no unit key; an optional ``units``/``length_unit``, top level or
  in ``properties``, may name mm, cm, m or in); density is kg/cm^3; we return metres, kg/m^3.
* An occurrence ``transform`` (``origin``, ``x_axis``, ``y_axis``, ``z_axis``: the columns of a
  4x4) places it in its *parent occurrence*; placements compose down ``tree`` as parent @ child.
* Body data (``physical_properties``, ``bounding_box``, the ``<uuid>.obj`` mesh) belongs to a body
  uuid shared by every occurrence, so it is in the component frame and is moved by the placement.
  Real exports often carry ``physical_properties`` on the *occurrence* only (its centre of mass in
  the root frame, volume cm^3, density kg/cm^3, mass kg): they stand in for a body that has none,
  where the occurrence has that one body and no sub-occurrences (else they are the sum of more).
  The bodies' numbers and solids: :mod:`roboasm.design.fusion_props`.
* A body's ``.step`` file beside the JSON is its B-rep, else a closed ``.obj`` mesh its solid
  (:mod:`roboasm.design.fusion_bodies`): with one for every part, contacts, holes, fits, meshes
  and the derived sequence come from the geometry exactly as for a STEP assembly. Where some body
  has neither, none is used (one warning names the bodies without).
* Joints, as-built joints, contacts and holes: :mod:`roboasm.design.fusion_relations`, given the reader.
"""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.design.fusion_props import BodyGeometry
from roboasm.design.fusion_relations import read_contacts, read_holes, read_joints
from roboasm.design.raw import RawAssembly, RawNode, RawPart
from roboasm.errors import CadError, valid_names

__all__ = ["read_fusion"]

_Vec = NDArray[np.float64]
_Box = tuple[_Vec, _Vec]
_Props = tuple[float | None, _Vec | None, _Box | None]
_At = tuple[str, str | None, _Vec]  # parent path, enclosing node path, parent frame
_Owner = tuple[str | None, str | None, bool, _Vec]  # parent node, label, split, placement
_UNITS = {"mm": 0.001, "cm": 0.01, "m": 1.0, "in": 0.0254}
_SHAPE_KEYS = ("tree", "root", "occurrences", "components", "bodies")
_NOUNS = {"occurrences": "occurrence", "components": "component", "bodies": "body"}


def read_fusion(path: Path) -> RawAssembly:
    """Read a Fusion 360 Gallery assembly JSON file; lengths in metres, in the root frame.

    Raises :class:`CadError` (one line naming the file and the bad key or reference) for a
    missing file, malformed JSON, a file that is not an assembly, a structurally wrong value,
    a broken reference, an unknown length unit, or an assembly without parts.
    """
    path = Path(path)
    return _Reader(path, _load(path)).read()


def _load(path: Path) -> dict[str, Any]:
    """Parse the JSON file and check it has the shape of an assembly."""
    where = str(path)
    if not path.is_file():
        raise CadError("file not found", where=where)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        what = f"malformed JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}"
        raise CadError(what, where=where) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CadError(f"cannot read file: {exc}", where=where) from None
    if not isinstance(data, dict) or not any(k in data for k in _SHAPE_KEYS):
        what = f"not a Fusion 360 Gallery assembly JSON (none of {', '.join(_SHAPE_KEYS)})"
        raise CadError(what, where=where)
    return data


def _text(value: Any) -> str | None:
    """A non-empty string (integers accepted, e.g. part numbers), else None; also ``_Reader.text``."""
    if isinstance(value, bool) or not isinstance(value, str | int):
        return None
    return str(value).strip() or None


class _Reader:
    """Reading state: the file's tables and the parts, nodes and warnings built so far."""

    def __init__(self, path: Path, data: dict[str, Any]) -> None:
        self.where, self.folder, self.data, self.scale = str(path), path.parent, data, 1.0
        self.props = self.obj(data.get("properties"), "properties")
        self.unit = self.length_unit()
        self.scale = _UNITS[self.unit]
        self.occurrences, self.components, self.bodies = (
            self.obj(data.get(k), k) for k in ("occurrences", "components", "bodies")
        )
        self.parts: list[RawPart] = []
        self.nodes: list[RawNode] = []
        self.warnings: list[str] = []
        self.index: dict[tuple[str | None, str], str] = {}  # (occurrence, body) -> part path
        self.by_body: dict[str, list[RawPart]] = {}  # body -> its part instances
        self.first: dict[str, str] = {}  # occurrence -> its first part path (or a descendant's)
        self.seen: set[str] = set()
        self.paths: set[str] = set()
        self.geometry = BodyGeometry(self, self.folder)

    def read(self) -> RawAssembly:
        """Build the RawAssembly."""
        root = self.add_root()
        tree, key = self.tree()
        self.walk(tree, key, (root, None, np.eye(4)))
        if missing := len(set(self.occurrences) - self.seen):
            self.warnings.append(f"{missing} occurrence(s) hidden or not in 'tree' were skipped")
        if not self.parts:
            raise self.fail("assembly has no parts", "no occurrence or root component has a body")
        self.parts = self.all_or_no_shapes()
        return RawAssembly(
            name=_text(self.props.get("name")) or Path(self.where).stem,
            file=self.where,
            format="fusion360-gallery",
            length_unit=self.unit,
            parts=self.parts,
            nodes=self.nodes,
            joints=read_joints(self),
            contacts=read_contacts(self),
            holes=read_holes(self),
            warnings=self.warnings,
        )

    def all_or_no_shapes(self) -> list[RawPart]:
        """The parts, with their B-rep only if every one has it (geometry is compared between
        all parts: contacts, disassembly); else a warning naming the bodies without a file."""
        shapes = self.geometry.shapes
        missing = sorted({b for b, shape in shapes.items() if shape is None})
        if not missing or len(missing) == len(shapes):
            return self.parts
        names = ", ".join(missing[:3]) + (f" and {len(missing) - 3} more" if len(missing) > 3 else "")
        self.warnings.append(
            f"bodies {names} have neither a .step file nor a closed .obj mesh beside the JSON: "
            "no part's solid is used (no contacts, holes or sequence from geometry)"
        )
        return [replace(p, shape=None, cylinders=None) for p in self.parts]

    def length_unit(self) -> str:
        """Unit of the JSON lengths: an optional units key, else cm (the dataset's)."""
        for holder, prefix in ((self.data, ""), (self.props, "properties.")):
            for name in ("units", "length_unit"):
                if holder.get(name) is not None:
                    unit = str(holder[name]).strip().lower()
                    if unit not in _UNITS:
                        what = f"{prefix}{name} {holder[name]!r} is not a known length unit"
                        raise self.fail(what, valid_names(_UNITS))
                    return unit
        return "cm"

    def add_root(self) -> str:
        """Add the bodies of the root component; return the root path ``/<root name>``."""
        root = self.obj(self.data.get("root"), "root")
        comp_id = root.get("component")
        if comp_id is None:  # drift: find the component the dataset names "root"
            names = {k: c.get("name") for k, c in self.components.items() if isinstance(c, dict)}
            comp_id = next((k for k, name in names.items() if name == "root"), None)
        comp = self.component(comp_id, "root.component")
        path = "/" + (_segment(comp.get("name")) or "Root")
        self.paths.add(path)
        bodies = self.body_ids(root, comp, "root.bodies")
        self.add_parts(None, path, {}, bodies, (None, None, True, np.eye(4)))
        return path

    def tree(self) -> tuple[dict[str, Any], str]:
        """Top level of the occurrence tree and its key path (flat fallback if absent)."""
        tree = self.obj(self.data.get("tree"), "tree")
        if "root" in tree:
            return self.obj(tree["root"], "tree.root"), "tree.root"
        if tree or not self.occurrences:
            return tree, "tree"
        self.warnings.append("no 'tree': every occurrence placed directly under the root")
        return dict.fromkeys(self.occurrences), "occurrences"

    def walk(self, tree: dict[str, Any], key: str, at: _At) -> None:
        """Add the occurrences of one tree level, and below."""
        for occ_id, sub in tree.items():
            occ = self.occurrence(occ_id, key)
            if occ.get("is_visible") is not False:  # a hidden occurrence hides its sub-tree
                self.seen.add(occ_id)
                self.visit(occ_id, occ, self.obj(sub, f"{key}.{occ_id}"), f"{key}.{occ_id}", at)

    def visit(self, occ_id: str, occ: dict[str, Any], children: dict[str, Any], key: str, at: _At) -> None:
        """Add one occurrence: a node if it has children, a part per visible body, then below."""
        parent, node, frame = at
        okey = f"occurrences.{occ_id}"
        comp = self.component(occ.get("component"), f"{okey}.component")
        segment = _segment(occ.get("name")) or _segment(comp.get("name")) or occ_id
        path = self.unique(f"{parent}/{segment}")
        placement = frame @ self.transform(occ.get("transform"), f"{okey}.transform")
        label, owner = _label(occ.get("name")), path if children else node
        if children:
            self.nodes.append(RawNode(label or segment, path, node, placement))
        bodies = self.body_ids(occ, comp, f"{okey}.bodies")
        self.add_parts(occ_id, path, comp, bodies, (owner, label, bool(children), placement))
        self.walk(children, key, (path, owner, placement))
        for child in children:
            if child in self.first:
                self.first.setdefault(occ_id, self.first[child])

    def body_ids(self, holder: dict[str, Any], comp: dict[str, Any], key: str) -> list[str]:
        """Visible body uuids of an occurrence (or root): own ``bodies``, else the component's."""
        own = holder.get("bodies")
        ids = self.ids(own if own is not None else comp.get("bodies"), key)
        flags = own if isinstance(own, dict) else {}
        hidden = {b for b in ids if self.obj(flags.get(b), f"{key}.{b}").get("is_visible") is False}
        for body_id in ids:
            self.body(body_id, key)  # a CadError if the reference is broken
        return [b for b in ids if b not in hidden]

    def add_parts(
        self, occ_id: str | None, path: str, comp: dict[str, Any], body_ids: list[str], owner: _Owner
    ) -> None:
        """One RawPart per body; ``split`` (or several bodies) adds ``/<body name>`` to the path."""
        parent, label, split, placement = owner
        comp_name = _text(comp.get("name")) or _text(comp.get("part_number") or comp.get("number"))
        for i, body_id in enumerate(body_ids):
            body = self.body(body_id, "bodies")
            body_name = _segment(body.get("name")) or f"Body{i + 1}"
            name, product = label or comp_name or body_name, comp_name or body_name
            if len(body_ids) > 1:
                name, product = _with_body(name, body_name), _with_body(product, body_name)
            suffixed = len(body_ids) > 1 or split  # else the occurrence's (reserved) path
            part_path = self.unique(f"{path}/{body_name}") if suffixed else path
            # an occurrence's own properties are its one body's when it has no sub-occurrences
            single = occ_id is not None and len(body_ids) == 1 and not split
            own = self.occurrence_props(occ_id) if occ_id is not None and single else {}
            okey = f"occurrences.{occ_id}.physical_properties"
            shape, cylinders = self.geometry.shape(body, body_id) or (None, None)
            geometry, material, density = self.geometry.of(
                body, body_id, (placement, shape), part_path, (own, okey)
            )
            part = RawPart(
                name, product, part_path, parent, placement, shape, geometry, material, density, cylinders
            )
            self.parts.append(part)
            self.by_body.setdefault(body_id, []).append(part)
            self.index[(occ_id, body_id)] = part_path
            if occ_id is not None:
                self.first.setdefault(occ_id, part_path)

    def occurrence_props(self, occ_id: str) -> dict[str, Any]:
        """An occurrence's ``physical_properties`` ({} if it has none)."""
        key = f"occurrences.{occ_id}.physical_properties"
        return self.obj(self.occurrence(occ_id, "occurrences").get("physical_properties"), key)

    def occurrence(self, occ_id: Any, key: str) -> dict[str, Any]:
        """The occurrence ``occ_id``; a CadError naming ``key`` if there is none."""
        return self.row(self.occurrences, "occurrences", occ_id, key)

    def component(self, comp_id: Any, key: str) -> dict[str, Any]:
        """The component ``comp_id`` ({} if None); a CadError naming ``key`` if unknown."""
        return {} if comp_id is None else self.row(self.components, "components", comp_id, key)

    def body(self, body_id: str, key: str) -> dict[str, Any]:
        """The body ``body_id`` ({} if the file has no body table at all)."""
        return self.row(self.bodies, "bodies", body_id, key) if self.bodies else {}

    def row(self, rows: dict[str, Any], table: str, ref: Any, key: str) -> dict[str, Any]:
        """Entry ``ref`` of the file's uuid table ``table`` (``rows``); a CadError naming ``key``."""
        if not isinstance(ref, str) or ref not in rows:
            what = f"{key} refers to unknown {_NOUNS[table]} {ref!r}"
            raise self.fail(what, valid_names(rows))
        return self.obj(rows[ref], f"{table}.{ref}")

    def transform(self, value: Any, key: str) -> _Vec:
        """4x4 (metres) from a Fusion coordinate system: axes and origin are its columns."""
        frame, matrix = self.obj(value, key), np.eye(4)
        for col, name in enumerate(("x_axis", "y_axis", "z_axis", "origin")):
            if frame.get(name) is not None:
                matrix[:3, col] = self.vec(frame[name], f"{key}.{name}")
        matrix[:3, 3] *= self.scale
        return matrix

    def unique(self, path: str) -> str:
        """``path``, suffixed ``#2``, ``#3``... if already taken."""
        candidate, n = path, 1
        while candidate in self.paths:
            n += 1
            candidate = f"{path}#{n}"
        self.paths.add(candidate)
        return candidate

    text = staticmethod(_text)  # for the relation builders

    def fail(self, what: str, hint: str | None = None) -> CadError:
        """A CadError about this file, to raise."""
        return CadError(what, where=self.where, hint=hint)

    def obj(self, value: Any, key: str) -> dict[str, Any]:
        """``value`` as a JSON object ({} for null/absent); anything else is a CadError."""
        if value is not None and not isinstance(value, dict):
            raise self.fail(f"{key} must be an object, not {_json_type(value)}")
        return value or {}

    def array(self, value: Any, key: str, noun: str = "an array") -> list[Any] | None:
        """``value`` as a JSON array (None for null/absent); anything else is a CadError."""
        if value is not None and not isinstance(value, list):
            raise self.fail(f"{key} must be {noun}, not {_json_type(value)}")
        return value

    def ids(self, value: Any, key: str) -> list[str]:
        """Uuids from a JSON array of strings or the keys of an object."""
        uuids = isinstance(value, dict | list) and all(isinstance(i, str) for i in value)
        if value is not None and not uuids:
            raise self.fail(f"{key} must be an array or object of uuids, not {_json_type(value)}")
        return list(value or ())

    def num(self, value: Any, key: str) -> float:
        """``value`` as a finite float; anything else is a CadError naming ``key``."""
        if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
            raise self.fail(f"{key} must be a number, not {_json_type(value)}")
        return float(value)

    def vec(self, value: Any, key: str, scale: float = 1.0) -> _Vec:
        """A point/vector ``{x, y, z}`` (or ``[x, y, z]``) times ``scale``."""
        if isinstance(value, dict):
            value = [value.get(c) for c in "xyz"]
        if not isinstance(value, list) or len(value) != 3:
            raise self.fail(f"{key} must be a point or vector with x, y, z")
        return np.array([self.num(v, f"{key}.{c}") * scale for v, c in zip(value, "xyz", strict=True)])

    def unit_vec(self, value: Any, key: str) -> _Vec:
        """A direction normalised to length 1; a zero vector is a CadError."""
        vector = self.vec(value, key)
        length = float(np.linalg.norm(vector))
        if length < 1e-12:
            raise self.fail(f"{key} is a zero vector")
        return vector / length


def _segment(value: Any) -> str | None:
    """A path segment: the text with '/' replaced by '-'."""
    text = _text(value)
    return None if text is None else text.replace("/", "-")


def _label(value: Any) -> str | None:
    """An occurrence name meaningful enough to name a part (not empty, not purely numeric)."""
    text = _text(value)
    return None if text is None or re.fullmatch(r"[\d\s:.#_-]*", text) else text


def _with_body(text: str, body: str) -> str:
    """``text`` qualified by a body name (unless it is that name)."""
    return text if text == body else f"{text} ({body})"


def _json_type(value: Any) -> str:
    """How a JSON value's type reads in a message."""
    names = {dict: "an object", list: "an array", str: "a string", bool: "a boolean"}
    return "null" if value is None else names.get(type(value), repr(value))
