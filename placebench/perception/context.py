"""What the pipeline tells stages 3-5 about the trial so far (:class:`StageContext`)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from placebench.geometry.footprint import Footprint
from placebench.robot.names import Side


@dataclass(frozen=True)
class StageContext:
    """The facts stages 3-5 share, handed to each explicitly (no stage reads another's state).

    Attributes:
        side: The gripper holding the object.
        footprint: The modelled object's footprint in its chosen stable pose, grown by the
            finger margin (support frame, metres).
        seen: Every point the robot has seen of the room so far (world frame, shape (N, 3)):
            empty before the surface search, its cloud after it.
    """

    side: Side
    footprint: Footprint
    seen: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))

    def with_seen(self, seen: NDArray[np.float64]) -> StageContext:
        """This context with ``seen`` as the room's points."""
        return replace(self, seen=seen)
