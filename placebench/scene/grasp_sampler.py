"""Sampling a grasp of an object by the PR2's parallel gripper, from the object's true mesh.

A grasp is the object's pose in the tool frame (``r_gripper_tool_frame`` convention: x from the
palm toward the finger tips, y the closing direction, z completing the frame). A candidate is kept
when, over the finger-tip pads' footprint, the object's width fits the gripper's gap with margin,
both pads touch material, and no part of the object is inside the palm or the finger bars. Scene
generation (not the pipeline) uses this: it reads the true mesh.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from placebench.exceptions import PlacebenchError
from placebench.geometry.pose import Pose
from placebench.scene.ground_truth import random_quaternion

#: Half extents of a finger-tip pad's contact face in the tool frame (x along, z across), metres.
PAD_HALF_X = 0.0225
PAD_HALF_Z = 0.011
#: Widest object the fingers may close on, leaving room to open around it, metres.
MAX_WIDTH = 0.086
#: Narrowest object width the fingers hold reliably, metres.
MIN_WIDTH = 0.01
#: The palm's front face lies this far behind the tool frame (tool x), metres.
PALM_FRONT_X = -0.055
#: Points of the object must stay this far in front of the palm, metres.
PALM_CLEARANCE = 0.006


class GraspSamplingError(PlacebenchError):
    """No feasible grasp was found for an object."""


@dataclass(frozen=True)
class Grasp:
    """A grasp: the object's pose in the tool frame and the finger gap it needs.

    Attributes:
        object_in_tool: Pose of the object frame in the tool frame.
        width: Object width between the pads, metres.
    """

    object_in_tool: Pose
    width: float


def _surface_points(
    mesh: trimesh.Trimesh, rng: np.random.Generator, count: int = 6000
) -> NDArray[np.float64]:
    seed = int(rng.integers(0, 2**31 - 1))
    pts, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
    return np.vstack([np.asarray(pts), np.asarray(mesh.vertices)])


def evaluate(points_tool: NDArray[np.float64], center_y: float) -> tuple[float, float] | None:
    """Width and centre of a grasp whose object points are given in the tool frame, or None.

    Args:
        points_tool: Object surface points in the tool frame, shape (N, 3).
        center_y: Where across the closing direction the fingers straddle the object, metres;
            material farther than half the largest gap from it is outside the fingers.

    Returns:
        ``(width, mid_y)``: the gap the pads close to and the y of its middle.
    """
    x, y, z = points_tool[:, 0], points_tool[:, 1], points_tool[:, 2]
    in_pad = (np.abs(x) <= PAD_HALF_X) & (np.abs(z) <= PAD_HALF_Z)
    window = in_pad & (np.abs(y - center_y) <= MAX_WIDTH / 2)
    if window.sum() < 20:
        return None
    ymax, ymin = float(y[window].max()), float(y[window].min())
    width = ymax - ymin
    if not MIN_WIDTH <= width <= MAX_WIDTH:
        return None
    # Both pads must press on material across a good part of their face.
    if (window & (y > ymax - 0.003)).sum() < 5 or (window & (y < ymin + 0.003)).sum() < 5:
        return None
    mid = 0.5 * (ymax + ymin)
    # No material inside the pads or the fingers just outside the contact faces.
    around = (np.abs(x) <= PAD_HALF_X + 0.004) & (np.abs(z) <= PAD_HALF_Z + 0.004)
    finger = ((y > ymax + 1e-4) & (y < ymax + 0.03)) | ((y < ymin - 1e-4) & (y > ymin - 0.03))
    if np.any(around & finger):
        return None
    # Nothing behind the pads where the palm and the finger bars are.
    behind = x < PALM_FRONT_X + PALM_CLEARANCE
    if np.any(behind & (np.abs(y - mid) < 0.06) & (np.abs(z) < 0.035)):
        return None
    return width, mid


def _candidate_rotation(axes: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.float64]:
    """A random rotation taking object coordinates to tool coordinates.

    Mostly aligned with the object's bounding-box axes (closing along one axis, approaching along
    another, random signs), then turned about the closing axis by up to 60 deg (so the pads stay
    flush with flat faces), about the approach axis by up to 5 deg, and tilted by a few degrees;
    sometimes uniformly random.
    """
    if rng.random() < 0.2:
        return Pose.from_arrays(np.zeros(3), random_quaternion(rng)).rotation
    order = rng.permutation(3)
    signs = rng.choice([-1.0, 1.0], size=2)
    approach = axes[:, order[0]] * signs[0]
    closing = axes[:, order[1]] * signs[1]
    third = np.cross(approach, closing)
    rot = np.stack([approach, closing, third])  # rows: tool axes in object coordinates
    roll = math.radians(float(rng.uniform(-5.0, 5.0)))
    c, s_ = math.cos(roll), math.sin(roll)
    roll_about_x = np.array([[1.0, 0.0, 0.0], [0.0, c, -s_], [0.0, s_, c]])
    turn = math.radians(float(rng.uniform(-60.0, 60.0)))
    c, s_ = math.cos(turn), math.sin(turn)
    turn_about_y = np.array([[c, 0.0, s_], [0.0, 1.0, 0.0], [-s_, 0.0, c]])
    tilt = Pose.from_arrays(np.zeros(3), np.concatenate([[1.0], rng.normal(scale=0.01, size=3)])).rotation
    return tilt @ roll_about_x @ turn_about_y @ rot


def sample_grasp(
    mesh: trimesh.Trimesh, rng: np.random.Generator, tries: int = 1500, com: NDArray[np.float64] | None = None
) -> Grasp:
    """Samples a random feasible grasp of a mesh.

    The closing direction, the rotation about the approach axis and the position along the
    object are random (from ``rng``); the grasp depth keeps the palm clear of the object, and the
    object is centred between the pads.

    Args:
        mesh: The object's mesh, object frame.
        rng: Random generator.
        tries: Candidates to try.
        com: The object's centre of mass (object frame); the mesh centroid by default.

    Raises:
        GraspSamplingError: If no candidate out of ``tries`` is feasible.
    """
    pts = _surface_points(mesh, rng)
    center = np.asarray(mesh.bounds.mean(axis=0))
    com_obj = np.asarray(mesh.center_mass if com is None else com, dtype=float)
    axes = np.eye(3)
    for _ in range(tries):
        rot = _candidate_rotation(axes, rng)
        local = (pts - center) @ rot.T
        lo, hi = local.min(axis=0), local.max(axis=0)
        # Where along the object (the tool z axis): near the centre of mass, where the grip holds
        # best, spread over the middle of the object.
        com = rot @ (com_obj - center)
        spread = 0.25 * (hi[2] - lo[2])
        z_off = float(np.clip(rng.normal(com[2], spread), lo[2] * 0.8, hi[2] * 0.8))
        local = local - np.array([0.0, 0.0, z_off])
        com = com - np.array([0.0, 0.0, z_off])
        # Depth: put the object's near end (toward the palm) a random distance in front of it.
        near = (np.abs(local[:, 1]) < 0.06) & (np.abs(local[:, 2]) < 0.035)
        if not near.any():
            continue
        back = float(local[near, 0].min())
        # Depth: the pads over the centre of mass if the palm allows, else as deep as it allows.
        limit = PALM_FRONT_X + PALM_CLEARANCE
        shift = min(float(com[0]) + float(rng.normal(0.0, 0.005)), back - limit)
        local[:, 0] -= shift
        in_pad = np.flatnonzero((np.abs(local[:, 0]) <= PAD_HALF_X) & (np.abs(local[:, 2]) <= PAD_HALF_Z))
        if in_pad.size < 20:
            continue
        # Straddle the whole cross-section under the pads, or a part of it around a random point
        # (a rim, a handle, one side).
        ys = local[in_pad, 1]
        center_y = 0.5 * float(ys.max() + ys.min()) if rng.random() < 0.5 else float(rng.choice(ys))
        found = evaluate(local, center_y)
        if found is None:
            continue
        width, mid = found
        local[:, 1] -= mid
        # local = rot @ (p - center) - shift, so the object's pose in the tool frame is
        # (rotation rot, position -rot @ center - shift).
        shift = rot @ (pts[0] - center) - local[0]
        position = -(rot @ center) - shift
        return Grasp(Pose.from_matrix(position, rot), width)
    raise GraspSamplingError(
        f"no feasible grasp in {tries} tries (object extents {np.round(mesh.extents, 3).tolist()} m; "
        f"the gripper holds widths {MIN_WIDTH}-{MAX_WIDTH} m)"
    )
