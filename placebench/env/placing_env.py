"""The placing task as a ``dm_env`` environment, scored by the benchmark's judge.

Each episode is one trial of a suite (the same scene as ``placebench run`` generates for that
trial index and master seed). The observation is what the robot senses (head depth image, joint
states, the holding gripper's gap and pad forces), never the scene's ground truth. The action
commands the holding arm, the base, the head and the gripper for one control step; the episode
ends when the gripper opens (the object is released), after which the judge lets the object settle
and gives reward 1 for a placing success and 0 otherwise, or when the time limit passes (reward
0, a truncation with discount 1).

Action layout (``action_spec()``, shape (13,), each bounded):

====== ================================================================
0-6    arm joint position change this step, rad (holding arm)
7-9    base motion this step in its own frame: forward m, left m, turn rad
10-11  head pan and tilt targets, rad
12     gripper: > 0 opens (releases), otherwise keeps holding
====== ================================================================
"""

from __future__ import annotations

import math
from typing import Any

import dm_env
import numpy as np
from dm_env import specs

from placebench.config import SuiteConfig, load_suite
from placebench.evaluation.placing_judge import PlacingVerdict, judge_placing
from placebench.evaluation.trial_world import build_trial_world
from placebench.geometry.pose import PlanarPose, Pose
from placebench.robot.kinect import DepthCamera, DepthMode
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.scene.scene_builder import generate_scene
from placebench.scene.trial_scene import TrialScene
from placebench.seeding import Stream, stream_rng

#: Largest arm joint change per step, rad.
MAX_JOINT_STEP = 0.1
#: Largest base translation per step, m, and turn per step, rad.
MAX_BASE_STEP = (0.05, 0.05, 0.1)


class PlacingEnv(dm_env.Environment):
    """Placing trials of a suite as episodes.

    Args:
        suite: Suite name or a resolved suite.
        master_seed: The run's master seed (episodes use its trials).
        first_trial: Trial index of the first episode; each reset moves to the next.
        control_period: Simulated seconds per step.
        time_limit: Simulated seconds per episode before truncation.
        image_size: Depth image ``(width, height)``, pixels.
    """

    def __init__(
        self,
        suite: str | SuiteConfig = "basic",
        master_seed: int = 0,
        first_trial: int = 0,
        control_period: float = 0.1,
        time_limit: float = 120.0,
        image_size: tuple[int, int] = (160, 120),
    ) -> None:
        self.suite = load_suite(suite) if isinstance(suite, str) else suite
        self.master_seed = master_seed
        self.control_period = control_period
        self.time_limit = time_limit
        self.image_size = image_size
        self._next_trial = first_trial
        self.trial = first_trial
        self._scene: TrialScene | None = None
        self._done = True
        self.verdict: PlacingVerdict | None = None
        self._joint_count = 0

    # -- specs ----------------------------------------------------------------------------------

    def _ensure_scene(self) -> TrialScene:
        if self._scene is None:
            self._scene = generate_scene(self.suite, self._next_trial, self.master_seed)
            world = build_trial_world(self._scene, self.suite.robot.grasp_mode)
            self._joint_count = len(world.driver.sensors.joint_states().names)
        return self._scene

    def observation_spec(self) -> dict[str, specs.Array]:
        """Depth image, joint positions/velocities, gripper gap and pad forces."""
        self._ensure_scene()
        w, h = self.image_size
        j = self._joint_count
        return {
            "depth": specs.Array((h, w), np.float32, "depth"),
            "joint_positions": specs.Array((j,), np.float64, "joint_positions"),
            "joint_velocities": specs.Array((j,), np.float64, "joint_velocities"),
            "gripper_gap": specs.Array((), np.float64, "gripper_gap"),
            "pad_forces": specs.Array((2,), np.float64, "pad_forces"),
        }

    def action_spec(self) -> specs.BoundedArray:
        """See the module docstring."""
        step = [MAX_JOINT_STEP] * 7
        lo = np.array([*(-s for s in step), *(-s for s in MAX_BASE_STEP), -math.pi, -0.5, -1.0])
        hi = np.array([*step, *MAX_BASE_STEP, math.pi, 1.3, 1.0])
        return specs.BoundedArray((13,), np.float64, lo, hi, "action")

    def reward_spec(self) -> specs.Array:
        """1 for a placing success at the end of the episode, else 0."""
        return specs.Array((), np.float64, "reward")

    # -- episodes -------------------------------------------------------------------------------

    def reset(self) -> dm_env.TimeStep:
        """Starts the next trial."""
        self._scene = None
        scene = self._ensure_scene()
        self.trial = self._next_trial
        self._next_trial += 1
        truth = scene.truth
        assert truth.side is not None
        self.side = truth.side
        world = build_trial_world(scene, self.suite.robot.grasp_mode)
        self.sim, self.driver, self.monitor = world.sim, world.driver, world.monitor
        self.camera = DepthCamera(scene.model, *self.image_size, mode=DepthMode.NORMAL)
        self._rng = stream_rng(self.master_seed, self.suite.name, self.trial, Stream.PIPELINE)
        self._object_in_tool = world.object_in_tool()
        self._start = self.sim.time
        self._done = False
        self.verdict = None
        return dm_env.restart(self._observe())

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        """Applies one action for a control period (see the module docstring)."""
        if self._done:
            return self.reset()
        spec = self.action_spec()
        a = np.clip(np.asarray(action, dtype=float).reshape(13), spec.minimum, spec.maximum)
        arm = self.driver.arm(self.side)
        q = arm.joints.clip(arm.joint_positions() + a[:7])
        arm.move_to(q, speed_scale=1.0, wait=False)
        here = self.driver.base.pose()
        c, s = math.cos(here.yaw), math.sin(here.yaw)
        goal = PlanarPose(here.x + c * a[7] - s * a[8], here.y + s * a[7] + c * a[8], here.yaw + a[9])
        self.driver.base.go_to(goal, wait=False)
        self.driver.head.move_to(float(a[10]), float(a[11]), wait=False)
        gripper = self.driver.gripper(self.side)
        if a[12] > 0:
            tool = arm.tool_pose()
            gripper.open(GRIPPER_GAP_RANGE[1], wait=False)
            release = self.sim.time
            self.sim.run_for(self.control_period)
            return self._finish(release, tool @ self._object_in_tool)
        self.sim.run_for(self.control_period)
        if self.sim.time - self._start >= self.time_limit:
            self._done = True
            return dm_env.truncation(0.0, self._observe())
        return dm_env.transition(0.0, self._observe())

    def _finish(self, release: float, intended: Pose) -> dm_env.TimeStep:
        scene = self._ensure_scene()
        self.monitor.watch_collisions = False
        self.driver.base.stop()
        # A policy names no surface: resting on any true placement surface counts.
        surfaces = [s.body for s in scene.truth.surfaces]
        verdict = judge_placing(self.sim, scene.truth, self.monitor, release, intended, surfaces)
        self.verdict = verdict
        self._done = True
        return dm_env.termination(1.0 if verdict.success else 0.0, self._observe())

    def _observe(self) -> dict[str, Any]:
        states = self.driver.sensors.joint_states()
        gripper = self.driver.gripper(self.side)
        self.sim.forward()
        frame = self.camera.capture(self.sim.data, self._rng)
        return {
            "depth": frame.depth.astype(np.float32),
            "joint_positions": states.positions.copy(),
            "joint_velocities": states.velocities.copy(),
            "gripper_gap": np.float64(gripper.gap()),
            "pad_forces": np.asarray(gripper.pad_forces(), dtype=float),
        }
