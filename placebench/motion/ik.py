"""Inverse kinematics of one arm's tool frame with mink, with random restarts.

Tasks: a FrameTask on the tool frame and a low-weight PostureTask toward a comfortable posture.
Limits: ConfigurationLimit (joint ranges) and, when the world has obstacles, CollisionAvoidanceLimit
between the arm's geoms and the obstacles. The QP is solved with DAQP. If the first attempt (from
the seed) does not converge, restarts from random configurations within the joint limits; a
converged solution must also be collision-free in the planning world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import mink
import numpy as np
from numpy.typing import ArrayLike, NDArray

from placebench.geometry.pose import Pose
from placebench.motion.planning_world import OBSTACLE_GROUP, PlanningWorld
from placebench.robot.limits import IK_MAX_REACH


class IKFailure(Enum):
    """Why an IK query failed."""

    UNREACHABLE = "unreachable"
    IN_COLLISION = "in_collision"
    NO_CONVERGENCE = "no_convergence"


@dataclass(frozen=True)
class IKResult:
    """Outcome of an IK query.

    Attributes:
        success: Whether a collision-free solution within tolerance was found.
        q: The arm joints (the best found if unsuccessful), shape (7,).
        position_error: Residual position error, metres.
        orientation_error: Residual orientation error, radians.
        iterations: Solver iterations over all attempts.
        attempts: Attempts made (1 + restarts).
        failure: Why it failed (None on success).
    """

    success: bool
    q: NDArray[np.float64]
    position_error: float
    orientation_error: float
    iterations: int
    attempts: int
    failure: IKFailure | None


class ArmIK:
    """mink IK for the moving arm of a :class:`PlanningWorld`.

    Args:
        world: The planning world (its model has exactly the arm's 7 joints).
        posture: Comfortable posture for the PostureTask, shape (7,); mid-range by default.
        position_tolerance: Accepted position error, metres.
        orientation_tolerance: Accepted orientation error, radians.
        max_iterations: Solver iterations per attempt.
        restarts: Random restarts after the first attempt.
        avoid_collisions: Whether to add mink's CollisionAvoidanceLimit against obstacles.
    """

    def __init__(
        self,
        world: PlanningWorld,
        posture: ArrayLike | None = None,
        position_tolerance: float = 1e-3,
        orientation_tolerance: float = math.radians(0.5),
        max_iterations: int = 40,
        restarts: int = 20,
        avoid_collisions: bool = True,
    ) -> None:
        self.world = world
        model = world.model
        self.configuration = mink.Configuration(model)
        self.frame_task = mink.FrameTask(
            frame_name=world.names.tool_frame,
            frame_type="site",
            position_cost=1.0,
            orientation_cost=0.3,
            lm_damping=1e-2,
        )
        self.posture_task = mink.PostureTask(model, cost=1e-3)
        mid = 0.5 * (world.lower + world.upper)
        self.posture = np.asarray(posture if posture is not None else mid, dtype=float)
        self.limits: list[mink.Limit] = [mink.ConfigurationLimit(model)]
        obstacles = [g for g in range(model.ngeom) if model.geom_group[g] == OBSTACLE_GROUP]
        if avoid_collisions and obstacles:
            arm_bodies = {model.body(model.jnt_bodyid[model.joint(j).id]).name for j in world.names.joints}
            arm_geoms = [
                g
                for g in range(model.ngeom)
                if model.geom_group[g] == 3 and model.body(model.geom_bodyid[g]).name in arm_bodies
            ]
            if arm_geoms:
                self.limits.append(
                    mink.CollisionAvoidanceLimit(
                        model,
                        geom_pairs=[(arm_geoms, obstacles)],
                        minimum_distance_from_collisions=0.005,
                        collision_detection_distance=0.05,
                    )
                )
        self.position_tolerance = position_tolerance
        self.orientation_tolerance = orientation_tolerance
        self.max_iterations = max_iterations
        self.restarts = restarts

    def _attempt(
        self, target: Pose, q0: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], float, float, int]:
        cfg = self.configuration
        q = np.clip(q0, self.world.lower, self.world.upper)
        cfg.update(q)
        self.frame_task.set_target(
            mink.SE3.from_rotation_and_translation(
                mink.SO3(np.asarray(target.quaternion, dtype=float)), np.asarray(target.position, dtype=float)
            )
        )
        self.posture_task.set_target(self.posture)
        pos_err = ori_err = math.inf
        it = 0
        for it in range(1, self.max_iterations + 1):  # noqa: B007 - `it` is the count returned
            err = self.frame_task.compute_error(cfg)
            pos_err, ori_err = float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:]))
            if pos_err < self.position_tolerance and ori_err < self.orientation_tolerance:
                break
            vel = mink.solve_ik(
                cfg, [self.frame_task, self.posture_task], 1.0, "daqp", damping=1e-3, limits=self.limits
            )
            cfg.integrate_inplace(vel, 1.0)
        else:
            err = self.frame_task.compute_error(cfg)
            pos_err, ori_err = float(np.linalg.norm(err[:3])), float(np.linalg.norm(err[3:]))
        return cfg.q.copy(), pos_err, ori_err, it

    def solve(self, target: Pose, seed: ArrayLike, rng: np.random.Generator) -> IKResult:
        """Arm joints that put the tool frame at ``target`` (world frame).

        Args:
            target: Desired tool-frame pose.
            seed: Starting configuration, shape (7,).
            rng: Generator of the restarts.
        """
        w = self.world
        w.tool_pose(np.asarray(seed, dtype=float))  # kinematics current for the shoulder
        shoulder = w.data.xpos[w.model.body(w.names.joints[0].replace("_joint", "_link")).id]
        q_seed = np.asarray(seed, dtype=float)
        if float(np.linalg.norm(target.position - shoulder)) > IK_MAX_REACH:
            return IKResult(False, q_seed, math.inf, math.inf, 0, 0, IKFailure.UNREACHABLE)
        best = (q_seed, math.inf, math.inf)
        iterations = 0
        converged_in_collision = False
        for attempt in range(1 + self.restarts):
            q0 = q_seed if attempt == 0 else rng.uniform(w.lower, w.upper)
            q, pe, oe, it = self._attempt(target, q0)
            iterations += it
            if pe < self.position_tolerance and oe < self.orientation_tolerance:
                if not w.in_collision(q):
                    return IKResult(True, q, pe, oe, iterations, attempt + 1, None)
                converged_in_collision = True
            if pe + 0.1 * oe < best[1] + 0.1 * best[2]:
                best = (q, pe, oe)
        failure = IKFailure.IN_COLLISION if converged_in_collision else IKFailure.NO_CONVERGENCE
        return IKResult(False, best[0], best[1], best[2], iterations, 1 + self.restarts, failure)
