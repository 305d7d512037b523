"""Rigid poses in 3-D and on the floor plane.

Quaternions are scalar-first ``(w, x, y, z)``, MuJoCo's convention.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray


def wrap_angle(angle: float) -> float:
    """Wraps an angle to ``[-pi, pi)``.

    Args:
        angle: Angle in radians.

    Returns:
        The equivalent angle in ``[-pi, pi)``, in radians.
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def tangent_basis(normal: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Two unit vectors ``(e1, e2)`` spanning the plane normal to the unit vector ``normal``.

    ``e1`` is world x (world y where ``normal`` is near x) made normal to ``normal``; ``e2`` is
    ``normal x e1``, so ``(e1, e2, normal)`` is right-handed. Each shape (3,).
    """
    ref = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = ref - (ref @ normal) * normal
    e1 /= np.linalg.norm(e1)
    return e1, cross3(normal, e1)


def cross3(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``a x b`` of two 3-vectors, written out (``np.cross`` is slow on one small pair; same bits)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def quat_angle(q1: ArrayLike, q2: ArrayLike) -> float:
    """Returns the rotation angle between two unit quaternions.

    Args:
        q1: Quaternion ``(w, x, y, z)``, shape (4,).
        q2: Quaternion ``(w, x, y, z)``, shape (4,).

    Returns:
        The angle of the rotation taking ``q1`` to ``q2``, in ``[0, pi]`` radians.
    """
    a = np.asarray(q1, dtype=float)
    b = np.asarray(q2, dtype=float)
    dot = abs(float(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return 2.0 * math.acos(min(1.0, float(dot)))


@dataclass(frozen=True)
class Pose:
    """A rigid pose: position and orientation of a frame in a parent frame.

    Attributes:
        position: Position in metres, shape (3,).
        quaternion: Unit quaternion ``(w, x, y, z)``, shape (4,).
    """

    position: NDArray[np.float64]
    quaternion: NDArray[np.float64]

    @staticmethod
    def from_arrays(position: ArrayLike, quaternion: ArrayLike = (1.0, 0.0, 0.0, 0.0)) -> Pose:
        """Builds a pose, normalizing the quaternion.

        Args:
            position: Position in metres, shape (3,).
            quaternion: Quaternion ``(w, x, y, z)``, shape (4,); need not be normalized.

        Returns:
            The pose.
        """
        p = np.array(position, dtype=float).reshape(3)
        q = np.array(quaternion, dtype=float).reshape(4)
        q = q / np.linalg.norm(q)
        return Pose(p, q)

    @staticmethod
    def from_matrix(position: ArrayLike, rotation: ArrayLike) -> Pose:
        """Builds a pose from a position and a rotation matrix.

        Args:
            position: Position in metres, shape (3,).
            rotation: Rotation matrix, shape (3, 3) or (9,).

        Returns:
            The pose.
        """
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, np.asarray(rotation, dtype=float).reshape(9))
        return Pose.from_arrays(position, q)

    @property
    def rotation(self) -> NDArray[np.float64]:
        """The rotation matrix, shape (3, 3)."""
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, self.quaternion)
        return mat.reshape(3, 3)

    def inverse(self) -> Pose:
        """Returns the inverse transform."""
        r = self.rotation.T
        return Pose.from_matrix(-r @ self.position, r)

    def __matmul__(self, other: Pose) -> Pose:
        """Composes two poses: ``(self @ other)`` maps ``other``'s frame through ``self``."""
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, self.quaternion, other.quaternion)
        return Pose.from_arrays(self.position + self.rotation @ other.position, q)

    def transform_points(self, points: ArrayLike) -> NDArray[np.float64]:
        """Maps points from this pose's frame into its parent frame.

        Args:
            points: Points, shape (N, 3) or (3,), in metres.

        Returns:
            The transformed points, same shape as the input.
        """
        pts = np.asarray(points, dtype=float)
        return pts @ self.rotation.T + self.position


@dataclass(frozen=True)
class PlanarPose:
    """A pose of the robot base on the floor.

    Attributes:
        x: Position along the world x axis, in metres.
        y: Position along the world y axis, in metres.
        yaw: Heading about the world z axis, in radians.
    """

    x: float
    y: float
    yaw: float = 0.0

    def distance_to(self, other: PlanarPose) -> float:
        """Euclidean distance between the two positions, in metres."""
        return math.hypot(other.x - self.x, other.y - self.y)

    def yaw_error_to(self, other: PlanarPose) -> float:
        """Signed heading difference ``other.yaw - self.yaw`` wrapped to ``[-pi, pi)``, radians."""
        return wrap_angle(other.yaw - self.yaw)

    def to_local(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """World points ``xy`` (shape (N, 2), metres) in this pose's frame (x ahead, y left)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = xy[:, 0] - self.x, xy[:, 1] - self.y
        return np.column_stack([c * dx + s * dy, -s * dx + c * dy])
