"""What a generated script may import: plain-data types, the error tree, the command surface.

Simulator-free: importing it pulls in neither MuJoCo nor OCP. A script's ``main(workcell)``
receives an object that implements :class:`Workcell`; the host-side simulation and the
sandbox proxy both implement it.
"""

from roboasm.api.commands import Camera, Gripper, Robot, Vise, Workcell
from roboasm.api.errors import (
    CollisionError,
    DetectionError,
    FastenError,
    GraspError,
    HostError,
    InsertionError,
    JointLimitError,
    MotionError,
    MotionException,
    NameNotFoundError,
    PlanningError,
    SingularityError,
    ToolError,
    UnreachableError,
    WorkcellError,
)
from roboasm.api.types import Detection, Joints, LogEntry, PartInfo, ToolInfo
from roboasm.types import Pose

__all__ = [
    "Camera",
    "CollisionError",
    "Detection",
    "DetectionError",
    "FastenError",
    "GraspError",
    "Gripper",
    "HostError",
    "InsertionError",
    "JointLimitError",
    "Joints",
    "LogEntry",
    "MotionError",
    "MotionException",
    "NameNotFoundError",
    "PartInfo",
    "PlanningError",
    "Pose",
    "Robot",
    "SingularityError",
    "ToolError",
    "ToolInfo",
    "UnreachableError",
    "Vise",
    "Workcell",
    "WorkcellError",
]
