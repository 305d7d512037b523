"""``recover=pick-up``: where the object set down does not stand as planned, take it from above.

After the release the head looks at the release point
(:func:`~placebench.placing.placed_look.look_at_placed`). An object that stands as the plan
said is left. One that tipped over onto another face now rests on a face the surface itself
chose, a true resting face, and a grasp from above spares it: the arm picks it up again
(:func:`~placebench.placing.pick_up.pick_up`), backs the base off the surface so that the scan's
box round the gripper holds no furniture (:func:`~placebench.placing.back_off.back_off`), and the
pipeline models it in the new grip, approaches again and places it once more, on the face it
was seen resting on where Module 2 offers a pose there (:attr:`Recovery.rested_on`). An object
not seen near the release (it fell off) is left.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from placebench.motion.rrt import Planner, PlannerConfig, RRTConnect
from placebench.perception.object_model import ObjectModel
from placebench.perception.self_filter import RobotSelfModel
from placebench.perception.surface import Surface
from placebench.perception.views import robot_free_points
from placebench.placing.back_off import back_off
from placebench.placing.pick_up import pick_up
from placebench.placing.placed_look import look_at_placed
from placebench.placing.placer import PlaceResult
from placebench.placing.recover import Recoverer, Recovery
from placebench.placing.world_model import remembered, unoccupied

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface


class PickUpTipped(Recoverer):
    """Picks a tipped object up again from above (see the module docstring).

    Args:
        planner: The arm planner (default ``rrt-connect``).
        restarts: IK restarts per target.
        remembered: Plan around what the surface search saw beside the surface too
            (:func:`~placebench.placing.world_model.remembered`), as the placer does with
            ``PlaceConfig.remembered``.
    """

    name = "pick-up"

    def __init__(self, planner: Planner | None = None, restarts: int = 5, remembered: bool = True) -> None:
        self.planner = planner if planner is not None else RRTConnect(PlannerConfig())
        self.restarts = restarts
        self.remembered = remembered

    def run(
        self,
        robot: RobotInterface,
        context: StageContext,
        surface: Surface,
        place: PlaceResult,
        model: ObjectModel,
        rng: np.random.Generator,
    ) -> Recovery:
        """See the module docstring and :meth:`Recoverer.run`."""
        side = context.side
        carry = robot.arm(side).joint_positions()
        if place.tool_pose is None:
            return Recovery(False, carry, None, "nothing was set down")
        robot.head.look_at(place.tool_pose.position)
        self_model = RobotSelfModel()
        view = robot_free_points(robot, self_model)
        look = look_at_placed(view, surface, place.tool_pose, model, context.seen)
        if not look.found:
            return Recovery(False, carry, False, "nothing seen where the object was set down")
        if look.as_planned:
            return Recovery(False, carry, True, "it stands as planned")
        # The side panels by the shoulder are in no view from here; the search saw them.
        around = view
        if self.remembered:
            around = np.vstack([view, unoccupied(remembered(context.seen, surface), robot, self_model)])
        attempt = pick_up(robot, side, surface, look.points, around, carry, self.planner, rng, self.restarts)
        if not attempt.held:
            return Recovery(False, carry, False, f"it tipped: {attempt.message}")
        backed = back_off(robot, np.vstack([context.seen, view]))
        assert attempt.grasp is not None  # held: a grasp was taken
        up = surface.plane.normal
        return Recovery(
            True,
            carry,
            False,
            f"it tipped: {attempt.message}; backed off {backed:.1f} m",
            backed > 0,
            attempt.grasp.tool.rotation.T @ up,
        )
