"""Building a trial's world: scene, simulation, driver, the stages' robot interface, the monitor.

Build, then run: every consumer of a trial (the runner, the ``dm_env`` environment, the
held-object scan, the benchmarks and the tests) gets its world from :func:`build_trial_world`, so
they all start from the same state with the suite's grasp mode and the judge's monitor attached.
:class:`TrialWorld` holds the simulator and the truth: it is the judge's, never a stage's (a
stage gets :attr:`TrialWorld.robot` only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from placebench.evaluation.trial_monitor import TrialMonitor
from placebench.geometry.pose import Pose
from placebench.robot.capture_log import CaptureLog
from placebench.robot.capture_noise import CaptureNoise
from placebench.robot.depth_render import DepthBackend, resolve_backend
from placebench.robot.driver import RobotDriver
from placebench.robot.grasp import GraspMode
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.scene.trial_scene import HELD_BODY, START_KEYFRAME, TrialScene
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class TrialWorld:
    """A trial's world at its start keyframe.

    Attributes:
        scene: The generated scene (model, truth, the held object).
        sim: The simulation.
        driver: The robot driver.
        robot: The narrow interface the stages get.
        monitor: The judge's monitor (robot-scene contacts, the held object's poses).
    """

    scene: TrialScene
    sim: Simulation
    driver: RobotDriver
    robot: RobotInterface
    monitor: TrialMonitor

    @property
    def side(self) -> Side:
        """The gripper holding the object."""
        assert self.scene.truth.side is not None
        return self.scene.truth.side

    def object_in_tool(self, side: Side | None = None) -> Pose:
        """The held object's true pose in a gripper's tool frame, now (truth).

        Args:
            side: The gripper (the one holding it at the start by default; the other after a
                hand-over).
        """
        body = self.scene.model.body(HELD_BODY).id
        d = self.sim.data
        obj = Pose.from_arrays(d.xpos[body].copy(), d.xquat[body].copy())
        return self.driver.arm(side or self.side).tool_pose().inverse() @ obj


def build_trial_world(
    scene: TrialScene,
    grasp_mode: GraspMode | str = GraspMode.PHYSICAL,
    sensors: np.random.SeedSequence | None = None,
    log: CaptureLog | None = None,
    depth: DepthBackend = DepthBackend.AUTO,
) -> TrialWorld:
    """The world of ``scene``, reset to its start keyframe.

    Args:
        scene: A robot scene (with the PR2 holding the object).
        grasp_mode: How the grippers hold (the suite's ``robot.grasp_mode``).
        sensors: The trial's sensor seed (``Stream.SENSORS``): one noise stream per capture.
        log: The judge's capture log, where the judge needs the captures' labels.
        depth: The head Kinect's depth backend (``auto``: rendered where OpenGL exists).
    """
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    driver = RobotDriver(sim, grasp_mode=grasp_mode)
    monitor = TrialMonitor(scene.model, HELD_BODY)
    sim.add_controller(monitor)
    robot = RobotInterface(
        sim, driver, noise=CaptureNoise(sensors), log=log, depth_backend=resolve_backend(depth)
    )
    return TrialWorld(scene, sim, driver, robot, monitor)
