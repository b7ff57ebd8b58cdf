"""Wrist cameras: ``detect(part)`` sees a part only in the field of view and not occluded.

The camera looks along its local -z (MuJoCo's convention; the wrist camera is mounted looking
along the tool). A part is visible if its centre lies inside the view frustum between
:data:`NEAR` and :data:`FAR`, and a ray from the camera to that centre meets the part before
anything else. The estimate adds seeded Gaussian noise (per camera configuration) that depends
only on the cell's seed and the command count, so runs repeat exactly.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from roboasm.api.errors import DetectionError, NameNotFoundError
from roboasm.api.types import Detection
from roboasm.types import Pose
from roboasm.workcell.config import CameraConfig
from roboasm.workcell.state import Detected

if TYPE_CHECKING:
    from roboasm.workcell.sim import Simulation

__all__ = ["CONFIDENCE", "FAR", "NEAR", "Vision"]

NEAR, FAR = 0.03, 2.0
"""The nearest and farthest (m) a part's centre can be in front of a camera to be seen."""
CONFIDENCE = 0.95
"""The confidence every detection reports: a fixed figure, not a measure of the estimate."""
Mat = NDArray[np.float64]


class Vision:
    """The wrist cameras of one :class:`Simulation`."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.cameras = {r.camera.name: (r.name, r.camera) for r in sim.layout.config.robots if r.camera}

    def pose(self, camera: str) -> Mat:
        """World pose of ``camera``."""
        robot, spec = self._camera(camera)
        return self.sim.cell.flange(robot) @ spec.pose.pose().matrix()

    def detect(self, camera: str, part: str) -> Detection:
        """Estimate ``part``'s world pose; DetectionError if it is out of view or occluded."""
        _, spec = self._camera(camera)
        if part not in self.sim.cell.state.parts:
            raise NameNotFoundError("part", part, list(self.sim.cell.state.parts))
        cam, truth = self.pose(camera), self.sim.cell.part_pose(part)
        centre = truth[:3, :3] @ self._centre(part) + truth[:3, 3]
        self._in_view(camera, spec, cam, centre, part)
        self._unoccluded(camera, cam[:3, 3], centre, part)
        estimate = self._noisy(truth, spec)
        detection = Detection(
            part=part, pose=Pose.from_matrix(estimate), camera=camera, confidence=CONFIDENCE
        )
        self._remember(part, detection)
        return detection

    def _camera(self, camera: str) -> tuple[str, CameraConfig]:
        if camera not in self.cameras:
            raise NameNotFoundError("camera", camera, list(self.cameras))
        return self.cameras[camera]

    def _centre(self, part: str) -> NDArray[np.float64]:
        lo, hi = self.sim.handler.local_box[part]
        return np.asarray((lo + hi) / 2, dtype=float)

    def _in_view(
        self, camera: str, spec: CameraConfig, cam: Mat, point: NDArray[np.float64], part: str
    ) -> None:
        local = cam[:3, :3].T @ (point - cam[:3, 3])
        depth = -float(local[2])
        half_v = math.radians(spec.fov_deg) / 2
        half_h = math.atan(math.tan(half_v) * spec.resolution[0] / spec.resolution[1])
        inside = (
            NEAR <= depth <= FAR
            and abs(math.atan2(local[0], depth)) <= half_h
            and abs(math.atan2(local[1], depth)) <= half_v
        )
        if not inside:
            off_axis = math.degrees(math.atan2(math.hypot(local[0], local[1]), max(depth, 1e-9)))
            raise DetectionError(
                f"{part} is outside the field of view of {camera} ({depth:.2f} m in front, "
                f"{off_axis:.0f} degrees off its axis; the view is {spec.fov_deg:.0f} degrees high): "
                "point the camera at it first"
            )

    def _unoccluded(
        self, camera: str, origin: NDArray[np.float64], point: NDArray[np.float64], part: str
    ) -> None:
        import mujoco

        cell = self.sim.cell
        direction = point - origin
        distance = float(np.linalg.norm(direction))
        geomid = np.full(1, -1, dtype=np.int32)
        groups = np.array([0, 0, 1, 1, 0, 0], dtype=np.uint8)
        mujoco.mj_kinematics(cell.model, cell.data)
        hit = mujoco.mj_ray(cell.model, cell.data, origin, direction / distance, groups, 1, -1, geomid)
        if hit < 0 or geomid[0] < 0:
            return
        body = (
            mujoco.mj_id2name(cell.model, mujoco.mjtObj.mjOBJ_BODY, int(cell.model.geom_bodyid[geomid[0]]))
            or "world"
        )
        owner = "/".join(body.split("/")[:2])
        if owner != f"part/{part}" and hit < distance:
            raise DetectionError(f"{part} is occluded from {camera} by {owner} ({hit:.3f} m from the camera)")

    def _noisy(self, truth: Mat, spec: CameraConfig) -> Mat:
        rng = np.random.default_rng([self.sim.cell.state.seed, len(self.sim.log)])
        out = truth.copy()
        out[:3, 3] += rng.normal(0.0, spec.noise_position, 3)
        axis = rng.normal(size=3)
        angle = math.radians(rng.normal(0.0, spec.noise_angle_deg))
        out[:3, :3] = (
            Pose.from_axis_angle((0.0, 0.0, 0.0), tuple(axis), angle).rotation_matrix() @ truth[:3, :3]
        )
        return out

    def _remember(self, part: str, detection: Detection) -> None:
        state = self.sim.cell.state
        detections = dict(state.detections) | {part: Detected(pose=detection.pose, camera=detection.camera)}
        self.sim.cell.state = state.model_copy(update={"detections": detections})
