"""Errors a workcell command raises. A generated script may catch them, but must not hide them.

``WorkcellError`` is the root. Every error carries the facts needed to fix the script (target
pose, joint values, the two colliding bodies, misalignment in mm and degrees) in attributes and
in its message, and lists valid names where a name was wrong.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from roboasm.errors import RoboasmError
from roboasm.types import Pose

__all__ = [
    "CollisionError",
    "DetectionError",
    "FastenError",
    "GraspError",
    "HostError",
    "InsertionError",
    "JointLimitError",
    "MotionError",
    "MotionException",
    "NameNotFoundError",
    "PlanningError",
    "SingularityError",
    "ToolError",
    "UnreachableError",
    "WorkcellError",
]


class WorkcellError(RoboasmError):
    """Root of every error a workcell command raises. The cell is left exactly as it was."""

    def fields(self) -> dict[str, Any]:
        """The error's facts as plain JSON data (e.g. ``body_a``, ``body_b``, ``kind``, ``depth``)."""
        return {
            k: _plain(v) for k, v in vars(self).items() if not k.startswith("_") and _plain(v) is not None
        }


def _plain(value: Any) -> Any:
    """``value`` as JSON data (a pose as its dict, a tuple as a list), None if it has no such form."""
    if isinstance(value, Pose):
        return value.model_dump(mode="json")
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value if isinstance(value, str | int | float | bool) else None


class NameNotFoundError(WorkcellError, KeyError):
    """A robot, tool, camera, part or frame name that does not exist; the message lists valid ones."""

    def __init__(self, kind: str, name: str, valid: Sequence[str]) -> None:
        self.kind, self.name, self.valid = kind, name, list(valid)
        choices = ", ".join(sorted(self.valid)) or "none"
        super().__init__(f"{kind} {name!r} not found; valid {kind}s: {choices}")

    def __str__(self) -> str:
        return str(self.args[0])


class MotionError(WorkcellError):
    """A motion could not be planned or executed."""


MotionException = MotionError
"""The paper's name for :class:`MotionError`."""


class UnreachableError(MotionError):
    """The target pose is outside the robot's workspace ("unreachable position")."""

    def __init__(self, robot: str, target: Pose, distance: float, reach: float, reason: str) -> None:
        self.robot, self.target, self.distance, self.reach, self.reason = (
            robot,
            target,
            distance,
            reach,
            reason,
        )
        p = ", ".join(f"{v:.3f}" for v in target.position)
        super().__init__(
            f"unreachable position for {robot}: target ({p}) m in frame {target.frame!r} is "
            f"{distance:.3f} m from the shoulder (reach {reach:.3f} m): {reason}"
        )


class JointLimitError(MotionError):
    """A joint would leave its limits."""

    def __init__(self, robot: str, joint: int, value: float, lower: float, upper: float) -> None:
        self.robot, self.joint, self.value, self.lower, self.upper = robot, joint, value, lower, upper
        super().__init__(
            f"{robot} joint {joint} would reach {value:.3f} rad, "
            f"outside its limits [{lower:.3f}, {upper:.3f}] rad"
        )


class SingularityError(MotionError):
    """A linear move passes through or too near a singularity (a joint would jump)."""

    def __init__(self, robot: str, waypoint: int, joint: int, jump: float) -> None:
        self.robot, self.waypoint, self.joint, self.jump = robot, waypoint, joint, jump
        super().__init__(
            f"{robot} linear move passes a singularity at waypoint {waypoint}: joint {joint} "
            f"would jump {jump:.3f} rad; use move_to, or a path that avoids a straight wrist"
        )


class CollisionError(MotionError):
    """The motion would make two bodies collide; nothing moved.

    ``kind`` is e.g. ``robot-table``, ``robot-robot``, ``held part-fixture``; ``fraction`` is how
    far along the motion (0..1) the first collision occurs; ``joints`` the robot's joints there;
    ``robot`` the robot that moved; ``at_target`` is True when the target pose itself collides
    (a planned move found no free arm configuration there). Body names start with their owner:
    ``robot_left/forearm``, ``tool/<tool>``, ``part/<part id>``, ``table``, ``rack``, ``vise``.
    """

    def __init__(
        self,
        body_a: str,
        body_b: str,
        kind: str,
        depth: float,
        fraction: float,
        *,
        joints: Sequence[float] = (),
        robot: str = "",
        at_target: bool = False,
    ) -> None:
        self.body_a, self.body_b, self.kind, self.depth = body_a, body_b, kind, depth
        self.fraction, self.joints, self.robot, self.at_target = fraction, tuple(joints), robot, at_target
        where = (
            "at the target itself, on every arm configuration that reaches it: no path can help"
            if at_target
            else f"{fraction * 100:.0f}% along the motion"
        )
        super().__init__(
            f"collision ({kind}) between {body_a!r} and {body_b!r}, {depth * 1e3:.1f} mm deep, {where}"
        )


class PlanningError(MotionError):
    """No collision-free path to a free target was found within the planning budget; nothing moved.

    ``budget`` and ``states`` are collision checks allowed and spent; ``body_a``/``body_b``,
    ``kind`` (as in :class:`CollisionError`) and ``depth`` are the contact that blocked the checked
    state nearest the target, ``goal`` the target joints.
    """

    def __init__(
        self, robot: str, budget: int, states: int, block: tuple[str, str, str, float], goal: Sequence[float]
    ) -> None:
        self.robot, self.budget, self.states, self.goal = robot, budget, states, tuple(goal)
        self.body_a, self.body_b, self.kind, self.depth = block
        super().__init__(
            f"no collision-free path for {robot} to its target (which is itself free): "
            f"{states} of {budget} planning states tried; nearest the target the way is blocked by "
            f"{self.body_a!r} and {self.body_b!r} ({self.depth * 1e3:.1f} mm deep): move that out of "
            "the way first, or go through a via point clear of it"
        )


class GraspError(WorkcellError):
    """The gripper cannot hold this part, or the part is not between its open fingers."""


class ToolError(WorkcellError):
    """Wrong tool for the command, no tool mounted, or a tool change that cannot happen."""


class InsertionError(WorkcellError):
    """The held part is misaligned with its host beyond the lead-in tolerance; nothing moved."""

    def __init__(self, part: str, host: str, offset_mm: float, angle_deg: float, tolerance: str) -> None:
        self.part, self.host, self.offset_mm, self.angle_deg = part, host, offset_mm, angle_deg
        super().__init__(
            f"cannot insert {part} into {host}: misaligned by {offset_mm:.2f} mm and "
            f"{angle_deg:.2f} degrees (lead-in tolerance {tolerance})"
        )

    @classmethod
    def because(cls, part: str, host: str, reason: str) -> InsertionError:
        """The part cannot go in for ``reason`` (not a misalignment): "cannot insert P into H: reason"."""
        exc = cls.__new__(cls)
        exc.part, exc.host, exc.offset_mm, exc.angle_deg = part, host, 0.0, 0.0
        WorkcellError.__init__(exc, f"cannot insert {part} into {host}: {reason}")
        return exc


class HostError(InsertionError):
    """``insert(host)`` named a host the part does not go into; the message names the right one."""

    def __init__(self, part: str, host: str, design_host: str | None) -> None:
        self.part, self.host, self.design_host = part, host, design_host
        right = (
            f"it goes into {design_host}, insert(host={design_host!r})"
            if design_host
            else "it has no host: it is placed, not inserted"
        )
        WorkcellError.__init__(self, f"cannot insert {part} into {host}: {right}")


class FastenError(WorkcellError):
    """A nut or screw cannot be run down its thread: no ratcheting tool, or no thread started."""


class DetectionError(WorkcellError):
    """The part is outside the camera's field of view, or occluded."""
