"""The scan's check that a move keeps the object seen so far clear of the robot's own body."""

from __future__ import annotations

import mujoco
import numpy as np

from placebench.config import load_suite
from placebench.evaluation.trial_world import build_trial_world
from placebench.geometry.pose import Pose
from placebench.perception.multiview import MultiviewConfig, MultiviewModeller
from placebench.perception.scan_clearance import move_clearance
from placebench.perception.self_filter import RobotSelfModel
from placebench.robot.driver import RobotDriver
from placebench.robot.names import ArmNames, Side
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import HELD_BODY
from placebench.sim.contacts import contact_bodies
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation


def _forearm_in_tool(robot: RobotSelfModel, side: Side, q: np.ndarray, along: float = 0.22) -> np.ndarray:
    """A point on the forearm capsule's axis in the tool frame at arm joints ``q``, shape (1, 3).

    ``along`` is the distance along the forearm link, metres (the capsule spans 0.14-0.30).
    """
    names = ArmNames.of(side)
    robot.set_arm(names.joints, q)
    tool = Pose.from_matrix(*robot.site_frame(names.tool_frame))
    b = robot.model.body(f"{side.prefix}forearm_roll_link").id
    point = robot.data.xpos[b] + robot.data.xmat[b].reshape(3, 3) @ np.array([along, 0.0, 0.0])
    return tool.inverse().transform_points(point[None])


def test_points_in_the_forearm_are_found_and_the_holding_gripper_is_ignored(driver: RobotDriver) -> None:
    robot = RobotSelfModel()
    robot.update(driver.sensors.joint_states())
    side = Side.LEFT
    q = driver.arm("left").joint_positions()
    inside = _forearm_in_tool(robot, side, q)
    assert move_clearance(robot, side, q, q, inside) < -0.05  # the capsule's radius is 6 cm
    # Between the fingers: the palm and the fingers hold the object by design.
    assert move_clearance(robot, side, q, q, np.zeros((1, 3))) > 0.05
    np.testing.assert_allclose(robot.arm_positions(ArmNames.of(side).joints), q)  # restored


def _wrist_turn(driver: RobotDriver) -> tuple[RobotSelfModel, Side, np.ndarray, np.ndarray]:
    """The self model, the left arm, and a move of its wrist flex by -1.2 rad (start, goal)."""
    robot = RobotSelfModel()
    robot.update(driver.sensors.joint_states())
    a = driver.arm("left").joint_positions()
    b = a.copy()
    b[5] = a[5] - 1.2  # wrist flex
    return robot, Side.LEFT, a, b


def test_the_whole_move_is_checked_not_only_its_ends(driver: RobotDriver) -> None:
    # A point where the forearm's near end is halfway through a wrist turn (0.18 m from the wrist
    # axis, so 0.6 rad either way moves it 11 cm, past the capsule's 6 cm radius): clear at both
    # ends of the move, inside the forearm on the way.
    robot, side, a, b = _wrist_turn(driver)
    mid = (a + b) / 2.0
    point = _forearm_in_tool(robot, side, mid, along=0.14)
    robot.update(driver.sensors.joint_states())
    assert move_clearance(robot, side, a, a, point) > 0.0
    assert move_clearance(robot, side, b, b, point) > 0.0
    assert move_clearance(robot, side, a, b, point) < 0.0


def test_a_limit_leaves_every_decision_and_every_distance_under_it_unchanged(driver: RobotDriver) -> None:
    # Clouds of 2,000 points spread around a point the forearm passes during a wrist turn, and
    # around the tool frame (between the fingers), at spreads from 1 cm to 10 cm.
    robot, side, a, b = _wrist_turn(driver)
    rng = np.random.default_rng(0)
    limit = MultiviewConfig().clearance
    outcomes = set()
    for spread in (0.01, 0.03, 0.06, 0.1):
        for along in (None, 0.14, 0.3):
            robot.update(driver.sensors.joint_states())
            if along is None:
                centre = np.zeros((1, 3))
            else:
                centre = _forearm_in_tool(robot, side, (a + b) / 2.0, along=along) + rng.normal(0.0, 0.05, 3)
            pts = centre + rng.normal(0.0, spread, (2000, 3))
            robot.update(driver.sensors.joint_states())
            exact = move_clearance(robot, side, a, b, pts)
            bounded = move_clearance(robot, side, a, b, pts, limit=limit)
            outcomes.add(exact < limit)
            if exact < limit:  # the same distance (a subset's products may round in the last bit)
                assert abs(bounded - exact) < 1e-12
            else:
                assert bounded >= limit
    assert outcomes == {True, False}  # both kinds of decision were tested


class _ForearmContacts(Controller):
    """Counts the control ticks at which the held object touches the holding arm's forearm."""

    def __init__(self, model: mujoco.MjModel, side: Side) -> None:
        self._held = model.body(HELD_BODY).id
        self._forearm = model.body(f"{side.prefix}forearm_roll_link").id
        self.ticks = 0

    def update(self, sim: Simulation) -> None:
        b1, b2, _ = contact_bodies(sim.model, sim.data)
        pair = {self._held, self._forearm}
        if any({int(a), int(b)} == pair for a, b in zip(b1, b2, strict=True)):
            self.ticks += 1


def _scan_contacts(clearance: float) -> tuple[int, tuple[str, ...]]:
    # `surfaces` trial 186: a cracker box (16 x 6 x 21 cm) held by one end in the left gripper.
    # Without the check, two of the scan's moves swing it into the forearm; it is pushed through
    # the fingers and falls on the way back to the carrying pose.
    scene = generate_scene(load_suite("surfaces"), 186, 0)
    world = build_trial_world(scene)
    side = world.side
    contacts = _ForearmContacts(world.driver.sim.model, side)
    world.driver.sim.add_controller(contacts)
    result = MultiviewModeller(MultiviewConfig(clearance=clearance)).run(
        world.robot, side, np.random.default_rng(0)
    )
    return contacts.ticks, result.skipped_views


def test_the_scan_skips_the_views_that_would_swing_the_object_into_the_arm() -> None:
    ticks, skipped = _scan_contacts(MultiviewConfig().clearance)
    assert skipped
    assert ticks == 0
    unchecked, none = _scan_contacts(0.0)  # the check can fail: without it the object hits the arm
    assert not none
    assert unchecked > 50
