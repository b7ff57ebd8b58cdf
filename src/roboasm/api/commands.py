"""The command surface of the workcell: what ``main(workcell)`` may call.

A script receives one :class:`Workcell`. Everything it can do goes through these methods; each
command either completes or raises a :class:`~roboasm.api.errors.WorkcellError` and leaves the
cell exactly as it was. Poses are in the ``world`` frame unless they name another frame (any
name :meth:`Workcell.frame` accepts); lengths are metres, angles radians.

Named frames: ``home:<robot>``, ``approach:<part>`` (the part's mate pose backed off along
its insertion axis until it clears its host: a straight insert() starts there), ``slot:<part>``
(its kit-tray slot), ``mate:<part>`` (its design pose in the assembly clamped in the vise),
``rack:<tool>`` (the tool's rack slot), ``vise``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

from roboasm.api.types import Detection, Joints, PartInfo, ToolInfo
from roboasm.types import Pose

__all__ = ["Camera", "Gripper", "Robot", "Vise", "Workcell"]


@runtime_checkable
class Gripper(Protocol):
    """The tool mounted on a robot's flange."""

    @property
    def name(self) -> str:
        """Tool name, e.g. ``all_purpose_gripper``."""
        ...

    @property
    def holding(self) -> str | None:
        """Id of the part between the fingers, or None."""
        ...

    @property
    def held_grasp(self) -> Pose | None:
        """The TCP pose relative to the held part (the grasp it actually has), or None if empty.

        ``frame("approach:<part>") ∘ held_grasp`` is where the TCP must go to bring the part there.
        """
        ...

    def open(self, width: float | None = None) -> None:
        """Open the fingers to ``width`` (m; default: fully, the tool's stroke).

        Only an empty tool opens this way; use :meth:`release` to let go of a part.
        """
        ...

    def close(self) -> None:
        """Close the fingers on nothing (to pass through a narrow gap)."""
        ...

    def grasp(self, part: str) -> None:
        """Close on ``part``, which must lie between the open fingers.

        The part is held at the relative pose it actually had (an off-centre grasp stays
        off-centre). Raises GraspError if this tool cannot hold the part, or it is not between
        the fingers, and ToolError if the fingers already hold something.
        """
        ...

    def release(self) -> None:
        """Open and let go of the held part. Unsupported parts fall and are recorded as dropped."""
        ...

    def move_cartesian(self, pose: Pose) -> None:
        """Move the tool centre point (TCP) to ``pose`` with a joint-interpolated motion.

        Raises UnreachableError ("unreachable position"), JointLimitError or CollisionError.
        """
        ...


@runtime_checkable
class Robot(Protocol):
    """One UR-10e arm with a tool changer and a wrist camera."""

    @property
    def name(self) -> str:
        """Robot name, e.g. ``robot_left``."""
        ...

    @property
    def gripper(self) -> Gripper | None:
        """The mounted tool, or None."""
        ...

    def joints(self) -> Joints:
        """Current joint angles (rad)."""
        ...

    def tcp_pose(self) -> Pose:
        """Current pose of the tool centre point in the world frame (the flange without a tool)."""
        ...

    def move_joints(self, joints: Sequence[float]) -> None:
        """Move to six joint angles (rad) along a straight line in joint space, checked for collisions."""
        ...

    def move_to(self, pose: Pose) -> None:
        """Move the TCP to ``pose`` by a joint move, on the nearest IK solution free of collisions there."""
        ...

    def move_linear(self, pose: Pose) -> None:
        """Move the TCP to ``pose`` along a straight line with constant orientation change."""
        ...

    def home(self) -> None:
        """Move to the robot's home joints (frame ``home:<robot>``)."""
        ...

    def pick_tool(self, tool: str) -> Gripper:
        """Fetch ``tool`` from its rack slot and mount it; the current tool must be returned first."""
        ...

    def return_tool(self) -> None:
        """Put the mounted tool back into its rack slot. It must not hold a part."""
        ...

    def insert(self, host: str, distance: float | None = None) -> None:
        """Push the held part into or onto ``host`` along their joint axis, and keep holding it.

        ``host`` must be the part's host in the assembly (``PartInfo.host``); another raises
        HostError naming the right one. Starts from the part's actual pose; fails with
        InsertionError if it is misaligned beyond the lead-in tolerance. ``distance`` defaults to
        the remaining way to the mate pose. A threaded part (nut, screw) goes no further than where
        its thread starts, 20 mm before its seat: ``fasten()`` runs it down from there.
        """
        ...

    def fasten(self) -> None:
        """Run the held nut or screw down its thread to its mate pose, and keep holding it.

        Needs a ratcheting gripper and a started thread: the part on its host's axis within 20 mm
        of its seat, where ``insert(host)`` leaves a threaded part.
        """
        ...


@runtime_checkable
class Camera(Protocol):
    """A camera: on a robot's wrist or fixed in the cell."""

    @property
    def name(self) -> str:
        """Camera name, e.g. ``robot_left_wrist``."""
        ...

    def detect(self, part: str) -> Detection:
        """Estimate the pose of ``part`` (world frame, with noise). Raises DetectionError if not visible."""
        ...


@runtime_checkable
class Vise(Protocol):
    """The assembly station's vise, which holds the base part."""

    @property
    def holding(self) -> str | None:
        """Id of the clamped part, or None."""
        ...

    def clamp(self) -> None:
        """Close the jaws on the part placed between them. Raises GraspError if none is there."""
        ...

    def release(self) -> None:
        """Open the jaws."""
        ...


@runtime_checkable
class Workcell(Protocol):
    """The workcell a script's ``main(workcell)`` receives: commands and read-only queries."""

    @property
    def robots(self) -> tuple[str, ...]:
        """Names of the robots."""
        ...

    @property
    def cameras(self) -> tuple[str, ...]:
        """Names of the cameras."""
        ...

    @property
    def vise(self) -> Vise:
        """The vise."""
        ...

    def robot(self, name: str) -> Robot:
        """The robot called ``name``; NameNotFoundError lists the valid names."""
        ...

    def camera(self, name: str) -> Camera:
        """The camera called ``name``."""
        ...

    def parts(self) -> list[PartInfo]:
        """The design's parts (ids, public names, classes, sizes, hosts)."""
        ...

    def tools(self) -> list[ToolInfo]:
        """The grippers: descriptions, the part classes they hold, where they are."""
        ...

    def frame(self, name: str) -> Pose:
        """A named frame in the world frame, e.g. ``slot:part_03`` or ``approach:part_02``."""
        ...

    def grasp_pose(self, part: str, tool: str) -> Pose:
        """Where the TCP of ``tool`` goes to grasp ``part``, relative to the part's frame."""
        ...
