"""Whether the arms, where they reach beyond the base's square, clear what was seen on a drive.

The base's square (:mod:`~placebench.motion.base_sweep`) and the carried object
(:mod:`~placebench.motion.carried_sweep`) are checked on every leg of a drive, but the arms in
their carrying posture reach past the square's sides too. Driven at a heading other than along
its path, the base swung an elbow into a shelf's board (``full`` trial 166, the ``best`` stack,
at da3903a). :class:`ArmSweep` sets the robot's own model (:class:`~placebench.perception.
self_filter.RobotSelfModel`, from its joint states) at each of a drive's base poses and measures
the seen points near each arm geom that reaches beyond the square.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.geometry.pose import PlanarPose
from placebench.motion.base_sweep import BASE_HALF_SIDE
from placebench.perception.self_filter import RobotSelfModel
from placebench.robot.names import BASE_JOINTS
from placebench.robot.sensors import JointStates

#: Poses of a drive are measured at most this far apart, metres and radians.
POSE_STEP = (0.02, math.radians(2.0))


def thinned(poses: NDArray[np.float64], step: tuple[float, float] = POSE_STEP) -> NDArray[np.float64]:
    """The poses ``(x, y, yaw)`` (shape (N, 3)) at most ``step`` apart, the first and last kept."""
    keep = [0]
    for k in range(1, len(poses)):
        last = poses[keep[-1]]
        if math.dist(poses[k, :2], last[:2]) >= step[0] or abs(poses[k, 2] - last[2]) >= step[1]:
            keep.append(k)
    if keep[-1] != len(poses) - 1:
        keep.append(len(poses) - 1)
    return poses[keep]


class ArmSweep:
    """The arms' collision geoms that reach beyond the base's square, against the seen points.

    Args:
        states: The robot's joint states (the arms in the posture they keep on the drive).
        seen: Every point seen, world frame, shape (M, 3), metres.
        margin: Room kept, metres.
    """

    def __init__(self, states: JointStates, seen: NDArray[np.float64], margin: float) -> None:
        self._self = RobotSelfModel()
        self._self.update(states)
        m = self._self.model
        self._margin = margin
        base = PlanarPose(*(float(q) for q in self._self.arm_positions(BASE_JOINTS)))
        arms = [g for g in self._self.geoms if (m.body(m.geom_bodyid[g]).name or "")[:2] in ("l_", "r_")]
        centres = self._self.geom_positions(arms)
        local = base.to_local(centres[:, :2])
        out = np.max(np.abs(local), axis=1) + m.geom_rbound[arms] > BASE_HALF_SIDE
        self.geoms = np.asarray(arms, dtype=int)[out]
        pts = np.asarray(seen, dtype=float).reshape(-1, 3)
        if len(self.geoms):
            z, r = centres[out, 2], m.geom_rbound[self.geoms] + margin
            pts = pts[(pts[:, 2] >= float(np.min(z - r))) & (pts[:, 2] <= float(np.max(z + r)))]
            # What lies where the arms are now is no obstacle to them (a point the self-filter left).
            pts = pts[self._self.signed_distance(pts, self.geoms) >= margin]
        self._tree = cKDTree(pts) if len(pts) and len(self.geoms) else None

    def clear(self, poses: NDArray[np.float64]) -> bool:
        """Whether every such geom keeps the margin from every seen point at every base pose.

        Args:
            poses: Base poses ``(x, y, yaw)``, shape (N, 3) (measured :data:`POSE_STEP` apart).
        """
        if self._tree is None:
            return True
        rbound = self._self.model.geom_rbound[self.geoms] + self._margin
        for pose in thinned(np.asarray(poses, dtype=float).reshape(-1, 3)):
            self._self.set_arm(BASE_JOINTS, pose)  # the base's joints, the arms as they are
            near = self._tree.query_ball_point(self._self.geom_positions(self.geoms), rbound)
            for g, idx in zip(self.geoms, near, strict=True):
                if idx and np.any(self._self.signed_distance(self._tree.data[idx], [g]) < self._margin):
                    return False
        return True
