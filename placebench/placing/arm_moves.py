"""The placer's arm moves: straight tool paths, guarded descents, transfers planned with room.

Also the moves away from an object just let go, which open the fingers fully where one catches it.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.motion.rrt import PlanFailure, Planner, PlanResult
from placebench.outcomes import FailureReason, StageError
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.robot.names import Side

if TYPE_CHECKING:
    from placebench.robot.interface import RobotInterface

logger = logging.getLogger(__name__)

#: Least room a transfer's plan is asked to keep from everything seen, metres: where its ends
#: have less, it is planned at contact.
LEAST_CLEARANCE = 0.002
#: What a transfer's plan keeps less than its ends' room, metres.
ROOM_SLACK = 0.001
#: Most a plan's start may lack of its world's clearance and still be planned from, metres.
START_SHORTFALL = 0.005


def planned(
    planner: Planner,
    world: PlanningWorld,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    rng: np.random.Generator,
) -> PlanResult:
    """A plan from ``start`` to ``goal`` (shape (7,), radians); the wall-clock safety net ends the stage.

    Every arm plan of the place and recover stages goes through here: where the planner's
    wall-clock limit fired, what follows (a plan found or not, an arm moved away or left where it
    is) would be the wall clock's decision, which no outcome may be.

    The start is where the arm is. Where the planning world's model of what was seen (voxels,
    a board's slab) comes within its clearance of it by at most :data:`START_SHORTFALL`, the
    plan tolerates that shortfall (:meth:`PlanningWorld.tolerating`), plus :data:`ROOM_SLACK`;
    deeper, the planner reports the start in collision (``full`` 66: the carried bottle 1 mm
    deep in a voxel of a shelf's board, and no plan from its carrying joints could start).

    Raises:
        StageError: ``wall_timeout``.
    """
    short = world.clearance - world.room(start)
    if 0.0 < short <= START_SHORTFALL:
        logger.debug("the start is %.4f m short of the world's clearance: tolerated", short)
        world = world.tolerating(short + ROOM_SLACK)
    plan = planner.plan(world, start, goal, rng)
    if plan.failure is PlanFailure.WALL_TIMEOUT:
        raise StageError(FailureReason.WALL_TIMEOUT, "the planner's wall-clock safety net fired")
    return plan


def plan_with_room(
    planner: Planner,
    world: PlanningWorld,
    clear: PlanningWorld | None,
    start: NDArray[np.float64],
    goal: NDArray[np.float64],
    rng: np.random.Generator,
) -> PlanResult:
    """A plan from ``start`` to ``goal`` (shape (7,), radians) that keeps room where it can.

    The arm follows a plan within a few millimetres (a held load sags the wrist, the servos lag),
    and a path planned at contact grazed what it passed. The plan keeps the least of ``clear``'s
    clearance and each end's room (:meth:`~placebench.motion.planning_world.PlanningWorld.room`,
    itself at most that clearance), less :data:`ROOM_SLACK`, where that is at least
    :data:`LEAST_CLEARANCE` and such a plan is found; else it is planned in ``world``.

    Args:
        planner: The arm planner.
        world: The planning world.
        clear: The same world with a clearance (its most; None: no room is asked).
        start: The arm's joints now.
        goal: The goal joints.
        rng: The stage's generator.

    Raises:
        StageError: ``wall_timeout`` where the planner's wall-clock safety net fired (:func:`planned`).
    """
    if clear is not None:
        keep = min(clear.room(start), clear.room(goal)) - ROOM_SLACK  # room is at most the clearance
        if keep >= LEAST_CLEARANCE:
            plan = planned(planner, clear.with_clearance(keep), start, goal, rng)
            if plan.success:
                return plan
            logger.debug("no plan keeping %.3f m from everything seen (%s)", keep, plan.failure)
        else:
            logger.debug("the ends have %.3f m of room: planned at contact", keep + ROOM_SLACK)
    return planned(planner, world, start, goal, rng)


def straight_path(
    ik: ArmIK,
    q0: NDArray[np.float64],
    start: Pose,
    moves: Sequence[NDArray[np.float64]],
    steps: int,
    rng: np.random.Generator,
    *,
    skip_failed: bool = False,
    end: NDArray[np.float64] | None = None,
    max_step: float = np.inf,
) -> list[NDArray[np.float64]]:
    """Joint waypoints moving the tool from ``start`` in straight steps by each of ``moves`` in turn.

    Each move is split into ``steps`` IK targets at the start's orientation, each solved from the
    waypoint before. A solution farther than ``max_step`` from the waypoint before (in any joint)
    counts as failed: IK's random restarts can land on another branch of the arm, and the arm
    would swing between the two, sweeping what lies around the tool's straight path. Waypoints
    before ``end`` that are that far from it are dropped (down to ``q0`` alone).

    Args:
        ik: The arm's IK.
        q0: Joints at ``start``, shape (7,).
        start: The tool pose to start from, world frame.
        moves: Displacements of the tool, each shape (3,), metres.
        steps: IK targets per move.
        rng: Generator of the IK restarts.
        skip_failed: Leave out a target IK cannot reach and go on (else the path ends there).
        end: Known joints of the last target (used instead of solving it), shape (7,).
        max_step: Largest joint change between two waypoints, radians.

    Returns:
        The waypoints, ``q0`` first.
    """
    path = [q0]
    position = start.position.copy()
    for m, move in enumerate(moves):
        for k in range(1, steps + 1):
            if end is not None and m == len(moves) - 1 and k == steps:
                while len(path) > 1 and _jump(path[-1], end) > max_step:
                    path.pop()
                path.append(end)
                break
            target = Pose.from_matrix(position + move * (k / steps), start.rotation)
            sol = ik.solve(target, path[-1], rng)
            if sol.success and _jump(path[-1], sol.q) <= max_step:
                path.append(sol.q)
            elif not skip_failed:
                return path
        position = position + move
    return path


def _jump(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """The largest joint change from ``a`` to ``b``, radians."""
    return float(np.max(np.abs(np.asarray(b, dtype=float) - np.asarray(a, dtype=float))))


def guarded_descent(
    robot: RobotInterface, side: Side, path: NDArray[np.float64], speed: float, imbalance: float
) -> bool:
    """Descends along ``path``, stopping when the object touches; returns whether it touched.

    Contact is read from the gripper's pads: an object that meets the surface is pushed up in
    the grip and turns in it, which unbalances the two pads' normal forces.

    Args:
        robot: The robot.
        side: The arm.
        path: Joint waypoints, shape (N, 7).
        speed: Fraction of the joint velocity limits.
        imbalance: Change of the difference between the pads' normal forces that means the
            object touched, newtons.
    """
    gripper = robot.gripper(side)
    f0 = np.asarray(gripper.pad_forces())
    duration = robot.start_path(side, path, speed)
    end = robot.time + duration + 0.5
    while robot.time < end:
        robot.wait(0.01)
        f = np.asarray(gripper.pad_forces())
        if abs((f[0] - f[1]) - (f0[0] - f0[1])) > imbalance:
            robot.hold_arm(side)
            return True
    return False


def move_away(
    robot: RobotInterface,
    side: Side,
    path: Sequence[NDArray[np.float64]] | NDArray[np.float64],
    speed: float,
    caught: float,
    wait: float,
) -> bool:
    """Follows a move away from an object just let go; returns whether a finger caught it.

    A pad pushed by more than ``caught`` newtons while the hand moves away means a finger has
    caught the object (a drill's handle, a dumbbell's end) and would drag it along: the arm stops
    there, the fingers open fully, ``wait`` seconds let the object go, and the move goes on along
    the rest of the path. Where nothing catches, the move is ``follow_path``'s own.

    Args:
        robot: The robot.
        side: The arm.
        path: Joint waypoints, shape (N, 7).
        speed: Fraction of the joint velocity limits.
        caught: Pad force that means a finger caught the object, newtons.
        wait: Seconds the opened fingers wait before the move goes on.
    """
    gripper = robot.gripper(side)
    moved = robot.follow_path(side, path, speed, until=lambda: max(gripper.pad_forces()) > caught)
    if not moved.stopped:
        return False
    logger.info("a finger caught the object on the way away (pads %s N): open fully", gripper.pad_forces())
    gripper.open(GRIPPER_GAP_RANGE[1], timeout=1.0)
    robot.wait(wait)
    arm = robot.arm(side)
    here = arm.joints.clip(arm.joint_positions())
    waypoints = np.asarray(path, dtype=float).reshape(-1, len(here))
    nearest = int(np.argmin(np.linalg.norm(waypoints - here, axis=1)))
    rest = waypoints[nearest + 1 :] if nearest + 1 < len(waypoints) else waypoints[-1:]
    robot.follow_path(side, np.vstack([here, rest]), speed)
    return True
