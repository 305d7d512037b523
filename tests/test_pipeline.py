"""The pipeline's plug-in interface: algorithm choice, the narrow robot interface, error isolation."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
import pytest

from placebench.config import load_suite
from placebench.exceptions import InvalidChoiceError
from placebench.outcomes import FailureReason, Stage
from placebench.pipeline.algorithms import Algorithms, AlgorithmSpecError
from placebench.pipeline.catalog import REGISTRIES
from placebench.pipeline.pipeline import Pipeline
from placebench.plugins import PluginError
from placebench.robot.driver import RobotDriver
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import START_KEYFRAME, SceneTruth, TrialScene
from placebench.sim.simulation import Simulation
from placebench.stable_pose.footprint import footprint_area
from tests.plugins.my_poses import LowestCom
from tests.reach import leaks, reachable

FORBIDDEN = (mujoco.MjData, mujoco.MjModel, Simulation, SceneTruth, TrialScene, RobotDriver)


def robot_at_start() -> RobotInterface:
    scene = generate_scene(load_suite("basic"), 0)
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    return RobotInterface(sim, RobotDriver(sim))


@pytest.fixture
def robot() -> RobotInterface:
    return robot_at_start()


def test_defaults_are_the_thesis() -> None:
    a = Algorithms().validate()
    assert a.as_dict() == {
        "model_object": "multiview",
        "stable_pose": "thesis",
        "regrasp": "none",
        "find_surface": "ransac",
        "approach": "closest-point",
        "place": "thesis",
        "site": "any-reachable",
        "planner": "rrt-connect",
        "recover": "none",
    }
    assert set(REGISTRIES) == set(a.as_dict())


def test_choices_by_name_and_module_path() -> None:
    a = Algorithms().with_choices(["stable_pose=bbox", "site=any-reachable", "planner = ompl-rrtconnect"])
    assert (a.stable_pose, a.planner) == ("bbox", "ompl-rrtconnect")
    custom = Algorithms().with_choices(["stable-pose=tests.plugins.my_poses:LowestCom"])
    assert isinstance(Pipeline(custom).stable_pose, LowestCom)


@pytest.mark.parametrize(
    ("choice", "error", "words"),
    [
        ("stable_pose", AlgorithmSpecError, "stage=name"),
        ("nonsense=thesis", InvalidChoiceError, "stable_pose"),
        ("stable_pose=nonsense", InvalidChoiceError, "thesis-margin"),
        ("site=nonsense", InvalidChoiceError, "any-reachable"),
        ("stable_pose=tests.plugins.my_poses:Nothing", PluginError, "cannot load"),
        ("stable_pose=tests.plugins.scenarios:StayPut", PluginError, "not a subclass"),
    ],
)
def test_bad_choices_say_what_is_valid(choice: str, error: type[Exception], words: str) -> None:
    with pytest.raises(error, match=words):
        Algorithms().with_choices([choice])


def test_a_stage_cannot_reach_the_simulator_or_the_truth(robot: RobotInterface) -> None:
    roots: dict[str, Any] = {"robot": robot}
    for side in Side:
        roots[f"arm({side.value})"] = robot.arm(side)
        roots[f"gripper({side.value})"] = robot.gripper(side)
    roots.update({"base": robot.base, "head": robot.head, "torso": robot.torso})
    roots.update({"joint_states": robot.joint_states(), "capture": robot.capture()})
    found = reachable(roots)
    assert len(found) > 50  # the walk goes through attributes, properties and methods
    assert leaks(found, FORBIDDEN) == []
    # The same walk from the driver the interface wraps does find the simulator and its ids.
    driver = RobotDriver(Simulation(generate_scene(load_suite("basic"), 0).model))
    assert any("sim" in path for path in leaks(reachable({"driver": driver}), FORBIDDEN))
    # What it offers is what a real PR2 offers: actuators, joint states, gripper forces, the Kinect.
    assert {"base", "torso", "head", "arm", "gripper", "joint_states", "capture", "time", "wait"} <= set(
        dir(robot)
    )
    assert not hasattr(robot.gripper(Side.LEFT), "touched_bodies")
    assert not hasattr(robot.capture(), "truth_geom_ids")


def test_a_stage_that_raises_is_recorded_not_raised(robot: RobotInterface) -> None:
    pipeline = Pipeline(Algorithms().with_choices(["stable_pose=tests.plugins.scenarios:BrokenPose"]))
    side = generate_scene(load_suite("basic"), 0).truth.side
    assert side is not None
    result = pipeline.run(robot, side, np.random.SeedSequence(0))
    failed = result.failed
    assert failed is not None
    assert failed.stage is Stage.STABLE_POSE
    assert failed.failure is FailureReason.ERROR
    assert "RuntimeError: this plug-in has a bug" in failed.message
    assert [r.stage for r in result.records] == [Stage.PREPARE, Stage.MODEL_OBJECT, Stage.STABLE_POSE]
    assert result.scan is not None
    assert all(r.wall_time >= 0 and r.sim_time >= 0 for r in result.records)


def test_the_thesis_keeps_its_grasp_and_a_change_of_grip_models_the_object_again(
    robot: RobotInterface,
) -> None:
    from tests.plugins import scenarios

    side = generate_scene(load_suite("basic"), 0).truth.side
    assert side is not None
    kept = Pipeline().run(robot, side, np.random.SeedSequence(0), stop_before=Stage.FIND_SURFACE)
    stages = [r.stage for r in kept.records]
    assert stages[:4] == [Stage.PREPARE, Stage.MODEL_OBJECT, Stage.STABLE_POSE, Stage.REGRASP]
    assert kept.regrasp is not None
    assert kept.regrasp.side is side
    assert not kept.regrasp.handed_over
    assert kept.records[3].sim_time == 0.0  # the thesis's: nothing moves
    # A regrasp that says the other gripper took it: the object is modelled again, there.
    scenarios.RANKED.clear()
    pipeline = Pipeline(Algorithms().with_choices([f"regrasp={scenarios.__name__}:HandsToNobody"]))
    robot2 = robot_at_start()
    moved = pipeline.run(robot2, side, np.random.SeedSequence(0))
    assert scenarios.RANKED[0] >= 1  # its ranking is Module 2's, for no gripper
    stages = [r.stage for r in moved.records]
    assert stages[3:5] == [Stage.REGRASP, Stage.MODEL_OBJECT]
    failed = moved.failed
    # The other gripper holds nothing: the second scan, in it, fails and ends the trial there.
    assert failed is not None
    assert failed is moved.records[4], moved.records
    assert failed.failure in (FailureReason.MODEL_FAILED, FailureReason.DROPPED_IN_TRANSIT)
    # The first gripper's scan and poses are not handed back as if they were the new one's.
    assert kept.scan is not None
    assert kept.poses
    assert moved.scan is None
    assert moved.poses == ()


def test_footprint_of_a_model(robot: RobotInterface) -> None:
    from placebench.stable_pose.gripper_model import GripperModel
    from placebench.stable_pose.thesis import ThesisStablePose
    from tests.test_placing import box_model

    model = box_model()
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    # A 6 x 10 x 16 cm box rests on its largest face: 10 x 16 cm.
    assert footprint_area(model, pose) == pytest.approx(0.016, rel=0.05)
