"""Shared fixtures: the compiled PR2 scene and scenes with an object held in a gripper."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported: headless rendering

from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from placebench.geometry.pose import Pose
from placebench.robot.driver import RobotDriver
from placebench.robot.grasp import GraspMode, add_grasp_welds
from placebench.robot.gripper import preload_fingers
from placebench.robot.model import load_scene_model, load_scene_spec
from placebench.robot.names import Side
from placebench.sim.mjcf import compile_spec
from placebench.sim.simulation import Simulation


@pytest.fixture(scope="session")
def scene_model() -> mujoco.MjModel:
    return load_scene_model()


@pytest.fixture
def sim(scene_model: mujoco.MjModel) -> Simulation:
    s = Simulation(scene_model)
    s.reset("home")
    return s


@pytest.fixture
def driver(sim: Simulation) -> RobotDriver:
    return RobotDriver(sim)


@dataclass
class HeldObject:
    sim: Simulation
    driver: RobotDriver
    side: Side
    body_id: int

    def pose(self) -> Pose:
        d = self.sim.data
        return Pose.from_arrays(d.xpos[self.body_id], d.xquat[self.body_id])

    def pose_in_tool(self) -> Pose:
        return self.driver.arm(self.side).tool_pose().inverse() @ self.pose()


def make_held_object(shape: str, mass: float, side: Side, mode: GraspMode = GraspMode.PHYSICAL) -> HeldObject:
    """A home-pose scene with a box or cylinder between the fingers of ``side``, gripper closed."""
    spec = load_scene_spec()
    body = spec.worldbody.add_body(name="held", pos=[3.0, 0.0, 1.0])
    body.add_freejoint()
    if shape == "box":
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.04, 0.025, 0.06], mass=mass)
        width = 0.05
    elif shape == "cylinder":
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.03, 0.05], mass=mass)
        width = 0.06
    else:
        raise ValueError(shape)
    add_grasp_welds(spec, "held")
    model = compile_spec(spec)
    sim = Simulation(model)
    sim.reset("home")
    driver = RobotDriver(sim, grasp_mode=mode)
    tool = driver.arm(side).tool_pose()
    bid = model.body("held").id
    qadr = model.jnt_qposadr[model.body_jntadr[bid]]
    sim.data.qpos[qadr : qadr + 3] = tool.position
    sim.data.qpos[qadr + 3 : qadr + 7] = tool.quaternion
    preload_fingers(sim, side, width + 0.004)
    state = driver.gripper(side).close(force=60.0)
    assert state.in_contact, state
    return HeldObject(sim, driver, side, bid)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)
