"""Whether what the holding gripper carries clears what was seen on a base drive.

The base planner keeps the base's disc and square clear of the seen points
(:mod:`~placebench.motion.base_sweep`), but the held object rides beside the base, about 0.55 m
to its side and 0.3 m ahead of its centre, where neither reaches. Driving in to a table, it
pushed what stood near the table's edge (``clutter`` level 12, the ``best`` stack: trials 30,
164 and 169). :class:`CarriedShape` is the modelled object's outline in the base frame (its
convex hull's (x, y), from the holding arm's tool pose and the object model, both the robot's
own knowledge) and its height band; :meth:`CarriedShape.clear` checks it at a drive's base poses
against the seen points within the band.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError, cKDTree

from placebench.geometry.pose import PlanarPose, Pose
from placebench.motion.arm_sweep import ArmSweep

#: Room the carried object keeps from every seen point on a drive, metres: the base's tracking
#: error on a leg, the model's error and the seen points' noise.
CARRIED_MARGIN = 0.03


@dataclass(frozen=True)
class CarriedShape:
    """The carried object's outline in the base frame and the heights it spans.

    Attributes:
        normals: Outward unit normals of the outline's edges, shape (K, 2), base frame.
        offsets: Their offsets, shape (K,): a point ``p`` is inside where ``normals @ p + offsets
            <= 0`` for every edge, metres.
        centre: The outline's vertex mean, shape (2,), base frame, metres.
        radius: Distance from ``centre`` to its farthest vertex, metres.
        z_low: Lowest height of the object, world frame, metres.
        z_high: Highest height, metres.
    """

    normals: NDArray[np.float64]
    offsets: NDArray[np.float64]
    centre: NDArray[np.float64]
    radius: float
    z_low: float
    z_high: float

    @staticmethod
    def of(points: NDArray[np.float64], tool: Pose, base: PlanarPose) -> CarriedShape | None:
        """The shape of ``points`` carried at tool pose ``tool`` with the base at ``base``.

        Args:
            points: The model's hull vertices, tool frame, shape (N, 3), metres.
            tool: The holding gripper's tool pose, world frame.
            base: The base's pose.

        Returns:
            The shape; None where the points span no outline in (x, y).
        """
        if len(points) < 3:
            return None
        world = tool.transform_points(np.asarray(points, dtype=float).reshape(-1, 3))
        local = base.to_local(world[:, :2])
        try:
            hull = ConvexHull(local)
        except QhullError:  # collinear in (x, y)
            return None
        centre = local[hull.vertices].mean(axis=0)
        radius = float(np.max(np.linalg.norm(local[hull.vertices] - centre, axis=1)))
        return CarriedShape(
            hull.equations[:, :2].copy(),
            hull.equations[:, 2].copy(),
            centre,
            radius,
            float(world[:, 2].min()),
            float(world[:, 2].max()),
        )

    def obstacles(self, seen: NDArray[np.float64], margin: float = CARRIED_MARGIN) -> NDArray[np.float64]:
        """The (x, y), shape (P, 2), of the seen points within the object's heights grown by ``margin``.

        Args:
            seen: The seen points, world frame, shape (M, 3), metres.
            margin: Room kept above and below, metres.
        """
        pts = np.asarray(seen, dtype=float).reshape(-1, 3)
        band = (pts[:, 2] >= self.z_low - margin) & (pts[:, 2] <= self.z_high + margin)
        return pts[band, :2]

    def covers(
        self, xy: NDArray[np.float64], base: PlanarPose, margin: float = CARRIED_MARGIN
    ) -> NDArray[np.bool_]:
        """Which points the outline, grown by ``margin``, covers with the base at ``base``.

        Args:
            xy: World (x, y), shape (P, 2), metres.
            base: The base's pose.
            margin: Room kept, metres.

        Returns:
            Shape (P,).
        """
        local = base.to_local(xy)
        return np.asarray(np.max(local @ self.normals.T + self.offsets, axis=1, initial=-np.inf) < margin)

    def clear(self, poses: NDArray[np.float64], tree: cKDTree | None, margin: float = CARRIED_MARGIN) -> bool:
        """Whether the outline, grown by ``margin``, misses every point at every base pose.

        Args:
            poses: Base poses ``(x, y, yaw)``, shape (N, 3).
            tree: A tree of :meth:`obstacles` (None: nothing seen in the band).
            margin: Room kept, metres.
        """
        if tree is None:
            return True
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        u, v = self.centre
        centres = poses[:, :2] + np.column_stack([c * u - s * v, s * u + c * v])
        near = tree.query_ball_point(centres, self.radius + margin)
        for (x, y, yaw), idx in zip(poses, near, strict=True):
            if idx and np.any(self.covers(tree.data[idx], PlanarPose(x, y, yaw), margin)):
                return False
        return True


@dataclass(frozen=True)
class CarriedCheck:
    """A :class:`CarriedShape` and the seen points in its band, for the checks of one drive.

    Attributes:
        shape: The carried object's shape.
        tree: A tree of the seen points' (x, y) within its band (None: none).
        arms: The arms' check, for the legs (None: not checked).
    """

    shape: CarriedShape
    tree: cKDTree | None
    arms: ArmSweep | None = None

    @staticmethod
    def of(
        points: NDArray[np.float64],
        tool: Pose,
        base: PlanarPose,
        seen: NDArray[np.float64],
        arms: ArmSweep | None = None,
    ) -> CarriedCheck | None:
        """The check of :meth:`CarriedShape.of` ``(points, tool, base)`` against ``seen``.

        Args:
            points: The model's hull vertices, tool frame, shape (N, 3), metres.
            tool: The holding gripper's tool pose, world frame.
            base: The base's pose.
            seen: Every point seen, world frame, shape (M, 3), metres.
            arms: The arms' check, made against the same points; None: not checked.

        Returns:
            The check; None where the points span no outline in (x, y).
        """
        shape = CarriedShape.of(points, tool, base)
        if shape is None:
            return None
        obstacles = shape.obstacles(seen)
        # What lies where the object is now is the object (a point the hands' filter left) or was
        # seen there before it came: no obstacle to it.
        obstacles = obstacles[~shape.covers(obstacles, base)]
        return CarriedCheck(shape, cKDTree(obstacles) if len(obstacles) else None, arms)

    def clear(self, poses: NDArray[np.float64]) -> bool:
        """Whether the object and the arms miss every seen point at every base pose, (N, 3).

        The arms are checked where :attr:`arms` is given.
        """
        if not self.shape.clear(poses, self.tree):
            return False
        return self.arms is None or self.arms.clear(poses)

    def clear_at(self, goal: PlanarPose) -> bool:
        """Whether the object misses every seen point with the base at ``goal``.

        The arms are not checked: at a goal reached at the heading planned, they are where the
        base planner's clearance kept them before.
        """
        return self.shape.clear(np.array([[goal.x, goal.y, goal.yaw]]), self.tree)
