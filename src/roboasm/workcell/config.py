"""``workcell.toml``: the workcell as data, kept apart from the simulation it builds.

World frame: origin at the centre of the table top, z up, metres. Poses are written as
``{ position = [x, y, z], rpy_deg = [roll, pitch, yaw] }`` (or ``quaternion = [w, x, y, z]``).
Parts are named as in the design's sidecars: part id, unique CAD name or ``name[k]``.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from roboasm.constants import WIDTH_TOLERANCE
from roboasm.errors import ConfigError, valid_names
from roboasm.types import Pose

__all__ = [
    "BinConfig",
    "CameraConfig",
    "CradleConfig",
    "GraspConfig",
    "GripperConfig",
    "HoldSpec",
    "MotionConfig",
    "PoseSpec",
    "RackConfig",
    "RobotConfig",
    "TableConfig",
    "TrayConfig",
    "ViseConfig",
    "WorkcellConfig",
    "load_workcell_config",
]

Vec3 = tuple[float, float, float]
Positive = Annotated[float, Field(gt=0)]


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PoseSpec(_Strict):
    """A pose as written in TOML: position (m) and roll-pitch-yaw (degrees) or a quaternion."""

    position: Vec3 = (0.0, 0.0, 0.0)
    rpy_deg: Vec3 | None = None
    quaternion: tuple[float, float, float, float] | None = None

    @model_validator(mode="after")
    def _one_rotation(self) -> PoseSpec:
        if self.rpy_deg is not None and self.quaternion is not None:
            raise ValueError("give rpy_deg or quaternion, not both")
        return self

    def pose(self, frame: str = "world") -> Pose:
        """The :class:`Pose` this describes, in ``frame``."""
        if self.quaternion is not None:
            return Pose(position=self.position, quaternion=self.quaternion, frame=frame)
        roll, pitch, yaw = (math.radians(a) for a in (self.rpy_deg or (0.0, 0.0, 0.0)))
        return Pose.from_matrix(_rpy_matrix(roll, pitch, yaw, self.position), frame=frame)


def _rpy_matrix(roll: float, pitch: float, yaw: float, position: Vec3) -> Any:
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    m = np.eye(4)
    m[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    m[:3, 3] = position
    return m


class TableConfig(_Strict):
    """The table: a box whose top face is the world's z = 0 plane."""

    size: tuple[Positive, Positive, Positive] = (2.4, 1.2, 0.05)


class CameraConfig(_Strict):
    """A camera: on a robot's wrist (pose relative to the flange) or fixed (pose in the world)."""

    name: str
    pose: PoseSpec = PoseSpec()
    fov_deg: Annotated[float, Field(gt=1, lt=179)] = 60.0
    resolution: tuple[int, int] = (640, 480)
    noise_position: float = Field(default=0.0005, ge=0, description="Std. dev. of detections (m).")
    noise_angle_deg: float = Field(default=0.2, ge=0)


class RobotConfig(_Strict):
    """One UR-10e: base pose, home joints, tool changer and wrist camera."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    model: Literal["ur10e"] = "ur10e"
    base: PoseSpec
    home: tuple[float, float, float, float, float, float] = (0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0)
    tool_changer_length: float = Field(default=0.03, ge=0, description="Flange to tool plate (m).")
    camera: CameraConfig | None = None


class HoldSpec(_Strict):
    """Which parts a gripper can hold: by class and by size of the gripped section."""

    classes: list[str] = Field(min_length=1)
    min_width: float = Field(default=0.0, ge=0, description="Narrowest graspable width (m).")
    max_width: Positive = Field(
        description="Widest graspable width (m): across the fingers, or the bore an inside grip opens in."
    )
    max_mass: Positive = 2.0

    def takes(self, width: float) -> bool:
        """True if ``width`` (m) is within the range, give or take :data:`WIDTH_TOLERANCE`."""
        return self.min_width - WIDTH_TOLERANCE <= width <= self.max_width + WIDTH_TOLERANCE


class GripperConfig(_Strict):
    """An interchangeable gripper: language description, TCP offset, stroke, what it holds."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    title: str = Field(description="Display name, e.g. 'Custom Kingpin Gripper'.")
    description: str = Field(min_length=1, description="Goes into the prompts.")
    tcp: PoseSpec = Field(description="Tool centre point relative to the tool plate.")
    stroke: Positive = Field(description="Full finger opening (m).")
    holds: HoldSpec
    ratcheting: bool = Field(default=False, description="Can run nuts down bolts.")
    grips: Literal["outside", "inside", "bit"] = Field(
        default="outside",
        description="'outside': the fingers close on the part; 'inside': they go closed into a bore "
        "of the part and open against it (the width it holds is the bore's diameter); 'bit': a driver "
        "bit (the two fingers, closed, stand for it) sits in the socket of a screw's head or end and "
        "holds it on its axis (the width it holds is the screw's, across its head or end).",
    )
    finger_length: Positive = Field(default=0.05, description="Fingers reach this far behind the TCP (m).")
    finger_size: tuple[Positive, Positive] = Field(
        default=(0.01, 0.02),
        description="A finger's thickness along the closing direction and width across (m).",
    )
    release_room: Positive | None = Field(
        default=None, description="On release each finger backs off this far (m); None: open fully."
    )
    body: tuple[Positive, Positive, Positive] = (0.08, 0.08, 0.12)


class RackConfig(_Strict):
    """The tool rack and its slots (slot poses relative to the rack)."""

    pose: PoseSpec
    slots: dict[str, PoseSpec] = Field(description="Gripper name -> slot pose.")


class CradleConfig(_Strict):
    """A V-slot for a round part that lies on its rim (a wheel): two rails on the tray top, either
    side of the line it rests on, holding it from rolling away."""

    pose: PoseSpec = Field(
        description="The middle of the line the part rests on, on the tray top; x along its axis."
    )
    size: tuple[Positive, Positive, Positive] = Field(
        description="The rails' length along the part's axis, the gap between them, their height (m)."
    )
    rail_width: Positive = 0.005


class TrayConfig(_Strict):
    """The kit tray (kitted mode): one slot pose per part, relative to the tray."""

    pose: PoseSpec
    size: tuple[Positive, Positive, Positive] = (0.5, 0.35, 0.02)
    slots: dict[str, PoseSpec] = Field(default_factory=dict, description="Part -> slot pose.")
    cradles: dict[str, CradleConfig] = Field(
        default_factory=dict, description="Part -> the V-slot it lies in, where it rests on its rim."
    )


class BinConfig(_Strict):
    """A bin of assorted parts: seeded random poses inside its floor."""

    pose: PoseSpec
    size: tuple[Positive, Positive, Positive] = (0.5, 0.35, 0.08)
    seed: int = 0


class ViseConfig(_Strict):
    """The assembly station's vise and where the base part sits between its jaws."""

    pose: PoseSpec
    jaw_opening: Positive = 0.12
    base_part_pose: PoseSpec = Field(description="Base part's frame relative to the vise top.")
    size: tuple[Positive, Positive, Positive] = (0.2, 0.16, 0.1)
    clamp: Literal["jaws", "chuck"] = Field(
        default="jaws",
        description="jaws close on the part's sides; a chuck holds it from below (jaws stay open).",
    )
    pocket: tuple[Positive, Positive, Positive] | None = Field(
        default=None, description="A square pocket (x, y, depth) in the vise top that holds the base part."
    )
    riser: tuple[Positive, Positive, Positive] | None = Field(
        default=None,
        description="A block (x, y, height) on the vise top that the base part stands on, so that parts "
        "beside it clear the vise and its jaws (``base_part_pose``, from the vise top, includes its height).",
    )


class GraspConfig(_Strict):
    """Grasp frame: the TCP pose relative to the part frame when ``gripper`` holds ``part``."""

    part: str
    gripper: str
    pose: PoseSpec
    push: float = Field(
        default=0.0,
        ge=0,
        description="Held so, the part stops this far (m) short of its seat, is let go and pushed home "
        "(its fingers would be in the host at the seat); 0: inserted all the way held.",
    )


class MotionConfig(_Strict):
    """How joint moves that must go around obstacles are planned (``[motion]``; OMPL's RRTConnect)."""

    budget: int = Field(
        default=20000,
        ge=1,
        description="Collision checks one planned move may spend before it fails with a PlanningError "
        "(a count, not seconds, so that a loaded machine finds the same path).",
    )
    resolution: Positive = Field(
        default=0.04,
        description="Edge checking step while searching (m of arm motion): ten steps of a straight move. "
        "An obstacle thinner than this may be stepped over by the search; the final path is checked "
        "at the 4 mm of a straight move, and searched again finer if that finds it.",
    )
    seed: int = Field(default=1, ge=1, description="OMPL's seed: the same move gives the same path.")
    blend: float = Field(
        default=0.05, ge=0, description="Largest blend radius (m) at a planned via point in URScript."
    )


class WorkcellConfig(_Strict):
    """The whole of ``workcell.toml``."""

    mode: Literal["kitted", "assorted"] = "kitted"
    table: TableConfig = TableConfig()
    robots: list[RobotConfig] = Field(min_length=1)
    grippers: list[GripperConfig] = Field(min_length=1)
    rack: RackConfig
    tray: TrayConfig | None = None
    bin: BinConfig | None = None
    vise: ViseConfig
    grasps: list[GraspConfig] = Field(default_factory=list)
    mounted: dict[str, str] = Field(default_factory=dict, description="Robot -> gripper at start.")
    motion: MotionConfig = MotionConfig()

    @model_validator(mode="after")
    def _consistent(self) -> WorkcellConfig:
        robots = [r.name for r in self.robots]
        grippers = [g.name for g in self.grippers]
        _unique("robots", robots)
        _unique("grippers", grippers)
        _known("rack.slots", self.rack.slots, grippers)
        _known("mounted (robot)", self.mounted, robots)
        _known("mounted (gripper)", self.mounted.values(), grippers)
        _known("grasps.gripper", [g.gripper for g in self.grasps], grippers)
        if self.mode == "kitted" and self.tray is None:
            raise ValueError("kitted mode needs a [tray]")
        if self.mode == "assorted" and self.bin is None:
            raise ValueError("assorted mode needs a [bin]")
        return self

    def gripper(self, name: str) -> GripperConfig:
        """The gripper called ``name``."""
        for g in self.grippers:
            if g.name == name:
                return g
        raise KeyError(name)


def _unique(key: str, names: list[str]) -> None:
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ValueError(f"{key}: duplicate names {', '.join(dupes)}")


def _known(key: str, names: Any, valid: list[str]) -> None:
    for name in names:
        if name not in valid:
            raise ValueError(f"{key}: unknown name {name!r} ({valid_names(valid)})")


def load_workcell_config(path: Path) -> WorkcellConfig:
    """Read and validate ``workcell.toml``; errors name the file and the bad key."""
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError("file not found", str(path), "every design folder needs a workcell.toml") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML: {exc}", str(path)) from None
    try:
        return WorkcellConfig.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"]) or "<root>"
        raise ConfigError(f"key {key}: {err['msg']}", str(path)) from None
