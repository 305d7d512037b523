"""The pipeline's plug-in interface: algorithm choice, the narrow robot interface, error isolation."""

from __future__ import annotations

import dataclasses
from collections import deque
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

FORBIDDEN = (mujoco.MjData, mujoco.MjModel, Simulation, SceneTruth, TrialScene, RobotDriver)


@pytest.fixture
def robot() -> RobotInterface:
    scene = generate_scene(load_suite("basic"), 0)
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    return RobotInterface(sim, RobotDriver(sim))


def test_defaults_are_the_thesis() -> None:
    a = Algorithms().validate()
    assert a.as_dict() == {
        "model_object": "multiview",
        "stable_pose": "thesis",
        "find_surface": "ransac",
        "approach": "closest-point",
        "place": "thesis",
        "site": "any-reachable",
        "planner": "rrt-connect",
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


def _reachable(root: Any, depth: int = 6) -> list[tuple[str, Any]]:
    """Every object reachable from ``root`` through public attributes, properties and containers."""
    seen: set[int] = set()
    out: list[tuple[str, Any]] = []
    queue: deque[tuple[str, Any, int]] = deque([("robot", root, 0)])
    while queue:
        path, obj, level = queue.popleft()
        if id(obj) in seen or level > depth or isinstance(obj, (str, bytes, int, float, np.ndarray)):
            continue
        seen.add(id(obj))
        out.append((path, obj))
        children: list[tuple[str, Any]] = []
        if isinstance(obj, dict):
            children = [(f"{path}[{k!r}]", v) for k, v in obj.items()]
        elif isinstance(obj, (list, tuple, set, frozenset, deque)):
            children = [(f"{path}[{i}]", v) for i, v in enumerate(obj)]
        elif (not isinstance(obj, type) and hasattr(obj, "__dict__")) or hasattr(obj, "__slots__"):
            for name in dir(obj):
                if name.startswith("_"):
                    continue
                try:
                    value = getattr(obj, name)
                except Exception:
                    continue
                if callable(value) and not dataclasses.is_dataclass(value):
                    continue
                children.append((f"{path}.{name}", value))
        queue.extend((p, v, level + 1) for p, v in children)
    return out


def test_a_stage_cannot_reach_the_simulator_or_the_truth(robot: RobotInterface) -> None:
    roots: list[tuple[str, Any]] = [("robot", robot)]
    for side in Side:
        roots += [
            (f"robot.arm({side.value})", robot.arm(side)),
            (f"robot.gripper({side.value})", robot.gripper(side)),
        ]
    roots += [
        ("robot.joint_states()", robot.joint_states()),
        ("robot.capture()", robot.capture(np.random.default_rng(0))),
    ]
    leaks = [
        path
        for name, root in roots
        for path, obj in _reachable(root)
        if isinstance(obj, FORBIDDEN)
        for path in [path.replace("robot", name, 1)]
    ]
    assert leaks == []
    # The walk does find the simulator where it is public (the driver the interface wraps).
    assert any(
        isinstance(obj, Simulation)
        for _, obj in _reachable(
            RobotDriver(
                Simulation(robot.arm(Side.LEFT).joints and generate_scene(load_suite("basic"), 0).model)
            )
        )
    )
    # What it offers is what a real PR2 offers: actuators, joint states, gripper forces, the Kinect.
    assert {"base", "torso", "head", "arm", "gripper", "joint_states", "capture", "time", "wait"} <= set(
        dir(robot)
    )


def test_a_stage_that_raises_is_recorded_not_raised(robot: RobotInterface) -> None:
    pipeline = Pipeline(Algorithms().with_choices(["stable_pose=tests.plugins.scenarios:BrokenPose"]))
    side = generate_scene(load_suite("basic"), 0).truth.side
    assert side is not None
    result = pipeline.run(robot, side, np.random.default_rng(0))
    failed = result.failed
    assert failed is not None
    assert failed.stage is Stage.STABLE_POSE
    assert failed.failure is FailureReason.ERROR
    assert "RuntimeError: this plug-in has a bug" in failed.message
    assert [r.stage for r in result.records] == [Stage.PREPARE, Stage.MODEL_OBJECT, Stage.STABLE_POSE]
    assert result.scan is not None
    assert all(r.wall_time >= 0 and r.sim_time >= 0 for r in result.records)


def test_footprint_of_a_model(robot: RobotInterface) -> None:
    from placebench.stable_pose.gripper_model import GripperModel
    from placebench.stable_pose.thesis import ThesisStablePose
    from tests.test_placing import box_model

    model = box_model()
    pose = ThesisStablePose().compute(model, GripperModel.none())[0]
    # A 6 x 10 x 16 cm box rests on its largest face: 10 x 16 cm.
    assert footprint_area(model, pose) == pytest.approx(0.016, rel=0.05)
