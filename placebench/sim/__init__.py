"""The simulation core: MJCF compilation, stepping, controllers, stability checks and settling.

Nothing here knows the robot: ``placebench.robot`` builds on it.
"""

from placebench.sim.controller import Controller
from placebench.sim.settle import SettleMonitor, SettleResult, wait_until_settled
from placebench.sim.simulation import Simulation

__all__ = [
    "Controller",
    "SettleMonitor",
    "SettleResult",
    "Simulation",
    "wait_until_settled",
]
