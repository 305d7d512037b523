"""One placing episode: the core the ``dm_env`` and Gymnasium environments share.

An episode is one trial of a suite: the scene ``placebench run`` generates for that (master seed,
suite, trial index), built by the judge's own world builder
(:func:`~placebench.evaluation.trial_world.build_trial_world`), and judged by its own judge
(:func:`~placebench.evaluation.placing_judge.judge_placing`) when the gripper opens. In between,
each step carries out one action's :class:`~placebench.env.targets.Targets` for ``step`` simulated
seconds. Observations are what the robot senses (:meth:`Episode.observe`), never the scene's truth.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from placebench.config import SuiteConfig
from placebench.env.actions import ActionMode, action_bounds, to_targets
from placebench.env.release import Release
from placebench.env.targets import Targets, TargetServo
from placebench.env.trial_judge import trial_world
from placebench.evaluation.placing_judge import PlacingVerdict, judge_placing
from placebench.evaluation.trial_world import TrialWorld
from placebench.geometry.pose import Pose
from placebench.robot.driver import RobotDriver
from placebench.robot.kinect import DepthCamera, DepthMode
from placebench.robot.names import Side
from placebench.seeding import Stream, stream_rng


def robot_observation(driver: RobotDriver, side: Side) -> dict[str, NDArray[Any]]:
    """The observation's keys that need no camera: joint states, the gripper, odometry."""
    states = driver.sensors.joint_states()
    gripper = driver.gripper(side)
    base = driver.base.pose()
    return {
        "joint_positions": states.positions.astype(np.float64),
        "joint_velocities": states.velocities.astype(np.float64),
        "gripper_gap": np.array([gripper.gap()], dtype=np.float64),
        "pad_forces": np.asarray(gripper.pad_forces(), dtype=np.float64),
        "base_pose": np.array([base.x, base.y, base.yaw], dtype=np.float64),
    }


@dataclass(frozen=True)
class EpisodeConfig:
    """How episodes run.

    Attributes:
        step: Simulated seconds per step.
        time_limit: Simulated seconds before the episode is truncated.
        image_size: Depth image ``(width, height)``, pixels (``(0, 0)``: no depth image).
        action_mode: The action space.
        cloud_points: Points of the modelled object's cloud in the observation (0: no scan; the
            scan, Module 1's ``multiview``, runs at reset and takes about 20 simulated seconds).
    """

    step: float = 0.1
    time_limit: float = 120.0
    image_size: tuple[int, int] = (160, 120)
    action_mode: ActionMode = ActionMode.JOINT_TARGETS
    cloud_points: int = 0


class Episode:
    """A trial of ``suite`` as an episode (see the module docstring).

    Args:
        suite: The resolved suite.
        master_seed: The master seed of its trials.
        trial: The trial index.
        config: How the episode runs.
    """

    def __init__(self, suite: SuiteConfig, master_seed: int, trial: int, config: EpisodeConfig) -> None:
        self.suite, self.master_seed, self.trial, self.config = suite, master_seed, trial, config
        self.world: TrialWorld = trial_world(suite, master_seed, trial)
        self.scene, self.side = self.world.scene, self.world.side
        self.sim, self.driver = self.world.sim, self.world.driver
        self._rng = stream_rng(master_seed, suite.name, trial, Stream.PIPELINE)
        self.cloud = self._scan() if config.cloud_points else None
        self._object_in_tool = self.world.object_in_tool()  # truth: the judge's intended pose
        self.servo = TargetServo(self.driver, self.side, config.step)
        self.sim.add_controller(self.servo)
        w, h = config.image_size
        self.camera = (
            DepthCamera(self.scene.model, w, h, mode=DepthMode.NORMAL, backend=self.world.robot.depth_backend)
            if w and h
            else None
        )
        self.bounds = action_bounds(config.action_mode, self.driver, self.side)
        self.targets = Targets.current(self.driver, self.side)
        self.start = self.sim.time
        self.verdict: PlacingVerdict | None = None
        self.release = Release()
        self._intended: Pose | None = None
        self._ik: Any = None

    def hold_action(self) -> NDArray[np.float64]:
        """The action that keeps the robot where it is aimed now (in ``joint_targets``'s layout)."""
        return self.targets.as_action()

    @property
    def joint_count(self) -> int:
        """Joints in the joint-state observation."""
        return len(self.driver.sensors.joint_states().names)

    def step(self, action: NDArray[np.float64]) -> PlacingVerdict | None:
        """Carries out one action; returns the judge's verdict once the episode is over.

        An action that asks to release opens the gripper at the end of its step; the episode goes
        on while the robot backs away, and is over once the tool is clear of the object
        (:mod:`placebench.env.release`).
        """
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), self.bounds.low, self.bounds.high)
        targets = to_targets(self.config.action_mode, a, self.targets, self._solve_ik)
        self.targets = targets
        self.servo.aim(targets)
        self.sim.run_for(self.config.step)
        if targets.release and self.release.opened_at is None:
            # Let go at the end of the step, where its targets were reached (placebench.env.release).
            self._intended = self.driver.arm(self.side).tool_pose() @ self._object_in_tool
            self.release.open(self.driver, self.side)
        if not self.release.update(self.driver, self.side):
            return None
        assert self.release.time is not None
        assert self._intended is not None
        release, intended = self.release.time, self._intended
        self.world.monitor.watch_collisions = False
        # A policy names no surface: resting on any true placement surface counts.
        surfaces = [s.body for s in self.scene.truth.surfaces]
        self.verdict = judge_placing(
            self.sim, self.scene.truth, self.world.monitor, release, intended, surfaces
        )
        return self.verdict

    @property
    def truncated(self) -> bool:
        """Whether the episode ran out of simulated time before it was over."""
        return self.verdict is None and self.sim.time - self.start >= self.config.time_limit - 1e-9

    def observe(self) -> dict[str, NDArray[Any]]:
        """What the robot senses now: depth image, joint states, gripper, odometry (and the cloud)."""
        obs = robot_observation(self.driver, self.side)
        if self.camera is not None:
            self.sim.forward()
            obs["depth"] = self.camera.capture(self.sim.data, self._rng).depth.astype(np.float32)
        if self.cloud is not None:
            obs["object_cloud"] = self.cloud
        return obs

    def _scan(self) -> NDArray[np.float32]:
        """Module 1's scan at reset: the modelled object's cloud in the tool frame, fixed size."""
        from placebench.pipeline.catalog import MODEL_OBJECT

        arm = self.driver.arm(self.side)
        carry = arm.joint_positions()
        scan = MODEL_OBJECT.create("multiview").run(self.world.robot, self.side, self._rng)
        arm.move_to(carry)
        points = np.asarray(scan.model.points, dtype=np.float64)
        n = self.config.cloud_points
        pick = self._rng.choice(len(points), size=n, replace=len(points) < n)
        return points[pick].astype(np.float32)

    def _solve_ik(self, tool: Pose) -> NDArray[np.float64]:
        """Arm joints for a world tool pose (mink IK from the current arm position)."""
        from placebench.motion.ik import ArmIK
        from placebench.motion.planning_world import PlanningWorld

        base = self.driver.base.pose()
        key = (round(base.x, 3), round(base.y, 3), round(base.yaw, 3), round(self.driver.torso.height(), 3))
        if self._ik is None or self._ik[0] != key:  # the planning world moves with the base and torso
            world = PlanningWorld(self.driver.sensors.joint_states(), self.side)
            self._ik = (key, ArmIK(world, avoid_collisions=False, restarts=2))
        result = self._ik[1].solve(tool, self.targets.arm, self._rng)
        return np.asarray(result.q, dtype=np.float64)
