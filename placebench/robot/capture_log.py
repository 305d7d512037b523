"""The judge's record of what each head capture saw, with the simulator's per-pixel labels.

A stage's :class:`~placebench.robot.kinect.DepthFrame` carries no labels. Where the judge needs
them (the object-model metrics: which model points are the object's), the world is built with a
:class:`CaptureLog`: the robot interface writes each near-mode capture's points, the geom each
point's ray hit, and both tool poses into it, and only the judge holds the log. Model points are
captured points moved into the tool frame, so each one's label is the label of the logged point
it coincides with (:meth:`CaptureLog.labels_in_tool`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.geometry.pose import Pose
from placebench.robot.names import Side

#: A model point within this distance of a logged point is that point, metres.
MATCH = 1e-6


@dataclass(frozen=True)
class LoggedCapture:
    """One capture as the judge sees it.

    Attributes:
        points: Valid points, world frame, shape (N, 3).
        labels: Geom hit by each point's ray, shape (N,).
        tool_poses: Both tool frames' poses at the capture.
    """

    points: NDArray[np.float64]
    labels: NDArray[np.int32]
    tool_poses: dict[Side, Pose]


class CaptureLog:
    """Labelled captures, for the judge only."""

    def __init__(self) -> None:
        self.captures: list[LoggedCapture] = []

    def record(self, capture: LoggedCapture) -> None:
        """Adds a capture."""
        self.captures.append(capture)

    def labels_in_tool(self, side: Side, points: NDArray[np.float64]) -> NDArray[np.int32]:
        """The label of each of ``points`` (tool frame of ``side``, shape (M, 3)); -1 where unknown."""
        labels = np.full(len(points), -1, dtype=np.int32)
        for c in self.captures:
            if len(c.points) == 0 or len(points) == 0:
                continue
            local = c.tool_poses[side].inverse().transform_points(c.points)
            dist, idx = cKDTree(local).query(points, distance_upper_bound=MATCH)
            hit = np.isfinite(dist) & (labels < 0)
            labels[hit] = c.labels[idx[hit]]
        return labels
