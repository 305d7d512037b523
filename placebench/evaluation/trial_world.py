"""Building a trial's world: scene, simulation, driver, the stages' robot interface, the monitor.

Build, then run: every consumer of a trial (the runner, the ``dm_env`` environment, the
held-object scan, the benchmarks and the tests) gets its world from :func:`build_trial_world`, so
they all start from the same state with the suite's grasp mode and the judge's monitor attached.
:class:`TrialWorld` holds the simulator and the truth: it is the judge's, never a stage's (a
stage gets :attr:`TrialWorld.robot` only).
"""

from __future__ import annotations

from dataclasses import dataclass

from placebench.evaluation.trial_monitor import TrialMonitor
from placebench.geometry.pose import Pose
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

    def object_in_tool(self) -> Pose:
        """The held object's true pose in the holding gripper's tool frame, now (truth)."""
        body = self.scene.model.body(HELD_BODY).id
        d = self.sim.data
        obj = Pose.from_arrays(d.xpos[body].copy(), d.xquat[body].copy())
        return self.driver.arm(self.side).tool_pose().inverse() @ obj


def build_trial_world(scene: TrialScene, grasp_mode: GraspMode | str = GraspMode.PHYSICAL) -> TrialWorld:
    """The world of ``scene``, reset to its start keyframe.

    Args:
        scene: A robot scene (with the PR2 holding the object).
        grasp_mode: How the grippers hold (the suite's ``robot.grasp_mode``).
    """
    sim = Simulation(scene.model)
    sim.reset(START_KEYFRAME)
    driver = RobotDriver(sim, grasp_mode=grasp_mode)
    monitor = TrialMonitor(scene.model, HELD_BODY)
    sim.add_controller(monitor)
    return TrialWorld(scene, sim, driver, RobotInterface(sim, driver), monitor)
