"""The assembly-information model: what a language model reads about a design.

Versioned (:data:`SCHEMA_VERSION`), exported as JSON Schema by ``roboasm schema``. All lengths
are metres, masses kilograms, volumes cubic metres; every pose and point is in the ``assembly``
frame, which moves with the base part (its own frame turned by design.toml's up), unless a field
says otherwise.
"""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from roboasm.errors import DesignError, read_json
from roboasm.types import ASSEMBLY_FRAME, PartId, Pose, Vec3

__all__ = [
    "SCHEMA_VERSION",
    "THREADED_CLASSES",
    "Assembly",
    "BoundingBox",
    "Contact",
    "ContactKind",
    "Frame",
    "Hole",
    "Joint",
    "JointKind",
    "Part",
    "SequenceStep",
    "SourceInfo",
    "SubAssembly",
    "assembly_json_schema",
    "load_assembly",
]

SCHEMA_VERSION: Literal["1.0"] = "1.0"
THREADED_CLASSES = frozenset({"nut", "screw"})
"""Part classes that are run down a thread onto their host rather than pushed home."""


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class BoundingBox(_Model):
    """Axis-aligned box in the assembly frame (m)."""

    min: Vec3
    max: Vec3

    @property
    def size(self) -> Vec3:
        """Extents along x, y, z (m)."""
        return (self.max[0] - self.min[0], self.max[1] - self.min[1], self.max[2] - self.min[2])

    @property
    def center(self) -> Vec3:
        """Centre of the box (m)."""
        return tuple((a + b) / 2 for a, b in zip(self.min, self.max, strict=True))  # type: ignore[return-value]


class Part(_Model):
    """One part instance of the assembly."""

    id: PartId
    name: str = Field(description="CAD-derived name (the paper's DLD): instance or product name.")
    product: str = Field(description="Name of the CAD product this is an instance of.")
    path: str = Field(description="Path of the instance in the CAD tree, e.g. '/Truck/Wheel-1'.")
    parent: str | None = Field(default=None, description="Id of the sub-assembly holding it.")
    description: str | None = Field(default=None, description="General language description (GLD).")
    description_is_guess: bool = Field(default=False, description="True if nobody confirmed it.")
    part_class: str = Field(default="part", description="Class, e.g. bolt, nut, wheel, bearing.")
    material: str = "unknown"
    density: float = Field(gt=0, description="kg/m^3")
    volume: float = Field(ge=0, description="m^3")
    mass: float = Field(ge=0, description="kg")
    bbox: BoundingBox
    center_of_mass: Vec3
    pose: Pose = Field(description="Design pose of the part's own frame in the assembly frame.")
    mesh: str | None = Field(default=None, description="Mesh file (m, part frame), design-relative.")
    collision: list[str] = Field(default_factory=list, description="Convex collision pieces.")


class SubAssembly(_Model):
    """A node of the CAD hierarchy that groups parts or other sub-assemblies."""

    id: str = Field(pattern=r"^asm_\d{2,}$")
    name: str
    path: str
    parent: str | None = None
    children: list[str] = Field(description="Ids of parts and sub-assemblies directly inside.")
    pose: Pose


class ContactKind(StrEnum):
    """Whether two parts touch (faces within tolerance) or overlap in volume."""

    TOUCHING = "touching"
    INTERPENETRATING = "interpenetrating"


class Contact(_Model):
    """Two parts within the contact tolerance of each other."""

    a: PartId
    b: PartId
    kind: ContactKind
    distance: float = Field(ge=0, description="Minimum distance between the parts (m).")
    location: Vec3 = Field(description="Approximate contact point (m).")
    overlap_volume: float = Field(default=0.0, ge=0, description="Shared volume (m^3).")


class JointKind(StrEnum):
    """Kinematic relation between two parts (the Fusion 360 joint types)."""

    RIGID = "rigid"
    REVOLUTE = "revolute"
    SLIDER = "slider"
    CYLINDRICAL = "cylindrical"
    PIN_SLOT = "pin_slot"
    PLANAR = "planar"
    BALL = "ball"


class Joint(_Model):
    """A joint between two parts; for inferred cylindrical joints ``a`` is the pin, ``b`` the bore."""

    id: str
    kind: JointKind
    a: PartId
    b: PartId
    axis: Vec3 | None = Field(default=None, description="Unit axis in the assembly frame.")
    origin: Vec3 | None = Field(default=None, description="A point on the axis (m).")
    clearance: float | None = Field(default=None, ge=0, description="Radial clearance (m).")
    source: Literal["inferred", "cad"] = "cad"
    name: str | None = None


class Hole(_Model):
    """A round hole in a part: where a pin, bolt or axle can go."""

    part: PartId
    diameter: float = Field(gt=0, description="m")
    depth: float | None = Field(default=None, ge=0, description="m")
    origin: Vec3 = Field(description="Centre of the hole's entry or of its bore axis (m).")
    direction: Vec3 = Field(description="Unit direction of the hole's axis.")
    kind: str = Field(default="bore", description="CAD hole type, or 'bore' where inferred.")
    filled_by: PartId | None = Field(default=None, description="Part sitting in it, if any.")
    source: Literal["inferred", "cad"] = "inferred"


class Frame(_Model):
    """A named origin frame shared by parts (sub-assembly origins, joint origins, coincident ones)."""

    name: str
    pose: Pose
    parts: list[PartId] = Field(default_factory=list)


class SequenceStep(_Model):
    """One assembly step: ``part`` goes onto or into ``host`` along ``direction``."""

    index: int = Field(ge=1)
    part: PartId
    host: PartId | None = Field(default=None, description="None for the base part.")
    relation: Literal["base", "onto", "into", "against"] = "onto"
    direction: Vec3 | None = Field(default=None, description="Unit insertion direction.")
    precedes: list[PartId] = Field(
        default_factory=list,
        description="Parts that, once in place, stand in this part's insertion path (found by the "
        "disassembly's sweeps): it must be assembled before them.",
    )


class SourceInfo(_Model):
    """Where the assembly information came from."""

    file: str
    format: Literal["step", "fusion360-gallery", "mesh"]
    length_unit_in_file: str


class Assembly(_Model):
    """The assembly information of one design."""

    schema_version: Literal["1.0"] = SCHEMA_VERSION
    name: str
    frame: str = ASSEMBLY_FRAME
    units: dict[str, str] = Field(default_factory=lambda: {"length": "m", "mass": "kg"})
    source: SourceInfo
    base_part: PartId
    parts: list[Part] = Field(min_length=1)
    subassemblies: list[SubAssembly] = Field(default_factory=list)
    contacts: list[Contact] = Field(default_factory=list)
    joints: list[Joint] = Field(default_factory=list)
    holes: list[Hole] = Field(default_factory=list)
    frames: list[Frame] = Field(default_factory=list)
    sequence: list[SequenceStep] = Field(default_factory=list)
    sequence_derived: bool = Field(default=False, description="True if found by disassembly.")
    warnings: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _references_exist(self) -> Assembly:
        ids = {p.id for p in self.parts}
        if len(ids) != len(self.parts):
            raise ValueError("part ids must be unique")
        refs = [("base_part", self.base_part)]
        refs += [(f"contacts[{i}]", x) for i, c in enumerate(self.contacts) for x in (c.a, c.b)]
        refs += [(f"joints[{i}]", x) for i, j in enumerate(self.joints) for x in (j.a, j.b)]
        refs += [(f"sequence[{i}]", s.part) for i, s in enumerate(self.sequence)]
        refs += [(f"holes[{i}]", h.part) for i, h in enumerate(self.holes)]
        for where, ref in refs:
            if ref not in ids:
                raise ValueError(f"{where} refers to unknown part {ref!r}")
        return self

    def part(self, pid: str) -> Part:
        """Return the part with id ``pid``."""
        for p in self.parts:
            if p.id == pid:
                return p
        raise KeyError(pid)

    def to_json(self) -> str:
        """Serialise with stable key order and a trailing newline."""
        return json.dumps(self.model_dump(mode="json"), indent=2) + "\n"


def assembly_json_schema() -> dict[str, Any]:
    """Return the JSON Schema of :class:`Assembly`."""
    schema = Assembly.model_json_schema()
    schema["$id"] = f"https://roboasm.dev/schema/assembly-{SCHEMA_VERSION}.json"
    return schema


def load_assembly(path: Path) -> Assembly:
    """Read and validate an ``assembly.json``; errors name the path of the bad field."""
    data = read_json(path, DesignError)
    try:
        return Assembly.model_validate(data)
    except ValidationError as exc:
        raise DesignError(_first_error(exc), str(path)) from None


def _first_error(exc: ValidationError) -> str:
    err = exc.errors()[0]
    where = ".".join(str(p) for p in err["loc"]) or "<root>"
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"field {where}: {err['msg']}{more}"
