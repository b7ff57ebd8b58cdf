"""What a CAD reader hands to extraction: parts, hierarchy and joints in the file's own frame.

Readers (STEP, Fusion 360 Gallery) produce a :class:`RawAssembly`; :mod:`roboasm.design.extract`
turns it into the :class:`~roboasm.design.model.Assembly` a model reads (ids, assembly frame,
contacts, joints, sequence, descriptions). Lengths here are already metres: the readers convert.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from roboasm.design.geometry import CylindricalFace

__all__ = ["RawAssembly", "RawContact", "RawGeometry", "RawHole", "RawJoint", "RawNode", "RawPart"]


@dataclass(frozen=True)
class RawGeometry:
    """Mass properties of one part in the file's root frame (m, m^3)."""

    volume: float
    center_of_mass: NDArray[np.float64]
    bbox_min: NDArray[np.float64]
    bbox_max: NDArray[np.float64]


@dataclass(frozen=True)
class RawPart:
    """One part instance as read.

    ``placement`` is the 4x4 transform of the part's own frame in the root frame (metres).
    ``shape`` is an OCP ``TopoDS_Shape`` of the part in its *own* frame in millimetres, or None
    where the file carries no B-rep (then ``geometry`` must be given). ``cylinders`` (own frame,
    mm), where given, stand for the shape's cylindrical faces: a shape built from a mesh has only
    flat facets, and its cylinders are fitted to the mesh.
    """

    name: str
    product: str
    path: str
    parent: str | None
    placement: NDArray[np.float64]
    shape: Any | None = None
    geometry: RawGeometry | None = None
    material: str | None = None
    density: float | None = None
    cylinders: list[CylindricalFace] | None = None


@dataclass(frozen=True)
class RawNode:
    """A sub-assembly node: ``placement`` in the root frame (m); ``parent`` is a node path."""

    name: str
    path: str
    parent: str | None
    placement: NDArray[np.float64]


@dataclass(frozen=True)
class RawJoint:
    """A joint stored in the file, between two part paths; axis and origin in the root frame."""

    name: str
    kind: str
    a: str
    b: str
    axis: NDArray[np.float64] | None = None
    origin: NDArray[np.float64] | None = None


@dataclass(frozen=True)
class RawContact:
    """A contact stored in the file, between two part paths."""

    a: str
    b: str
    location: NDArray[np.float64] | None = None


@dataclass(frozen=True)
class RawHole:
    """A hole feature stored in the file: part path, size (m), origin and direction in the root frame."""

    part: str
    diameter: float
    depth: float | None
    origin: NDArray[np.float64]
    direction: NDArray[np.float64]
    kind: str


@dataclass(frozen=True)
class RawAssembly:
    """Everything a reader found, before ids, frames and inference."""

    name: str
    file: str
    format: str
    length_unit: str
    parts: list[RawPart]
    nodes: list[RawNode] = field(default_factory=list)
    joints: list[RawJoint] = field(default_factory=list)
    contacts: list[RawContact] | None = None
    holes: list[RawHole] | None = None
    warnings: list[str] = field(default_factory=list)
