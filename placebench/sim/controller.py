"""The controller interface the simulation runs at every control tick."""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from placebench.sim.simulation import Simulation


class Controller(abc.ABC):
    """A feedback law that writes actuator commands once per control period.

    Controllers must only write ``sim.data.ctrl`` (and their own state); the simulation calls
    :meth:`update` before each block of physics substeps.
    """

    @abc.abstractmethod
    def update(self, sim: Simulation) -> None:
        """Writes this controller's actuator commands for the next control period.

        Args:
            sim: The running simulation.
        """
