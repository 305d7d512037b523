"""The placer's descent is straight: a pre-place pose on another branch of the arm is left out.

``full`` trial 58 (``best``, f56c278): the pre-place joints an IK restart found were on another
branch than the release's (the arm's three rolls 2-5 rad apart), so the joint-space descent swung
the held bottle 24 cm up and turned it 100 deg; the swing unbalanced the pads, the placer took it
for a touch, and let the bottle go there. It fell onto the robot's base.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from placebench.geometry.pose import Pose
from placebench.motion.ik import ArmIK, IKResult
from placebench.motion.planning_world import PlanningWorld
from placebench.placing.candidates import DESCENT_SWINGS, CandidateSearch
from placebench.placing.place_config import PlaceConfig
from placebench.placing.site_selection import AnyReachable
from placebench.robot.driver import RobotDriver
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.thesis import ThesisStablePose
from tests.test_motion import DOWN, TABLE
from tests.test_placing import box_model, table

RESOLUTION = 0.05


def _other_branch(world: PlanningWorld, ik: ArmIK, target: Pose, near: np.ndarray, rng: np.random.Generator):
    """A solution of ``target`` at least 2 rad from ``near`` in some joint (random seeds)."""
    for _ in range(200):
        sol = ik.solve(target, rng.uniform(world.lower, world.upper), rng)
        if sol.success and np.max(np.abs(sol.q - near)) > 2.0:
            return sol
    raise AssertionError("no solution on another branch in 200 seeds")


@pytest.fixture
def world(driver: RobotDriver) -> PlanningWorld:
    return PlanningWorld(driver.sensors.joint_states(), Side.RIGHT, [TABLE])


def test_the_tool_sweep_tells_a_straight_descent_from_a_swing(world: PlanningWorld) -> None:
    rng = np.random.default_rng(3)
    ik = ArmIK(world, restarts=0)
    release = Pose.from_arrays([0.65, -0.1, 0.85], DOWN)
    pre = Pose.from_arrays([0.65, -0.1, 0.95], DOWN)
    q_release = ik.solve(release, 0.5 * (world.lower + world.upper), rng)
    assert q_release.success
    q_pre = ik.solve(pre, q_release.q, rng)
    assert q_pre.success
    stray, turn = world.tool_sweep(q_pre.q, q_release.q, RESOLUTION)
    assert stray < 0.01
    assert turn < math.radians(3.0)
    # The ends are the same poses on another branch: the tool leaves the line and turns.
    far = _other_branch(world, ik, pre, q_release.q, rng)
    stray, turn = world.tool_sweep(far.q, q_release.q, RESOLUTION)
    np.testing.assert_allclose(world.tool_pose(far.q).position, pre.position, atol=2e-3)
    assert stray > 0.05 or turn > math.radians(30.0)


class _PreOnAnotherBranch:
    """The arm's IK, except that every pre-place pose (seeded with the release's joints) lands on
    another branch."""

    def __init__(self, world: PlanningWorld, ik: ArmIK) -> None:
        self.world, self.ik, self.last, self.swung = world, ik, None, 0

    def solve(self, target: Pose, seed: np.ndarray, rng: np.random.Generator) -> IKResult:
        if self.last is not None and np.array_equal(seed, self.last):
            self.swung += 1
            return _other_branch(self.world, self.ik, target, np.asarray(seed), rng)
        sol = self.ik.solve(target, seed, rng)
        self.last = sol.q if sol.success else None
        return sol


def _search(world: PlanningWorld, ik: object, rng: np.random.Generator) -> tuple[list, Counter[str]]:
    cfg = PlaceConfig(rolls_per_site=1, max_candidates=4, max_plans=1)
    search = CandidateSearch(cfg, AnyReachable(), RESOLUTION)
    model = box_model()
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    failures: Counter[str] = Counter()
    q_now = 0.5 * (world.lower + world.upper)
    surface = table(origin=(0.5, -0.35), size=(15, 15))
    found = search.candidates(world, ik, q_now, surface, pose, model, rng, failures)  # type: ignore[arg-type]
    return found, failures


def test_a_pre_place_pose_on_another_branch_is_left_out(driver: RobotDriver) -> None:
    world = PlanningWorld(driver.sensors.joint_states(), Side.RIGHT)
    # The search with the arm's own IK finds a candidate whose descent is straight ...
    found, failures = _search(world, ArmIK(world), np.random.default_rng(5))
    assert len(found) == 1, failures
    stray, turn = world.tool_sweep(found[0].q_pre, found[0].q_release, RESOLUTION)
    assert stray < 0.02
    assert turn < math.radians(10.0)
    # ... and where every pre-place solution is on another branch, each is left out and counted.
    swinging = _PreOnAnotherBranch(world, ArmIK(world, restarts=0))
    found, failures = _search(world, swinging, np.random.default_rng(5))
    assert swinging.swung >= 1
    assert found == []
    assert failures[DESCENT_SWINGS] == swinging.swung
    assert set(failures) <= {DESCENT_SWINGS, "ik_failed"}
