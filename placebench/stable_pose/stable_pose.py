"""The plug-in point ``stable_pose``: the StablePose result and the algorithm base class."""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.exceptions import PlacebenchError
from placebench.geometry.errors import DegenerateGeometryError
from placebench.geometry.hull import convex_hull_2d, points_in_polygon
from placebench.geometry.pose import Pose, tangent_basis
from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel

#: Points within this distance of a support plane belong to its support polygon, metres.
SUPPORT_TOLERANCE = 0.003


class StablePoseError(PlacebenchError):
    """A stable-pose algorithm could not run on its input (a named, recorded failure)."""


@dataclass(frozen=True)
class StablePose:
    """One candidate resting pose of the held object, in the tool frame.

    Attributes:
        normal: Unit normal of the support plane pointing into the object (the direction the
            table pushes), shape (3,).
        offset: Plane offset: ``normal . p + offset = 0`` on the plane; the object lies where it
            is >= 0.
        polygon: Support polygon vertices on the plane, shape (K, 3), tool frame.
        com: The centre-of-mass estimate used, shape (3,).
        score: Algorithm-specific ranking score (higher is better).
        support_in_tool: Pose of the support frame in the tool frame: origin at the projection of
            the centre of mass onto the plane, z along ``normal``. Placing the support frame on
            the table (z up) gives the tool pose that sets the object down in this pose.
    """

    normal: NDArray[np.float64]
    offset: float
    polygon: NDArray[np.float64]
    com: NDArray[np.float64]
    score: float
    support_in_tool: Pose

    @property
    def tool_in_support(self) -> Pose:
        """The tool frame's pose relative to the support frame."""
        return self.support_in_tool.inverse()


def support_frame(normal: ArrayLike, offset: float, com: ArrayLike) -> Pose:
    """The support frame: origin at the CoM's projection on the plane, z along the normal."""
    z = np.asarray(normal, dtype=float)
    z = z / np.linalg.norm(z)
    c = np.asarray(com, dtype=float)
    origin = c - (float(z @ c) + offset) * z
    x, y = tangent_basis(z)
    return Pose.from_matrix(origin, np.stack([x, y, z], axis=1))


def make_pose(
    points: NDArray[np.float64],
    normal: ArrayLike,
    com: ArrayLike,
    score: float,
    tolerance: float = SUPPORT_TOLERANCE,
    offset: float | None = None,
) -> StablePose | None:
    """A candidate from a plane normal, pushed against the points (the plane supports them).

    The offset is chosen so the plane touches the lowest point along ``-normal`` unless given;
    the support polygon is the 2-D hull of the points within ``tolerance`` of the plane. Returns
    None when the support is degenerate (fewer than 3 non-collinear contact points).
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    heights = points @ n
    d = -float(heights.min()) if offset is None else offset
    contact = points[heights + d < tolerance]
    frame = support_frame(n, d, com)
    inv = frame.inverse()
    local = inv.transform_points(contact)[:, :2]
    try:
        hull2 = convex_hull_2d(local)
    except DegenerateGeometryError:
        return None
    polygon = frame.transform_points(np.column_stack([hull2, np.zeros(len(hull2))]))
    return StablePose(n, d, polygon, np.asarray(com, dtype=float), float(score), frame)


def com_inside(pose: StablePose) -> bool:
    """Whether the CoM projects inside the support polygon."""
    local = pose.support_in_tool.inverse().transform_points(pose.polygon)[:, :2]
    return bool(points_in_polygon(np.zeros((1, 2)), local)[0])


def stability_margin_2d(polygon: NDArray[np.float64]) -> float:
    """Signed distance from the origin to the edges of a CCW convex polygon (> 0 inside)."""
    best = np.inf
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0), strict=True):
        e = b - a
        length = float(np.linalg.norm(e))
        if length < 1e-12:
            continue
        inward = np.array([-e[1], e[0]]) / length
        best = min(best, float(-(a @ inward)))
    return float(best)


class StablePoseAlgorithm(abc.ABC):
    """Plug-in point ``stable_pose``: rank the ways the modelled object can rest on a plane."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """Ranked candidates (best first); may be empty.

        Args:
            model: The robot's model of the held object (tool frame).
            gripper: The gripper's boxes (tool frame), which the support plane must spare.

        Raises:
            StablePoseError: If the input is unusable for this algorithm.
        """
