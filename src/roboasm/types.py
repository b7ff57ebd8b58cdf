"""The plain-data types that cross every boundary in roboasm.

Defined once, here, and used everywhere: the design readers produce them, the workcell
API accepts and returns them, the agents read and write them, the run store persists them.

* :class:`Pose` -- position in metres and a unit quaternion ``(w, x, y, z)`` in a named frame.
  It is the only pose form that a generated script or a language model ever sees; CAD-native
  millimetres exist only inside the readers. The ``assembly`` frame moves with the base part.
* :data:`PartId` -- the neutral id of one part *instance* (``part_07``). Two wheels are two
  instances with two ids. Names never serve as ids, so privacy aliases and the GLD/DLD
  experiment can hide or replace names without touching identity.
* :class:`Behavior` and :class:`Subtask` -- one step of a plan, identified by fields, never by
  parsing its prose description.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from enum import StrEnum
from typing import Annotated, Self

import numpy as np
from numpy.typing import NDArray
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    StringConstraints,
    model_validator,
)

__all__ = [
    "ASSEMBLY_FRAME",
    "TARGET_KINDS",
    "Behavior",
    "PartId",
    "Pose",
    "Subtask",
    "Target",
    "Vec3",
    "part_id",
]

ASSEMBLY_FRAME = "assembly"
"""Name of the frame that moves with the base part (its own frame turned by ``up``), in which design
poses are expressed."""

PART_ID_PATTERN = r"^part_\d{2,}$"
PartId = Annotated[str, StringConstraints(pattern=PART_ID_PATTERN)]
"""Neutral id of one part instance: ``part_`` followed by two or more digits."""

Vec3 = tuple[float, float, float]
"""A point or direction in metres (or a unit vector)."""

_QUAT_TOLERANCE = 1e-3


def part_id(index: int, width: int = 2) -> str:
    """Return the neutral id of the part with 1-based ``index`` (``part_id(7) == 'part_07'``)."""
    if index < 1:
        raise ValueError(f"part index must be >= 1, got {index}")
    return f"part_{index:0{width}d}"


class Pose(BaseModel):
    """A rigid transform: ``position`` in metres and ``quaternion`` (w, x, y, z) in ``frame``.

    The pose of X *in* frame F maps coordinates expressed in X to coordinates in F.
    Quaternions are normalised on construction; one further than 1e-3 from unit length is
    rejected, because it is almost certainly a unit or ordering mistake.
    """

    model_config = ConfigDict(frozen=True)

    position: Vec3 = Field(default=(0.0, 0.0, 0.0), description="x, y, z in metres.")
    quaternion: tuple[float, float, float, float] = Field(
        default=(1.0, 0.0, 0.0, 0.0), description="The rotation as a unit quaternion (w, x, y, z)."
    )
    frame: str = Field(default="world", description="The frame it is in: world, or a named frame.")

    @model_validator(mode="after")
    def _unit_quaternion(self) -> Self:
        norm = math.sqrt(sum(q * q for q in self.quaternion))
        if abs(norm - 1.0) > _QUAT_TOLERANCE:
            raise ValueError(f"quaternion (w, x, y, z) must have unit length, got norm {norm:.6f}")
        if norm != 1.0:
            object.__setattr__(self, "quaternion", tuple(q / norm for q in self.quaternion))
        return self

    @classmethod
    def identity(cls, frame: str = "world") -> Pose:
        """Return the identity pose in ``frame``."""
        return cls(frame=frame)

    @classmethod
    def from_matrix(
        cls, matrix: NDArray[np.float64] | Sequence[Sequence[float]], frame: str = "world"
    ) -> Pose:
        """Build a pose from a 4x4 homogeneous matrix whose translation is in metres."""
        m = np.asarray(matrix, dtype=float)
        if m.shape != (4, 4):
            raise ValueError(f"expected a 4x4 matrix, got shape {m.shape}")
        quat = _matrix_to_quaternion(m[:3, :3])
        return cls(position=_vec3(m[:3, 3]), quaternion=quat, frame=frame)

    @classmethod
    def from_axis_angle(cls, position: Vec3, axis: Vec3, angle: float, frame: str = "world") -> Pose:
        """Build a pose from a position and a rotation of ``angle`` radians about ``axis``."""
        a = np.asarray(axis, dtype=float)
        a = a / np.linalg.norm(a)
        s = math.sin(angle / 2.0)
        quat = (math.cos(angle / 2.0), a[0] * s, a[1] * s, a[2] * s)
        return cls(position=position, quaternion=quat, frame=frame)

    def rotation_matrix(self) -> NDArray[np.float64]:
        """Return the 3x3 rotation matrix of this pose."""
        w, x, y, z = self.quaternion
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )

    def matrix(self) -> NDArray[np.float64]:
        """Return the 4x4 homogeneous matrix of this pose (translation in metres)."""
        m = np.eye(4)
        m[:3, :3] = self.rotation_matrix()
        m[:3, 3] = self.position
        return m

    def compose(self, other: Pose) -> Pose:
        """Return ``self * other``: ``other`` is expressed in the frame this pose describes."""
        return Pose.from_matrix(self.matrix() @ other.matrix(), frame=self.frame)

    def inverse(self, frame: str = "world") -> Pose:
        """Return the inverse transform, labelled with ``frame``."""
        m = self.matrix()
        inv = np.eye(4)
        inv[:3, :3] = m[:3, :3].T
        inv[:3, 3] = -m[:3, :3].T @ m[:3, 3]
        return Pose.from_matrix(inv, frame=frame)

    def apply(self, point: Vec3) -> Vec3:
        """Map a point from this pose's local coordinates into its frame."""
        return _vec3(self.rotation_matrix() @ np.asarray(point, dtype=float) + self.position)

    def rotate(self, vector: Vec3) -> Vec3:
        """Rotate a direction vector from local coordinates into this pose's frame."""
        return _vec3(self.rotation_matrix() @ np.asarray(vector, dtype=float))

    def distance_to(self, other: Pose) -> tuple[float, float]:
        """Return (translation distance in m, rotation angle in rad) between two poses."""
        dp = float(np.linalg.norm(np.subtract(self.position, other.position)))
        dot = abs(float(np.dot(self.quaternion, other.quaternion)))
        return dp, 2.0 * math.acos(min(1.0, dot))

    def rounded(self, digits: int = 6) -> Pose:
        """Return a copy with components rounded, for stable text output."""
        return Pose(
            position=_vec3([round(v, digits) for v in self.position]),
            quaternion=_canonical([round(q, digits) for q in self.quaternion]),
            frame=self.frame,
        )


def _vec3(values: Sequence[float] | NDArray[np.float64]) -> Vec3:
    return (float(values[0]), float(values[1]), float(values[2]))


def _canonical(q: Sequence[float]) -> tuple[float, float, float, float]:
    """Quaternion with w >= 0 (q and -q are the same rotation)."""
    sign = -1.0 if q[0] < 0 else 1.0
    return (sign * q[0] + 0.0, sign * q[1] + 0.0, sign * q[2] + 0.0, sign * q[3] + 0.0)


def _matrix_to_quaternion(r: NDArray[np.float64]) -> tuple[float, float, float, float]:
    """Shepperd's method: numerically stable for every rotation."""
    trace = float(np.trace(r))
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = (0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s)
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = ((r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s)
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = ((r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = ((r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s)
    return _canonical([float(v) for v in q])


class Behavior(StrEnum):
    """The assembly behavior labels a subtask can carry (the paper's behavior primitives)."""

    DETECT = "Detect"
    PICK = "Pick"
    MOVE = "Move"
    PLACE = "Place"
    INSERT = "Insert"
    FASTEN = "Fasten"
    CHANGE_TOOL = "ChangeTool"
    RELEASE = "Release"
    HOME = "Home"
    CLAMP = "Clamp"


TARGET_KINDS = ("home", "approach", "slot", "mate", "rack", "vise")
"""Named frame kinds a subtask target can use.

``home`` (the robot's home pose), ``approach:<part>`` (above a part, along its insertion
direction), ``slot:<part>`` (the part's kit-tray slot), ``mate:<part>`` (the part's design pose
in the assembly), ``rack:<tool>`` (a tool-rack slot), ``vise`` (the assembly station).
"""

_TARGET_RE = re.compile(r"^(home|vise)$|^(approach|slot|mate|rack):[A-Za-z0-9_.\-]+$")


def _check_target(value: str) -> str:
    if not _TARGET_RE.match(value):
        raise ValueError(
            f"target {value!r} is not a named frame; valid forms: home, vise, "
            "approach:<part>, slot:<part>, mate:<part>, rack:<tool>"
        )
    return value


Target = Annotated[str, AfterValidator(_check_target)]
"""A named frame, e.g. ``approach:part_03``, ``slot:part_05``, ``home``."""


class Subtask(BaseModel):
    """One step of an assembly plan, as the Task Decomposition Agent produces it.

    Later stages identify work by these fields only; ``description`` is for people and for the
    Script Generation Agent's prompt, never parsed.
    """

    model_config = ConfigDict(frozen=True)

    id: Annotated[str, StringConstraints(pattern=r"^s\d{2,}$")] = Field(
        description="Step id, e.g. 's03'; ordered as the plan runs."
    )
    behavior: Behavior
    description: str = Field(min_length=1, description="The subtask in plain words.")
    robot: str | None = Field(default=None, description="Robot that performs it.")
    part: PartId | None = Field(default=None, description="Part being handled.")
    host: PartId | None = Field(default=None, description="Part it goes onto or into.")
    tool: str | None = Field(default=None, description="Gripper or tool it needs.")
    target: Target | None = Field(default=None, description="Named frame it moves to.")
