"""The simulation core: stepping, controllers, stability checks, settling and grasp modes."""

from placebench.sim.controller import Controller
from placebench.sim.grasp import GraspMode
from placebench.sim.settle import SettleMonitor, SettleResult, wait_until_settled
from placebench.sim.simulation import Simulation

__all__ = [
    "Controller",
    "GraspMode",
    "SettleMonitor",
    "SettleResult",
    "Simulation",
    "wait_until_settled",
]
