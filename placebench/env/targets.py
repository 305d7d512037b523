"""What an environment's action asks of the robot for one step, and the servo that carries it out.

Every action space of the environments (:mod:`placebench.env.actions`) is turned into
:class:`Targets`: where the holding arm's joints, the torso, the head and the base should be at the
end of the step, and whether to open the gripper. :class:`TargetServo` moves the position targets
from the previous step's to the new ones linearly over the step (the PR2's position servos then
follow, as they follow the pipeline's trajectories), and hands the base's target to the base
controller as its goal (driven at the base's speed limits, as the pipeline drives it); the pose
the episode started at means "no base command" until another target comes. A sequence of targets
sampled from the pipeline's commands reproduces its motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.pose import PlanarPose
from placebench.robot.driver import RobotDriver
from placebench.robot.names import Side
from placebench.sim.controller import Controller
from placebench.sim.simulation import Simulation


@dataclass(frozen=True)
class Targets:
    """The robot's targets at the end of a step.

    Attributes:
        arm: The holding arm's joint positions, shape (7,), rad.
        torso: Torso lift, m.
        head: Head pan and tilt, shape (2,), rad.
        base: The base's goal pose in the odometry frame (the base controller drives to it).
        release: Whether to open the gripper (and end the episode).
    """

    arm: NDArray[np.float64]
    torso: float
    head: NDArray[np.float64]
    base: PlanarPose
    release: bool = False

    def as_action(self) -> NDArray[np.float64]:
        """These targets as a ``joint_targets`` action, shape (14,) (:mod:`placebench.env.actions`)."""
        b = self.base
        return np.array([*self.arm, self.torso, *self.head, b.x, b.y, b.yaw, 1.0 if self.release else -1.0])

    @staticmethod
    def current(driver: RobotDriver, side: Side, idle_base: PlanarPose | None = None) -> Targets:
        """The targets the robot's servos are aimed at now.

        Args:
            driver: The robot.
            side: The holding arm.
            idle_base: The base target while the base controller has no goal (default: the
                base's pose now).
        """
        sim = driver.sim
        arm = driver.arm(side).joints
        head = driver.head.joints
        torso = driver.torso.joints
        return Targets(
            sim.data.ctrl[arm.ctrl_index].copy(),
            float(sim.data.ctrl[torso.ctrl_index][0]),
            sim.data.ctrl[head.ctrl_index].copy(),
            driver.base.controller.goal or idle_base or driver.base.pose(),
        )


class TargetServo(Controller):
    """Carries out :class:`Targets`, one step at a time (see the module docstring).

    Add it after the driver's controllers: it overwrites their commands each tick.

    Args:
        driver: The robot.
        side: The holding arm.
        step: Simulated seconds per environment step.
    """

    def __init__(self, driver: RobotDriver, side: Side, step: float) -> None:
        self._driver = driver
        self._side = side
        self._step = step
        self._from = Targets.current(driver, side)
        self._to = self._from
        self._t0 = driver.sim.time
        #: The base pose the episode started at: as a target, "no base command" until another comes.
        self._idle = self._from.base

    def aim(self, targets: Targets) -> None:
        """Starts a step toward ``targets`` (clipped to the joints' limits)."""
        d = self._driver
        arm, torso, head = d.arm(self._side).joints, d.torso.joints, d.head.joints
        self._from = self._state_now()
        self._to = Targets(
            arm.clip(np.asarray(targets.arm, dtype=float)),
            float(torso.clip(np.array([targets.torso]))[0]),
            head.clip(np.asarray(targets.head, dtype=float)),
            targets.base,
            targets.release,
        )
        self._t0 = d.sim.time
        if targets.base != self._idle:  # a base goal: the base controller drives to it from this tick
            d.base.controller.goal = targets.base

    def _state_now(self) -> Targets:
        """Where the targets stand now (mid-step if a step was cut short)."""
        s = self._fraction(self._driver.sim.time)
        a, b = self._from, self._to
        return Targets(
            a.arm + s * (b.arm - a.arm),
            a.torso + s * (b.torso - a.torso),
            a.head + s * (b.head - a.head),
            b.base,
        )

    def _fraction(self, t: float) -> float:
        return float(np.clip((t - self._t0) / self._step, 0.0, 1.0)) if self._step > 0 else 1.0

    def update(self, sim: Simulation) -> None:
        """Commands the interpolated targets for the end of this control period.

        The targets are reached at the step's last tick, as the pipeline's trajectory controllers
        command their reference for the end of each tick; a demonstration's targets are those
        commands at each step's last tick (:mod:`placebench.env.demonstrations`).
        """
        d = self._driver
        s = self._fraction(sim.time + sim.control_period)
        a, b = self._from, self._to
        ctrl = sim.data.ctrl
        ctrl[d.arm(self._side).joints.ctrl_index] = a.arm + s * (b.arm - a.arm)
        ctrl[d.torso.joints.ctrl_index] = a.torso + s * (b.torso - a.torso)
        ctrl[d.head.joints.ctrl_index] = a.head + s * (b.head - a.head)
