"""Arm configurations that show the held object to the head camera (the thesis's Algorithm 1).

The gripper is brought to a point in front of and below the head; the views turn the wrist so the
camera sees the object from the sides (4 rotations about the approach axis), from its tip ("top")
and, tilted up, from below (4 rotations). Joint angles come from a bounded least-squares fit of the
robot's own forward kinematics (:class:`~placebench.perception.self_filter.RobotSelfModel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from placebench.perception.self_filter import RobotSelfModel
from placebench.robot.names import ArmNames, Side

#: Where the tool frame is shown, in the base frame (x ahead, z up), metres.
SHOW_POSITION = np.array([0.55, 0.0, 1.12])
#: Largest accepted position error of a view, metres, and orientation error, radians.
POSITION_TOL = 0.01
ORIENTATION_TOL = math.radians(5.0)


@dataclass(frozen=True)
class ViewPose:
    """One scanning view.

    Attributes:
        name: ``lateral0..3``, ``top`` or ``below0..3``.
        joints: The seven arm joint angles, radians.
        tool_rotation: The tool frame's orientation in the base frame, shape (3, 3).
    """

    name: str
    joints: NDArray[np.float64]
    tool_rotation: NDArray[np.float64]


def _rot(axis: str, angle: float) -> NDArray[np.float64]:
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def view_rotations(
    side: Side, lateral: int = 4, top: int = 1, below: int = 4
) -> list[tuple[str, NDArray[np.float64]]]:
    """The tool orientations of the scan, in the base frame."""
    sign = 1.0 if side is Side.RIGHT else -1.0
    # Canonical: approach axis across the view (toward the robot's other side), closing axis up.
    x0 = np.array([0.0, sign, 0.0])
    y0 = np.array([0.0, 0.0, 1.0])
    r0 = np.stack([x0, y0, np.cross(x0, y0)], axis=1)
    out = [(f"lateral{k}", r0 @ _rot("x", k * 2 * math.pi / lateral)) for k in range(lateral)]
    if top:  # the approach axis turned 60 deg toward the head: the camera sees the object's tip
        out.append(("top", _rot("z", sign * math.radians(60.0)) @ r0))
    tilt = _rot("x", sign * math.radians(45.0))
    out += [(f"below{k}", tilt @ r0 @ _rot("x", k * 2 * math.pi / below)) for k in range(below)]
    return out


def solve_view(
    robot: RobotSelfModel,
    side: Side,
    rotation: NDArray[np.float64],
    position: NDArray[np.float64],
    seed: NDArray[np.float64],
) -> NDArray[np.float64] | None:
    """Arm joints putting the tool frame at ``position`` with ``rotation`` (base frame), or None."""
    m, d = robot.model, robot.data
    names = ArmNames.of(side)
    jids = [m.joint(j).id for j in names.joints]
    qadr = np.array([m.jnt_qposadr[j] for j in jids])
    lo = np.where(m.jnt_limited[jids], m.jnt_range[jids, 0], -2 * math.pi)
    hi = np.where(m.jnt_limited[jids], m.jnt_range[jids, 1], 2 * math.pi)
    site = m.site(names.tool_frame).id
    base = m.body("base_footprint").id
    mujoco.mj_kinematics(m, d)
    base_pos = d.xpos[base].copy()
    base_rot = d.xmat[base].reshape(3, 3).copy()
    target_p = base_pos + base_rot @ position
    target_r = base_rot @ rotation

    def residual(q: NDArray[np.float64]) -> NDArray[np.float64]:
        d.qpos[qadr] = q
        mujoco.mj_kinematics(m, d)
        r = d.site_xmat[site].reshape(3, 3)
        return np.concatenate([(d.site_xpos[site] - target_p) * 5.0, (r - target_r).reshape(-1)])

    best = None
    for attempt in range(4):
        start = np.clip(
            seed + (0.0 if attempt == 0 else 0.5 * (attempt)) * np.sin(np.arange(7) + attempt),
            lo + 1e-3,
            hi - 1e-3,
        )
        sol = least_squares(residual, start, bounds=(lo, hi), xtol=1e-10, ftol=1e-10, max_nfev=400)
        res = residual(sol.x)
        pos_err = float(np.linalg.norm(res[:3])) / 5.0
        rel = d.site_xmat[site].reshape(3, 3).T @ target_r
        ang = math.acos(max(-1.0, min(1.0, (np.trace(rel) - 1.0) / 2.0)))
        if pos_err < POSITION_TOL and ang < ORIENTATION_TOL:
            best = sol.x.copy()
            break
    return best


def scan_views(
    robot: RobotSelfModel,
    side: Side,
    seed: NDArray[np.float64],
    position: NDArray[np.float64] = SHOW_POSITION,
    lateral: int = 4,
    top: int = 1,
    below: int = 4,
) -> list[ViewPose]:
    """The feasible views of a scan (views the arm cannot reach are left out)."""
    views = []
    start = np.asarray(seed, dtype=float)
    q = start
    for name, rotation in view_rotations(side, lateral, top, below):
        sol = solve_view(robot, side, rotation, position, q)
        if sol is None and q is not start:
            sol = solve_view(robot, side, rotation, position, start)
        if sol is not None:
            views.append(ViewPose(name, sol, rotation))
            q = sol
    return views
