"""The scene of a robot-free trial (``stable-pose`` suite): the object alone, settled on a floor."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from placebench.config import SuiteConfig
from placebench.geometry.pose import Pose
from placebench.scene.ground_truth import quaternion_for_normal, stable_poses
from placebench.scene.object_definition import ObjectDefinition
from placebench.scene.physical_object import PhysicalObject
from placebench.scene.physics_world import physics_only_spec
from placebench.scene.trial_scene import (
    HELD_BODY,
    SETTLE_TIMEOUT,
    START_KEYFRAME,
    TrialScene,
    scene_truth,
    write_start,
)
from placebench.sim.mjcf import compile_spec
from placebench.sim.settle import wait_until_settled
from placebench.sim.simulation import Simulation


def robot_free_scene(
    cfg: SuiteConfig,
    trial: int,
    seed0: int,
    held: PhysicalObject,
    definition: ObjectDefinition,
    scale: float,
    rng: np.random.Generator,
) -> TrialScene:
    """The object alone on a floor, settled in one of its true stable poses drawn from ``rng``."""
    spec = physics_only_spec()
    spec.worldbody.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1])
    spec.worldbody.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.05], rgba=[0.3, 0.4, 0.5, 1.0]
    )
    poses = stable_poses(held)
    if poses:
        pose = poses[int(rng.integers(len(poses)))]
        quat = quaternion_for_normal(pose.support_normal, float(rng.uniform(-math.pi, math.pi)))
    else:
        quat = np.array([1.0, 0.0, 0.0, 0.0])
    rest = Pose.from_arrays(np.zeros(3), quat).transform_points(np.asarray(held.mesh.vertices))
    held.add_to_spec(spec, HELD_BODY, (0.0, 0.0, -float(rest[:, 2].min()) + 0.001), quat)
    start = spec.add_key(name=START_KEYFRAME, time=0.0)  # the settled state, once found
    model = compile_spec(spec)
    sim = Simulation(model)
    sim.reset()
    wait_until_settled(sim, [HELD_BODY], timeout=SETTLE_TIMEOUT)
    write_start(start, model, sim.data)
    no_robot = {"side": None, "grasp": None, "surfaces": (), "non_surfaces": (), "furniture": ()}
    truth = scene_truth(cfg, trial, seed0, definition, scale, **no_robot)
    return TrialScene(spec, model, truth, held)
