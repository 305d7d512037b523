"""From a stable pose and a surface point to gripper poses (the thesis's Algorithm 11).

A stable pose fixes where the support frame sits in the tool frame
(:attr:`~placebench.stable_pose.stable_pose.StablePose.tool_in_support`). Putting the support
frame on a surface point, its z axis along the surface normal, and turning it about that normal by
a roll angle gives one tool pose that sets the object down in that pose; the thesis tries 10 rolls.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.pose import Pose, tangent_basis
from placebench.stable_pose.stable_pose import StablePose


def surface_frame(point: ArrayLike, normal: ArrayLike, roll: float) -> Pose:
    """A frame at ``point`` with z along ``normal``, turned by ``roll`` about it from world x."""
    z = np.asarray(normal, dtype=float)
    z = z / np.linalg.norm(z)
    x0, y0 = tangent_basis(z)
    x = math.cos(roll) * x0 + math.sin(roll) * y0
    return Pose.from_matrix(np.asarray(point, dtype=float), np.stack([x, np.cross(z, x), z], axis=1))


def placement_tool_pose(
    pose: StablePose, point: ArrayLike, normal: ArrayLike, roll: float, lift: float = 0.0
) -> Pose:
    """The tool pose that rests the object in ``pose`` on ``point``, ``lift`` metres above it.

    Args:
        pose: The stable pose (tool frame).
        point: Surface point for the support frame's origin (the CoM's projection), shape (3,).
        normal: Surface normal (up), shape (3,).
        roll: Rotation about the normal, radians.
        lift: Height of the object's support face above the surface, metres.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    frame = surface_frame(np.asarray(point, dtype=float) + lift * n, n, roll)
    return frame @ pose.tool_in_support


def order_rolls(
    pose: StablePose,
    point: NDArray[np.float64],
    normal: NDArray[np.float64],
    rolls: tuple[float, ...],
    shoulder: NDArray[np.float64],
) -> list[float]:
    """The rolls sorted by how well the gripper then points away from the shoulder (best first).

    A PR2 reaches a point most easily with its gripper pointing along the line from its shoulder;
    the order changes which candidate is tried first, never which are tried.
    """
    away = point[:2] - shoulder[:2]
    away = away / max(float(np.linalg.norm(away)), 1e-9)

    def misalignment(roll: float) -> float:
        approach = placement_tool_pose(pose, point, normal, roll).rotation[:, 0]
        flat = approach[:2]
        norm = float(np.linalg.norm(flat))
        if norm < 1e-6:  # pointing straight down or up: any roll is as good
            return 0.0
        return -float(flat @ away) / norm

    return sorted(rolls, key=misalignment)
