"""Resolving named frames (world, bodies, sites, cameras) of the robot model to world poses."""

from __future__ import annotations

import mujoco
import numpy as np

from placebench.exceptions import MissingElementError
from placebench.geometry.pose import Pose

WORLD_FRAME = "world"


def frame_pose(model: mujoco.MjModel, data: mujoco.MjData, frame: str) -> Pose:
    """World pose of a named frame: ``"world"``, a site, a body or a camera (in that order).

    Args:
        model: The model.
        data: Data with current kinematics.
        frame: The frame's name.

    Returns:
        The frame's pose in the world.

    Raises:
        MissingElementError: If no site, body or camera has that name.
    """
    if frame == WORLD_FRAME:
        return Pose.from_arrays(np.zeros(3))
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, frame)
    if sid >= 0:
        return Pose.from_matrix(data.site_xpos[sid], data.site_xmat[sid])
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, frame)
    if bid >= 0:
        return Pose.from_arrays(data.xpos[bid], data.xquat[bid])
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, frame)
    if cid >= 0:
        return Pose.from_matrix(data.cam_xpos[cid], data.cam_xmat[cid])
    names = [WORLD_FRAME]
    for kind, n in ((mujoco.mjtObj.mjOBJ_SITE, model.nsite), (mujoco.mjtObj.mjOBJ_BODY, model.nbody)):
        names += [mujoco.mj_id2name(model, kind, i) or "" for i in range(n)]
    raise MissingElementError("frame", frame, [x for x in names if x])
