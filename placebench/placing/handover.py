"""``regrasp=handover``: hand the object to the other gripper where the grasp spares no face.

The thesis places only on faces the holding gripper spares (Algorithm 6). Where the grasp spares
none of the poses Module 2 chose (the thesis found none; ``thesis-else-drop`` would let the object
drop onto a face the fingers cut), the other gripper takes the object where it leaves free the
face the object itself rests on best (Module 2's first pose for no gripper at all), grasping the
modelled points (:func:`~placebench.placing.handover_grasps.handover_grasps`).

Before anything moves, the holder's view is chosen: the first of the scan's views at which the
taker's IK, in the robot's own model, reaches a grasp 10 cm short and then in along its approach.
The holder holds the object up there; the taker opens to the gap its grasp was checked at
(:attr:`~placebench.placing.handover_grasps.HandoverGrasp.gap`), moves in and closes; only once
its pads hold does the holder open, back off 12 cm and return to its carrying joints. A taker that closes
on nothing opens and backs away, and the holder keeps the object. Everything it reads is the
robot's own: its model, joint states and pad forces.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK
from placebench.motion.planning_world import PlanningWorld
from placebench.perception.object_model import ObjectDroppedError, ObjectModel
from placebench.perception.self_filter import RobotSelfModel
from placebench.perception.view_poses import scan_views
from placebench.placing.arm_moves import straight_path
from placebench.placing.handover_grasps import HandoverGrasp, handover_grasps
from placebench.placing.regrasp import Ranking, Regrasp, Regrasper
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose

logger = logging.getLogger(__name__)

#: How far short of the grasp the taker stops before moving in, metres.
PRE_GRASP = 0.10
#: How far the holder backs off after opening, metres.
BACK_OFF = 0.12
#: The taker's squeeze, newtons (the start's grasp).
GRIP_FORCE = 60.0
#: Speed scales: to the pre-grasp, in to the grasp, and the holder's moves.
TO_PRE, IN, HOLDER = 0.3, 0.1, 0.3
#: Simulated time the grip is given to take hold before it is trusted, seconds.
TAKE_HOLD = 0.5
#: IK targets along a straight move, and the largest joint change between two of them, radians.
STRAIGHT_STEPS, MAX_JOINT_STEP = 6, 0.5
#: Grasps tried with IK at each of the holder's views, best first.
MAX_TRIED = 12


def _shifted(tool: Pose, distance: float) -> Pose:
    """``tool`` moved ``distance`` metres back along its approach (its x axis)."""
    return Pose.from_matrix(tool.position - distance * tool.rotation[:, 0], tool.rotation)


class HandOver(Regrasper):
    """Hands the object to the other gripper where the grasp spares no face (module docstring).

    Args:
        restarts: IK restarts per grasp.
    """

    name = "handover"

    def __init__(self, restarts: int = 5) -> None:
        self.restarts = restarts

    def run(
        self,
        robot: RobotInterface,
        side: Side,
        carry: NDArray[np.float64],
        model: ObjectModel,
        poses: Sequence[StablePose],
        rank: Ranking,
        rng: np.random.Generator,
    ) -> Regrasp:
        """Hands over where the grasp spares none of ``poses`` (see the module docstring)."""
        holder_gripper = GripperModel.for_gap(robot.gripper(side).gap())
        if any(holder_gripper.spared_by(p.normal, p.offset) for p in poses):
            return Regrasp(side, carry, False, "the grasp spares a face Module 2 chose")
        free = rank(GripperModel.none())
        if not free:
            return Regrasp(side, carry, False, "the object offers no pose at all")
        best = free[0]
        taker = side.other
        taker_carry = robot.arm(taker).joint_positions()
        grasps = handover_grasps(model.points, best.normal, best.offset, holder_gripper, best.com)
        if not grasps:
            return Regrasp(side, carry, False, "no grasp of the other gripper frees the best face")
        self_model = RobotSelfModel()
        self_model.update(robot.joint_states())
        views = [v.joints for v in scan_views(self_model, side, robot.arm(side).joint_positions())]
        solved = self._solve(robot, side, taker_carry, views, grasps, rng)
        if solved is None:
            return Regrasp(
                side, carry, False, f"no IK for the other arm at {len(grasps)} grasps and {len(views)} views"
            )
        view, grasp, q_pre, q_grasp = solved
        robot.arm(side).move_to(view, speed_scale=HOLDER)
        robot.wait(TAKE_HOLD)
        robot.gripper(taker).open(grasp.gap)
        robot.arm(taker).move_to(q_pre, speed_scale=TO_PRE)
        self._straight(robot, taker, PRE_GRASP, rng, end=q_grasp, posture=taker_carry)
        if not robot.gripper(taker).close(GRIP_FORCE).in_contact:
            robot.gripper(taker).open()
            robot.arm(taker).move_to(q_pre, speed_scale=IN)
            robot.arm(taker).move_to(taker_carry, speed_scale=TO_PRE)
            robot.arm(side).move_to(carry, speed_scale=HOLDER)
            return Regrasp(side, carry, False, "the other gripper closed on nothing")
        logger.info(
            "handover: the %s gripper closed at %.3f m on the %.3f m slice %.3f m above the face",
            taker.value,
            robot.gripper(taker).gap(),
            grasp.width,
            grasp.height,
        )
        robot.gripper(side).open()
        robot.wait(TAKE_HOLD)
        logger.info(
            "handover: the %s gripper opened; the %s pads hold: %s",
            side.value,
            taker.value,
            robot.gripper(taker).state().in_contact,
        )
        self._straight(robot, side, -BACK_OFF, rng)
        if not robot.gripper(taker).state().in_contact:
            raise ObjectDroppedError(f"the {taker.value} gripper lost the object as it was handed over")
        robot.arm(side).move_to(carry, speed_scale=HOLDER)
        return Regrasp(
            taker,
            taker_carry,
            True,
            f"handed to the {taker.value} gripper at {grasp.height:.3f} m above the best face",
        )

    def _solve(
        self,
        robot: RobotInterface,
        holder: Side,
        posture: NDArray[np.float64],
        views: list[NDArray[np.float64]],
        grasps: list[HandoverGrasp],
        rng: np.random.Generator,
    ) -> tuple[NDArray[np.float64], HandoverGrasp, NDArray[np.float64], NDArray[np.float64]] | None:
        """The first view of the holder's at which the taker reaches a grasp (pre-grasp, then grasp).

        Nothing moves: the holder's tool pose at each view is its own model's, and the taker's
        IK avoids its body with the holder at that view.
        """
        states = robot.joint_states()
        names = robot.arm(holder).joints.names
        index = [states.names.index(n) for n in names]
        holder_world = PlanningWorld(states, holder)
        for view in views:
            held_tool = holder_world.tool_pose(view)
            positions = states.positions.copy()
            positions[index] = view
            world = PlanningWorld(replace(states, positions=positions), holder.other)
            ik = ArmIK(world, posture=posture, restarts=self.restarts)
            shoulder = world.shoulder_position(posture)
            for grasp in grasps[:MAX_TRIED]:
                tool = held_tool @ grasp.tool
                if float(np.dot(tool.rotation[:, 0], tool.position - shoulder)) <= 0.0:
                    continue  # it would approach toward its own shoulder
                first = ik.solve(_shifted(tool, PRE_GRASP), posture, rng)
                if not first.success:
                    continue
                second = ik.solve(tool, first.q, rng)
                if second.success:
                    return view, grasp, first.q, second.q
        return None

    def _straight(
        self,
        robot: RobotInterface,
        side: Side,
        distance: float,
        rng: np.random.Generator,
        end: NDArray[np.float64] | None = None,
        posture: NDArray[np.float64] | None = None,
    ) -> None:
        """Moves ``side``'s tool ``distance`` metres along its approach axis in a straight line.

        A joint-space move between the two ends bows sideways: the taker's fingers would push the
        object as they close in, and the opened holder's would drag it out of the taker's grip.
        """
        world = PlanningWorld(robot.joint_states(), side)
        ik = ArmIK(world, posture=posture, restarts=self.restarts)
        tool = robot.arm(side).tool_pose()
        move = distance * tool.rotation[:, 0]
        q0 = robot.arm(side).joint_positions()
        path = straight_path(ik, q0, tool, [move], STRAIGHT_STEPS, rng, end=end, max_step=MAX_JOINT_STEP)
        if len(path) > 1:
            robot.follow_path(side, np.asarray(path), speed_scale=IN)
        if end is not None and len(path) < STRAIGHT_STEPS + 1:
            robot.arm(side).move_to(end, speed_scale=IN)  # the rest of the way, as solved
