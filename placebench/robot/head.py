"""The head: pan and tilt, and pointing the Kinect's optical axis at a point."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from placebench.constants import DRIVER, DriverTolerance
from placebench.exceptions import ModelError
from placebench.robot.frames import WORLD_FRAME, frame_pose
from placebench.robot.joint_group import JointGroup
from placebench.robot.names import (
    HEAD_CAMERA,
    HEAD_PAN_BODY,
    HEAD_PAN_JOINT,
    HEAD_TILT_BODY,
    HEAD_TILT_JOINT,
)
from placebench.sim.mjcf import element_id
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class LookResult:
    """Outcome of a look-at command.

    Attributes:
        pan: Commanded pan angle, in radians.
        tilt: Commanded tilt angle, in radians.
        feasible: Whether the angles lie within the joint limits (else they were clipped).
        reached: Whether the head reached the commanded angles (always False for ``wait=False``
            unless already there).
        axis_error: Angle between the optical axis and the direction to the target, in radians,
            at the end of the call.
    """

    pan: float
    tilt: float
    feasible: bool
    reached: bool
    axis_error: float


class Head:
    """The head part of the driver.

    The look-at solution is exact for the PR2's geometry (pan about z, tilt about y, camera
    offset from both axes, optical axis parallel to the tilt link's x axis); offsets are read from
    the model.
    """

    def __init__(self, sim: Simulation, tolerance: DriverTolerance = DRIVER) -> None:
        self._sim = sim
        self._tol = tolerance
        m = sim.model
        self.joints = JointGroup(m, [HEAD_PAN_JOINT, HEAD_TILT_JOINT])
        self._pan_body = element_id(m, mujoco.mjtObj.mjOBJ_BODY, HEAD_PAN_BODY)
        self._tilt_body = element_id(m, mujoco.mjtObj.mjOBJ_BODY, HEAD_TILT_BODY)
        self.camera_id = element_id(m, mujoco.mjtObj.mjOBJ_CAMERA, HEAD_CAMERA)
        if int(m.cam_bodyid[self.camera_id]) != self._tilt_body:
            raise ModelError(f"camera {HEAD_CAMERA!r} must be attached to {HEAD_TILT_BODY!r}")
        cam_mat = np.zeros(9)
        mujoco.mju_quat2Mat(cam_mat, m.cam_quat[self.camera_id])
        axis = -cam_mat.reshape(3, 3)[:, 2]
        if not np.allclose(axis, [1.0, 0.0, 0.0], atol=1e-6):
            raise ModelError(f"camera {HEAD_CAMERA!r} must look along {HEAD_TILT_BODY} +x")
        self._cam_pos = m.cam_pos[self.camera_id].copy()
        self._pan_pos = m.body_pos[self._pan_body].copy()
        self._tilt_pos = m.body_pos[self._tilt_body].copy()
        self._parent = int(m.body_parentid[self._pan_body])

    def angles(self) -> tuple[float, float]:
        """Current (pan, tilt), in radians."""
        q = self.joints.positions(self._sim.data)
        return float(q[0]), float(q[1])

    def solve_look_at(self, point_world: ArrayLike) -> tuple[float, float, bool]:
        """Pan and tilt that put a world point on the optical axis.

        Args:
            point_world: Target in the world frame, shape (3,), in metres.

        Returns:
            ``(pan, tilt, feasible)``; infeasible angles are clipped into the joint limits.
        """
        d = self._sim.data
        parent_pos = d.xpos[self._parent]
        parent_rot = d.xmat[self._parent].reshape(3, 3)
        v = parent_rot.T @ (np.asarray(point_world, dtype=float) - parent_pos) - self._pan_pos
        r = math.hypot(v[0], v[1])
        cy = float(self._cam_pos[1])
        feasible = r > abs(cy) + 1e-6
        pan = math.atan2(v[1], v[0]) - (math.asin(cy / r) if feasible else 0.0)
        c, s = math.cos(pan), math.sin(pan)
        u = np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]]) - self._tilt_pos
        rho = math.hypot(u[0], u[2])
        cz = float(self._cam_pos[2])
        if rho > abs(cz) + 1e-6:
            tilt = math.asin(cz / rho) - math.atan2(u[2], u[0])
        else:
            feasible, tilt = False, 0.0
        q = np.array([pan, tilt])
        clipped = self.joints.clip(q)
        feasible = feasible and bool(np.allclose(q, clipped))
        return float(clipped[0]), float(clipped[1]), feasible

    def axis_error(self, point_world: ArrayLike) -> float:
        """Angle between the optical axis and the ray from the camera to a world point, radians."""
        d = self._sim.data
        pos = d.cam_xpos[self.camera_id]
        axis = -d.cam_xmat[self.camera_id].reshape(3, 3)[:, 2]
        ray = np.asarray(point_world, dtype=float) - pos
        cosang = float(np.dot(axis, ray) / (np.linalg.norm(ray) + 1e-12))
        return math.acos(max(-1.0, min(1.0, cosang)))

    def move_to(self, pan: float, tilt: float, timeout: float = 3.0, wait: bool = True) -> bool:
        """Commands pan and tilt angles; returns whether they were reached."""
        target = self.joints.clip(np.array([pan, tilt]))
        self.joints.command(self._sim.data, target)

        def reached() -> bool:
            err = np.abs(self.joints.positions(self._sim.data) - target)
            vel = np.abs(self.joints.velocities(self._sim.data))
            return bool(np.all(err < self._tol.head_angle) and np.all(vel < 0.02))

        if wait:
            return self._sim.run_until(reached, timeout)
        return reached()

    def look_at(
        self, point: ArrayLike, frame: str = WORLD_FRAME, timeout: float = 3.0, wait: bool = True
    ) -> LookResult:
        """Points the Kinect's optical axis at a point.

        Args:
            point: The target, shape (3,), in metres, expressed in ``frame``.
            frame: ``"world"`` or the name of a site, body or camera of the model.
            timeout: Simulated seconds allowed for the motion.
            wait: If False, commands the angles and returns at once.

        Returns:
            The look-at result.
        """
        d = self._sim.data
        p_world = frame_pose(self._sim.model, d, frame).transform_points(np.asarray(point, float))
        pan, tilt, feasible = self.solve_look_at(p_world)
        reached = self.move_to(pan, tilt, timeout=timeout, wait=wait)
        mujoco.mj_kinematics(self._sim.model, d)
        mujoco.mj_camlight(self._sim.model, d)
        return LookResult(pan, tilt, feasible, reached, self.axis_error(p_world))
