"""Grasps for the other gripper that spare a chosen resting face of the modelled object.

The holding gripper covers part of the object, and a face its boxes cut is not a pose the thesis
can place (Algorithm 6). The other gripper can take the object where the holder is not and where
its own boxes stay above that face: then the face is free. Candidates are drawn on the modelled
points (the robot's own scan, tool frame of the holder), never on the object's true mesh: the
tool's z axis along the face's normal (the object's up once it rests on the face), the approach
in the face's plane in :data:`DIRECTIONS` directions, at :data:`HEIGHTS` heights above it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import Pose, tangent_basis
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.stable_pose.gripper_model import GripperModel

#: Approach directions in the face's plane.
DIRECTIONS = 16
#: Heights of the fingers' middle above the face, between the lowest and highest allowed.
HEIGHTS = 6
#: Lowest height of the fingers' middle above the face, metres: the taker's palm (half height
#: 2.4 cm) must keep clear of the face.
LOWEST = 0.03
#: Room under the object's top the fingers' middle keeps, metres.
BELOW_TOP = 0.015
#: Half the height of the slice of points the fingers close on, metres.
SLICE = 0.01
#: Deepest the tool point (between the pads, 2.25 cm behind the fingertips,
#: :data:`~placebench.stable_pose.gripper_model.FINGER_X`) goes past the slice's near side,
#: metres; a thinner slice is pinched at its middle.
REACH = 0.03
#: Widest slice the taker closes on, metres (the gripper opens to 9 cm).
MAX_WIDTH = 0.085
#: Narrowest slice the taker closes on, metres: a thinner part (a handle's rod) turns in the pads.
MIN_WIDTH = 0.02
#: The taker opens this much wider than the slice before it moves in and closes, metres (1.5 cm
#: each side: room for the model's error and the arm's as the fingers pass the slice).
OPENING = 0.03
#: Room the two grippers' boxes keep from each other, metres.
BETWEEN_GRIPPERS = 0.01
#: Room the taker's boxes keep above the face, metres.
ABOVE_FACE = 0.005
#: Room the taker's palm keeps from the modelled points, metres.
PALM_ROOM = 0.005


@dataclass(frozen=True)
class HandoverGrasp:
    """A grasp for the taking gripper.

    Attributes:
        tool: The taker's tool pose in the holder's tool frame.
        width: Width of the slice the fingers close on, metres.
        height: Height of the fingers' middle above the face, metres.
        gap: The gap the taker opens to before it moves in, metres: the gripper whose boxes were
            checked against the holder's and the face (:func:`opened_gap`).
    """

    tool: Pose
    width: float
    height: float
    gap: float


def opened_gap(width: float) -> float:
    """The taker's gap for a slice ``width`` metres wide, metres: :data:`OPENING` wider, at most open."""
    return min(width + OPENING, GRIPPER_GAP_RANGE[1])


def _axes(box: NDArray[np.float64], frame: Pose) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A box's centre and its three half-extent vectors in the frame's parent."""
    centre = frame.transform_points(0.5 * (box[0] + box[1])[None])[0]
    half = 0.5 * (box[1] - box[0])
    return centre, frame.rotation * half


def boxes_overlap(
    a: NDArray[np.float64], pose_a: Pose, b: NDArray[np.float64], pose_b: Pose, pad: float
) -> bool:
    """Whether two oriented boxes, each grown by ``pad`` on every side, overlap (separating axes).

    Args:
        a: Box ``(lower, upper)`` corners in its frame, shape (2, 3).
        pose_a: Its frame in a common frame.
        b: The other box, shape (2, 3).
        pose_b: Its frame in the common frame.
        pad: Growth of each box, metres.
    """
    ca, ea = _axes(a, pose_a)
    cb, eb = _axes(b, pose_b)
    ra, rb = pose_a.rotation, pose_b.rotation
    axes = [ra[:, i] for i in range(3)] + [rb[:, i] for i in range(3)]
    axes += [np.cross(ra[:, i], rb[:, j]) for i, j in itertools.product(range(3), repeat=2)]
    d = cb - ca
    for axis in axes:
        n = float(np.linalg.norm(axis))
        if n < 1e-9:
            continue
        u = axis / n
        reach = float(np.abs(ea.T @ u).sum() + np.abs(eb.T @ u).sum()) + 2.0 * pad
        if abs(float(d @ u)) > reach:
            return False
    return True


#: The holder's tool frame, in which the candidates are expressed.
_HOLDER = Pose.from_arrays(np.zeros(3))


def grippers_overlap(
    taker: GripperModel, tool: Pose, holder: GripperModel, pad: float = BETWEEN_GRIPPERS
) -> bool:
    """Whether any of the taker's boxes (at ``tool``, holder frame) meets one of the holder's."""
    return any(boxes_overlap(t, tool, h, _HOLDER, pad) for t in taker.boxes for h in holder.boxes)


def handover_grasps(
    points: NDArray[np.float64],
    normal: NDArray[np.float64],
    offset: float,
    holder: GripperModel,
    com: NDArray[np.float64] | None = None,
) -> list[HandoverGrasp]:
    """The taker's grasps that spare the face ``normal . p + offset = 0``, nearest the CoM first.

    Args:
        points: The modelled points, shape (N, 3), the holder's tool frame, metres.
        normal: The face's unit normal, pointing into the object (holder's tool frame).
        offset: The face plane's offset, metres.
        holder: The holding gripper's boxes (its tool frame).
        com: The centre of mass estimate, shape (3,) (the points' mean by default): a grasp
            far from it must hold the object's weight as a torque, and lets it turn out.

    Returns:
        The candidates whose boxes stay clear of the holder's and above the face, whose fingers
        close on a slice :data:`MIN_WIDTH` to :data:`MAX_WIDTH` wide and whose palm stays off the points,
        their tool points nearest ``com`` first.
    """
    pts = np.asarray(points, dtype=float)
    n = np.asarray(normal, dtype=float) / float(np.linalg.norm(normal))
    heights = pts @ n + offset
    top = float(heights.max())
    e1, e2 = tangent_basis(n)
    found: list[tuple[float, HandoverGrasp]] = []
    centre_of_mass = pts.mean(axis=0) if com is None else np.asarray(com, dtype=float)
    for level in np.linspace(LOWEST, max(LOWEST, top - BELOW_TOP), HEIGHTS):
        layer = pts[np.abs(heights - level) < SLICE]
        if len(layer) < 10:
            continue
        for theta in np.linspace(0.0, 2.0 * math.pi, DIRECTIONS, endpoint=False):
            approach = math.cos(theta) * e1 + math.sin(theta) * e2
            closing = np.cross(n, approach)
            along = layer @ approach
            near, far = float(along.min()), float(along.max())
            x0 = near + min(REACH, 0.5 * (far - near))
            between = layer[(along >= x0 - 0.055) & (along <= x0 + 0.0225)] @ closing
            if len(between) == 0:
                continue
            width = float(np.ptp(between))
            if not MIN_WIDTH <= width <= MAX_WIDTH:
                continue
            mid = 0.5 * float(between.max() + between.min())
            centre = x0 * approach + mid * closing + (float(level) - offset) * n
            tool = Pose.from_matrix(centre, np.column_stack([approach, closing, n]))
            gap = opened_gap(width)
            taker = GripperModel.for_gap(gap)
            if not taker.spared_by(tool.rotation.T @ n, float(n @ centre) + offset, ABOVE_FACE):
                continue
            if grippers_overlap(taker, tool, holder):
                continue
            local = tool.inverse().transform_points(pts)
            lo, hi = taker.boxes[0]
            if np.any(np.all((local >= lo - PALM_ROOM) & (local <= hi + PALM_ROOM), axis=1)):
                continue
            away = float(np.linalg.norm(centre - centre_of_mass))
            found.append((away, HandoverGrasp(tool, width, float(level), gap)))
    found.sort(key=lambda c: c[0])
    return [g for _, g in found]
