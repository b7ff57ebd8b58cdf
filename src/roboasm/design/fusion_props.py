"""Mass properties and solids of the bodies of a Fusion 360 Gallery file, for its reader.

Where a body's numbers come from, in order: its own ``physical_properties`` and ``bounding_box``;
its occurrence's ``physical_properties`` (real exports often carry them there only, the centre of
mass in the root frame); its B-rep; its ``.obj`` mesh. Its solid: its ``.step`` file, else its
closed ``.obj`` mesh (:mod:`roboasm.design.fusion_bodies`). Lengths come in the file's unit (cm)
and go out in metres, densities in kg/m^3.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.boxes import moved
from roboasm.design.fusion_bodies import body_file, mesh_props, mesh_solid, read_body_step
from roboasm.design.fusion_relations import ReaderLike
from roboasm.design.raw import RawGeometry

__all__ = ["BodyGeometry"]

_Vec = NDArray[np.float64]
_Box = tuple[_Vec, _Vec]
_Props = tuple[float | None, _Vec | None, _Box | None]


class BodyGeometry:
    """The bodies' numbers and solids, read through the reader's value checks; each solid once."""

    def __init__(self, reader: ReaderLike, folder: Path) -> None:
        self.reader, self.folder = reader, folder
        self.shapes: dict[str, tuple[Any, list[Any] | None] | None] = {}  # body -> solid, cylinders

    def of(
        self,
        body: dict[str, Any],
        body_id: str,
        placed: tuple[_Vec, Any | None],
        path: str,
        occurrence: tuple[dict[str, Any], str],
    ) -> tuple[RawGeometry, str | None, float | None]:
        """Root-frame mass properties (m, m^3), material name and density (kg/m^3) of a body;
        ``placed``: its placement and B-rep (None without); ``occurrence``: its occurrence's
        ``physical_properties`` and their key (real exports often carry them there only, the
        centre of mass in the root frame), used where the body's own say nothing; then the B-rep,
        then the .obj mesh."""
        key = f"bodies.{body_id}"
        placement, shape = placed
        props = self.reader.obj(body.get("physical_properties"), f"{key}.physical_properties")
        volume, com, box = self.json_props(body, props, key)
        own, okey = occurrence
        if own and (volume is None or com is None):
            volume, com, box = _merge((volume, com, box), self.own_props(own, placement, okey))
            props = own | props  # its density and mass too, where the body has none
        if shape is not None and (volume is None or com is None or box is None):
            volume, com, box = _merge((volume, com, box), _shape_props(shape))
        if volume is None or com is None or box is None:
            volume, com, box = _merge((volume, com, box), self.mesh_props(body, body_id))
        found = {"volume": volume, "centre of mass": com, "bbox": box}
        if missing := [name for name, value in found.items() if value is None]:
            self.reader.warnings.append(f"{path}: no {', '.join(missing)} in JSON or .obj mesh; estimated")
        com = com if com is not None else (np.mean(box, axis=0) if box is not None else np.zeros(3))
        lo, hi = _box_to_root(placement, *(box or (com, com)))
        geometry = RawGeometry(volume or 0.0, (placement @ np.append(com, 1.0))[:3], lo, hi)
        return (geometry, *self.material(body, props, key))

    def material(
        self, body: dict[str, Any], props: dict[str, Any], key: str
    ) -> tuple[str | None, float | None]:
        """Material name and density (kg/m^3) of a body, if the JSON has them."""
        material = body.get("material")
        if not isinstance(material, str):
            material = self.reader.obj(material, f"{key}.material").get("name")
        density, mass, volume = props.get("density"), props.get("mass"), props.get("volume")
        if density is not None:
            density = self.reader.num(density, f"{key}.physical_properties.density") / self.reader.scale**3
        elif mass is not None and volume is not None and self.reader.num(volume, f"{key}.volume") > 0:
            density = self.reader.num(mass, f"{key}.mass") / (
                abs(self.reader.num(volume, f"{key}.volume")) * self.reader.scale**3
            )
        return self.reader.text(material), density

    def json_props(self, body: dict[str, Any], props: dict[str, Any], key: str) -> _Props:
        """Volume (m^3), centre of mass and bbox (m, body frame) carried by the JSON."""
        pkey = f"{key}.physical_properties"
        volume, com = props.get("volume"), props.get("center_of_mass")
        box = body.get("bounding_box", props.get("bounding_box"))
        return (
            None if volume is None else abs(self.reader.num(volume, f"{pkey}.volume")) * self.reader.scale**3,
            None if com is None else self.reader.vec(com, f"{pkey}.center_of_mass", self.reader.scale),
            None if box is None else self.box(box, f"{key}.bounding_box"),
        )

    def own_props(self, own: dict[str, Any], placement: _Vec, key: str) -> _Props:
        """Volume (m^3) and centre of mass (m, body frame) from an occurrence's properties, whose
        centre of mass is in the root frame (as the Fusion API gives an occurrence's)."""
        volume, com = own.get("volume"), own.get("center_of_mass")
        root = (
            None
            if com is None
            else self.reader.vec(com, "occurrence physical_properties.center_of_mass", self.reader.scale)
        )
        body = None if root is None else (np.linalg.inv(placement) @ np.append(root, 1.0))[:3]
        size = None if volume is None else abs(self.reader.num(volume, f"{key}.volume"))
        return (None if size is None else size * self.reader.scale**3, body, None)

    def box(self, value: Any, key: str) -> _Box:
        """A Fusion BoundingBox3D {min_point, max_point} in metres."""
        box = self.reader.obj(value, key)
        lo = self.reader.vec(box.get("min_point"), f"{key}.min_point", self.reader.scale)
        hi = self.reader.vec(box.get("max_point"), f"{key}.max_point", self.reader.scale)
        return np.minimum(lo, hi), np.maximum(lo, hi)

    def mesh_props(self, body: dict[str, Any], body_id: str) -> _Props:
        """Volume, centre of mass and bounds (m, body frame) of the .obj mesh beside the JSON."""
        file = body_file(self.folder, body, body_id, "obj")
        return (
            (None, None, None) if file is None else mesh_props(file, self.reader.scale, self.reader.warnings)
        )

    def shape(self, body: dict[str, Any], body_id: str) -> tuple[Any, list[Any] | None] | None:
        """The body's solid (mm, body frame) and, for one made from a mesh, its fitted cylinders:
        from its ``.step`` file beside the JSON, else its closed ``.obj`` mesh; read once for all
        its occurrences; None where there is neither."""
        if body_id not in self.shapes:
            step, obj = (body_file(self.folder, body, body_id, kind) for kind in ("step", "obj"))
            if step is not None:
                self.shapes[body_id] = read_body_step(step), None
            else:
                self.shapes[body_id] = None if obj is None else mesh_solid(obj, self.reader.scale)
        return self.shapes[body_id]


def _merge(first: _Props, second: _Props) -> _Props:
    """``first``'s values where present, ``second``'s elsewhere."""
    volume, com, box = first
    return second[0] if volume is None else volume, second[1] if com is None else com, box or second[2]


def _shape_props(shape: Any) -> _Props:
    """Volume (m^3), centre of mass and box (m) of a B-rep in its own frame."""
    from roboasm.design.geometry import shape_props

    g = shape_props(shape)
    return g.volume, g.center_of_mass, (g.bbox_min, g.bbox_max)


def _box_to_root(placement: _Vec, lo: _Vec, hi: _Vec) -> _Box:
    """Root-frame axis-aligned box around the eight transformed corners of a body-frame box."""
    return moved(lo, hi, placement)
