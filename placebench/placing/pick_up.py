"""Picking a set-down object up again from above (the moves of ``recover=pick-up``).

The arm is at its carrying joints, the gripper empty, the object standing on the surface. The
first grasp of :func:`~placebench.placing.top_grasp.top_grasps` whose grasp and pre-grasp
(:data:`PRE_GRASP` above it) IK reaches, clear of everything else seen, with a clear straight
way down between them, is taken: open to the grasp's gap, plan to the pre-grasp, come straight
down, close, lift straight up :data:`LIFT`, and plan back to the carrying joints with the seen
object attached. A grip that closes on nothing opens, lifts away and goes back empty.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.motion.rrt import Planner
from placebench.perception.object_model import ObjectModel, ObjectModelError
from placebench.perception.surface import Surface
from placebench.perception.views import obstacle_points
from placebench.placing.arm_moves import planned, straight_path
from placebench.placing.top_grasp import TopGrasp, top_grasps
from placebench.placing.world_model import planning_world, roof
from placebench.robot.names import Side

if TYPE_CHECKING:
    from placebench.robot.interface import RobotInterface

logger = logging.getLogger(__name__)

#: How far above the grasp the gripper comes before it goes straight down, metres.
PRE_GRASP = 0.10
#: How far the object is lifted straight up once held, metres.
LIFT = 0.12
#: The squeeze, newtons (the start's grasp).
GRIP_FORCE = 60.0
#: Simulated time the grip is given to take hold before it is trusted, seconds.
TAKE_HOLD = 0.5
#: Speed scales: the transfers, and the straight moves down and up.
TRANSFER, STRAIGHT = 0.5, 0.1
#: IK targets along a straight move, and the largest joint change between two, radians.
STRAIGHT_STEPS, MAX_JOINT_STEP = 8, 0.5
#: Grasps tried with IK, best first.
MAX_TRIED = 24
#: Seen points this close to the object's are its own, not obstacles, metres.
OBJECT_ROOM = 0.02
#: Voxel sizes of the obstacles away from the surface and just around it, metres.
VOXEL, FINE_VOXEL = 0.03, 0.01
#: Joint step between collision checks of a straight move, radians.
RESOLUTION = 0.01


@dataclass(frozen=True)
class PickUpAttempt:
    """How a pick-up went.

    Attributes:
        held: Whether the gripper holds the object at its carrying joints.
        grasp: The grasp taken (None: none was reachable).
        message: What happened.
    """

    held: bool
    grasp: TopGrasp | None
    message: str


def _obstacles(
    view: NDArray[np.float64], cluster: NDArray[np.float64], surface: Surface
) -> NDArray[np.float64]:
    """What was seen, less the object's own points and the surface's top."""
    pts = obstacle_points(view, surface.plane)
    if len(pts) and len(cluster):
        distance, _ = cKDTree(cluster).query(pts, distance_upper_bound=OBJECT_ROOM)
        pts = pts[~np.isfinite(distance)]
    return pts


def _straight(
    ik: ArmIK, q0: NDArray[np.float64], start: Pose, move: NDArray[np.float64], rng: np.random.Generator
) -> list[NDArray[np.float64]]:
    path = straight_path(ik, q0, start, [move], STRAIGHT_STEPS, rng, max_step=MAX_JOINT_STEP)
    return path if len(path) == STRAIGHT_STEPS + 1 else []


def _reachable(
    world: PlanningWorld, ik: ArmIK, grasp: TopGrasp, q_carry: NDArray[np.float64], rng: np.random.Generator
) -> tuple[NDArray[np.float64], list[NDArray[np.float64]]] | None:
    """The pre-grasp joints and the straight way down from them, if clear; else None."""
    pre = Pose.from_matrix(grasp.tool.position - PRE_GRASP * grasp.tool.rotation[:, 0], grasp.tool.rotation)
    first = ik.solve(pre, q_carry, rng)
    if not first.success or world.in_collision(first.q):
        return None
    down = _straight(ik, first.q, pre, PRE_GRASP * grasp.tool.rotation[:, 0], rng)
    if not down or not world.path_free(down, RESOLUTION):
        return None
    return first.q, down


def pick_up(
    robot: RobotInterface,
    side: Side,
    surface: Surface,
    cluster: NDArray[np.float64],
    view: NDArray[np.float64],
    q_carry: NDArray[np.float64],
    planner: Planner,
    rng: np.random.Generator,
    restarts: int = 5,
) -> PickUpAttempt:
    """Picks the object seen as ``cluster`` up from above with ``side`` (see the module docstring).

    Args:
        robot: The robot.
        side: The empty gripper's arm, at its carrying joints.
        surface: The surface the object stands on.
        cluster: The object's seen points, world frame, shape (N, 3).
        view: Everything the head saw there, and what the search saw around the surface, world
            frame, shape (M, 3).
        q_carry: The carrying joints to go back to, shape (7,), radians.
        planner: The arm planner.
        rng: The stage's generator.
        restarts: IK restarts per target.

    Raises:
        StageError: ``wall_timeout`` where the planner's wall-clock safety net fired.
    """
    away = cluster.mean(axis=0) - robot.arm(side).tool_pose().position
    away[2] = 0.0
    grasps = top_grasps(cluster, surface.plane, away / max(float(np.linalg.norm(away)), 1e-9))
    if not grasps:
        return PickUpAttempt(False, None, "no grasp from above fits the seen object")
    obstacles = _obstacles(view, cluster, surface)
    board = roof(obstacles, surface)
    arm, gripper = robot.arm(side), robot.gripper(side)
    chosen = None
    for grasp in grasps[:MAX_TRIED]:
        world = planning_world(
            robot, side, surface, obstacles, None, VOXEL, fine_voxel=FINE_VOXEL, gap=grasp.gap, board=board
        )
        ik = ArmIK(world, posture=q_carry, restarts=restarts, avoid_collisions=False)
        found = _reachable(world, ik, grasp, q_carry, rng)
        if found is not None:
            chosen = (grasp, world, ik, *found)
            break
    if chosen is None:
        return PickUpAttempt(False, None, f"no IK from above at {min(len(grasps), MAX_TRIED)} grasps")
    grasp, world, ik, q_pre, down = chosen
    gripper.open(grasp.gap)
    plan = planned(planner, world, arm.joints.clip(arm.joint_positions()), q_pre, rng)
    if not plan.success:
        return PickUpAttempt(False, grasp, f"no plan to the pre-grasp ({plan.failure})")
    robot.follow_path(side, plan.path, TRANSFER)
    robot.follow_path(side, np.asarray(down), STRAIGHT)
    held = gripper.close(GRIP_FORCE).in_contact
    robot.wait(TAKE_HOLD)
    held = held and gripper.state().in_contact
    here = arm.tool_pose()
    up = _straight(ik, arm.joints.clip(arm.joint_positions()), here, -LIFT * here.rotation[:, 0], rng)
    if not held:
        gripper.open(grasp.gap)
    if up:
        robot.follow_path(side, np.asarray(up), STRAIGHT)
    attached = None
    if held:
        try:
            attached = ObjectModel.from_points(arm.tool_pose().inverse().transform_points(cluster), side)
        except ObjectModelError:
            attached = None
    back = planning_world(
        robot, side, surface, obstacles, attached, VOXEL, fine_voxel=FINE_VOXEL, board=board
    )
    plan = planned(planner, back, arm.joints.clip(arm.joint_positions()), q_carry, rng)
    if plan.success:
        robot.follow_path(side, plan.path, TRANSFER)
    else:
        arm.move_to(q_carry, speed_scale=STRAIGHT)
    if not held:
        return PickUpAttempt(False, grasp, "the gripper closed on nothing")
    held = gripper.state().in_contact
    return PickUpAttempt(
        held, grasp, f"picked up across a {grasp.width:.3f} m slab" if held else "lost it on the way back"
    )
