"""How an episode lets go of the object, and when it ends: one rule for the environment and demos.

The gripper opens when an action asks (at the end of that step) by :data:`RELEASE_OPENING`, as
the thesis's placer opens it; the release time is when the fingers have parted (or 1 s later).
The episode goes on while the robot backs away and ends once the tool is :data:`CLEAR` from where
it let go, or :data:`RELEASE_TIMEOUT` after the release; then the judge watches the object settle.
Checked at the end of each step, from what the robot knows (its tool pose, its finger gap).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from placebench.constants import DRIVER
from placebench.robot.driver import RobotDriver
from placebench.robot.limits import GRIPPER_GAP_RANGE
from placebench.robot.names import Side

#: How far the fingers part on release, metres (as the thesis's placer opens them).
RELEASE_OPENING = 0.04
#: Simulated seconds the fingers get to part.
OPEN_TIMEOUT = 1.0
#: Distance the tool must back away from where it let go before the episode ends, metres.
CLEAR = 0.10
#: Simulated seconds after the release at which the episode ends anyway.
RELEASE_TIMEOUT = 10.0


@dataclass
class Release:
    """The release's progress (see the module docstring).

    Attributes:
        opened_at: When the gripper was told to open (None: not yet), s.
        gap: The gap it opens to, m.
        time: When the fingers had parted (None: not yet), s.
        tool: The tool's position then, shape (3,).
    """

    opened_at: float | None = None
    gap: float = 0.0
    time: float | None = None
    tool: NDArray[np.float64] | None = None

    def open(self, driver: RobotDriver, side: Side) -> None:
        """Opens the gripper (once)."""
        if self.opened_at is not None:
            return
        gripper = driver.gripper(side)
        self.gap = min(gripper.gap() + RELEASE_OPENING, GRIPPER_GAP_RANGE[1])
        gripper.open(self.gap, wait=False)
        self.opened_at = driver.sim.time

    def noted(self, opened_at: float, gap: float) -> None:
        """Takes an opening someone else commanded (the pipeline's, in a demonstration)."""
        if self.opened_at is None:
            self.opened_at, self.gap = opened_at, gap

    def update(self, driver: RobotDriver, side: Side) -> bool:
        """Checks the release at the end of a step; returns whether the episode is over."""
        if self.opened_at is None:
            return False
        now = driver.sim.time
        tool = driver.arm(side).tool_pose().position
        if self.time is None:
            parted = abs(driver.gripper(side).gap() - self.gap) < DRIVER.gripper_gap
            if parted or now - self.opened_at >= OPEN_TIMEOUT - 1e-9:
                self.time, self.tool = now, tool.copy()
            return False
        assert self.tool is not None
        return bool(np.linalg.norm(tool - self.tool) >= CLEAR or now - self.time >= RELEASE_TIMEOUT - 1e-9)
