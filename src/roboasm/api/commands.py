"""The command surface of the workcell: what ``main(workcell)`` may call.

A script receives one :class:`Workcell`. Everything it can do goes through these methods; each
command either completes or raises a :class:`~roboasm.api.errors.WorkcellError` and leaves the
cell exactly as it was. Poses are in the ``world`` frame unless they name another frame (any
name :meth:`Workcell.frame` accepts); lengths are metres, angles radians.

Named frames: ``home:<robot>``, ``approach:<part>`` (the part's mate pose backed off along
its insertion axis until it clears its host: a straight insert() starts there), ``slot:<part>``
(its kit-tray slot), ``mate:<part>`` (its design pose in the assembly clamped in the vise),
``rack:<tool>`` (the tool's rack slot), ``vise``, ``push:<part>`` (where the TCP pushes a part
let go short of its seat from, as it lies now: 5 mm behind its trailing end, TCP z along its axis,
for a sideways push the fingers' pad over the end's centre). The world frame has its origin at the
centre of the table top, z up.

Grasp convention: the TCP sits at the finger tips; TCP +z points out of the flange along the tool
(towards the part at a grasp); the fingers close along TCP x, and a finger's width lies along TCP y.
A part's frame is its CAD product frame (its origin is the CAD model's, not necessarily the part's
middle; the facts give its size and the offset of its bounding-box centre from that origin).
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

        In the part's frame (its CAD product frame), like :meth:`Workcell.grasp_pose`: TCP at the
        finger tips, +z along the tool towards the part, fingers closing along x.
        ``frame("approach:<part>") ∘ held_grasp`` is where the TCP must go to bring the part there.
        """
        ...

    def open(self, width: float | None = None) -> None:
        """Open the fingers to ``width`` (m; default: fully, the tool's stroke).

        Only an empty tool opens this way; use :meth:`release` to let go of a part. A bit
        (``grips`` "bit") has no fingers: ToolError.
        """
        ...

    def close(self) -> None:
        """Close the fingers on nothing (to pass through a narrow gap, or, for a tool whose
        ``grips`` is "inside", to go into the bore of the part it is to grasp)."""
        ...

    def grasp(self, part: str) -> None:
        """Close on ``part``, which must lie between the open fingers.

        Between the fingers means, in the TCP frame (TCP at the finger tips, +z along the tool
        towards the part): the part's bounding box lies within half the opening either side of the
        TCP along x, the direction the fingers close in; it overlaps the fingers' width along y
        (``finger_size``, thickness along x and width along y) and their length along z, from
        ``-finger_length`` (towards the flange) to 0 (the tips). Its width along x must be within
        the tool's grip range. The part is held at the relative pose it actually had (an off-centre
        grasp stays off-centre). Raises GraspError if this tool cannot hold the part, or it is not
        between the fingers, and ToolError if the fingers already hold something.

        A tool whose ``grips`` is "inside" (``Workcell.tools()``) holds a part by a bore instead:
        its fingers, closed (:meth:`close`), stand in a round hole of the part, parallel to the TCP
        z axis, the tips past the part's near face; grasp opens them against the bore, whose
        diameter must be within the tool's grip range. A tool whose ``grips`` is "bit" engages a
        screw instead: the bit's tip (the TCP) on the screw's end, at most 0.5 mm short of it or 3 mm
        into its socket along TCP z, the screw's centre within 1 mm of the TCP axis and its axis (the
        way it goes in) within 2 degrees of TCP z; release() then lets go as the driver backs off.
        Raises GraspError otherwise.
        """
        ...

    def release(self) -> None:
        """Open and let go of the held part (an inside grip closes to let go).

        A part seated at its mate pose stays there (it is mated to its host); any other part rests
        on what is within 3 mm below it (the tray, the vise, the table, another part) and otherwise
        falls straight down and is recorded as dropped (which fails the subtask). A part half-way
        into its host is not seated: it rests where the host holds it up (on its axis in a bore,
        as a part pushed home is let go short of its seat) or falls.
        """
        ...

    def move_cartesian(self, pose: Pose) -> None:
        """Move the tool centre point (TCP) to ``pose`` by a planned joint move, as :meth:`Robot.move_to`.

        Raises UnreachableError ("unreachable position"), JointLimitError, CollisionError (the
        target itself collides) or PlanningError (no path found).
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
        """Move to six joint angles (rad) along one straight line in joint space, checked for collisions.

        Never plans: if that line collides, CollisionError says where (``fraction`` along it).
        """
        ...

    def move_to(self, pose: Pose) -> None:
        """Move the TCP to ``pose`` by a joint move that finds its way around obstacles.

        The arm ends on the IK solution nearest its current joints that is collision-free at the
        target. If the straight joint move there would hit something (the other robot, its tool, a
        fixture, the parts in place), a collision-free joint path is planned (OMPL's RRTConnect,
        deterministic) and run instead; its corners are logged as via points. The motion's path
        is unknown in advance: for a straight approach to a part or slot, end with
        :meth:`move_linear`. Raises UnreachableError, CollisionError with ``at_target`` set when
        every IK solution collides at the target itself (the pair and depth there), PlanningError
        when no path is found within the cell's planning budget.
        """
        ...

    def move_linear(self, pose: Pose) -> None:
        """Move the TCP to ``pose`` along a straight line with constant orientation change.

        Never plans: if the line collides, CollisionError says where.
        """
        ...

    def home(self) -> None:
        """Move to the robot's home joints (frame ``home:<robot>``), planned around obstacles as
        :meth:`move_to` when the straight joint move would collide."""
        ...

    def pick_tool(self, tool: str) -> Gripper:
        """Fetch ``tool`` from its rack slot and mount it; the current tool must be returned first.

        The way to the front of the slot is planned as :meth:`move_to`; the slide in and out is
        straight (80 mm, from the front of the slot).
        """
        ...

    def return_tool(self) -> None:
        """Put the mounted tool back into its rack slot. It must not hold a part.

        The way to the front of the slot is planned as :meth:`move_to`; the slide in and out is
        straight.
        """
        ...

    def insert(self, host: str, distance: float | None = None, stop_short: float = 0.0) -> None:
        """Push the held part into or onto ``host`` along their joint axis, and keep holding it.

        ``host`` must be the part's host in the assembly (``PartInfo.host``); another raises
        HostError naming the right one. Starts from the part's actual pose; fails with
        InsertionError if it is misaligned beyond the lead-in tolerance (1.0 mm off the axis or
        2.0 degrees tilted; nothing moves). ``distance`` defaults to
        the remaining way to the mate pose. A threaded part (nut, screw) goes no further than where
        its thread starts, 20 mm before its seat: ``fasten()`` runs it down from there. With
        ``stop_short`` (m) it stops that far before its seat: a part whose grasp would put the
        fingers in its host at the seat (``PartInfo.push``) is let go there and pushed home. The
        part moves in a straight line; where the arm cannot follow that line in its present joint
        configuration (elbow or wrist in the way, out of reach), it first changes configuration at
        the same TCP pose by a planned move, to the nearest one that can.
        """
        ...

    def push(self, part: str, host: str) -> None:
        """Push ``part``, let go on its axis in ``host``, home with the closed fingertips.

        Needs empty fingers closed (``close()``; a bit has none) and the TCP behind the part's
        trailing end, TCP z along the insertion axis (within 2.0 degrees), the end's centre on the
        closed fingers' tips: ``move_to(frame("push:<part>"))`` puts it there. The tips move
        straight onto that end, then on with the part to its mate pose; InsertionError if the TCP is
        not so (nothing moves), CollisionError if the way is not free.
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
        """Estimate the pose of ``part`` (world frame, with noise). Raises DetectionError if not visible.

        The noise is Gaussian, drawn afresh at every call (seeded, so a run repeats exactly): a
        standard deviation of 0.5 mm per axis on the position and 0.2 degrees about a random axis on
        the rotation (the camera defaults; the facts give each camera's own figures). ``confidence``
        is always 0.95: it is fixed, not a measure of this estimate. Visible means that the centre
        of the part's bounding box lies in the camera's field of view, 0.03 to 2.0 m in front of it
        (a wrist camera looks along the tool), and that the ray from the camera to that centre
        meets the part before anything else; otherwise DetectionError says which. In assorted mode
        ``frame("slot:<part>")`` raises DetectionError too: find the part with a camera.
        """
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
        """A named frame in the world frame, e.g. ``slot:part_03``, ``approach:part_02``, ``vise``,
        ``push:part_04`` or ``assembly`` (the frame insertion directions are given in)."""
        ...

    def grasp_pose(self, part: str, tool: str) -> Pose:
        """Where the TCP of ``tool`` goes to grasp ``part``, relative to the part's frame.

        The TCP goes to ``frame("slot:<part>") ∘ grasp_pose`` (or a detected pose ∘ grasp_pose) to
        pick the part. TCP at the finger tips, +z along the tool towards the part, fingers closing
        along x (see :meth:`Gripper.grasp`). The grasp_pose of a part for a tool is the one to use
        for Pick: the grasps ``roboasm init`` generates are checked to let the part be inserted
        while held there (the fingers, the tool and the wrist clear everything assembled before it
        along the whole insertion from ``approach:<part>``); a grasp written by hand in
        ``workcell.toml``, as in the bundled designs, is used as written, and their verified
        built-in plans insert every part held so. Another grasp may put the fingers in the host's
        way. NameNotFoundError lists the (part, tool) pairs that have one.
        """
        ...
