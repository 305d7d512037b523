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
        alternatives: The footprints, likewise grown, of the next-ranked stable poses the place
            stage may fall back on (:attr:`Placer.pose_fallbacks
            <placebench.placing.placer.Placer.pose_fallbacks>`), best first: a stage choosing
            where the object will go (``approach=room``) may look for room for these where the
            chosen pose has none.
        carried: The modelled object's hull vertices in the holding gripper's tool frame, shape
            (K, 3), metres: a stage driving the base keeps them clear of what was seen
            (:mod:`~placebench.motion.carried_sweep`); empty: not checked.
    """

    side: Side
    footprint: Footprint
    seen: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    alternatives: tuple[Footprint, ...] = ()
    carried: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))

    @property
    def footprints(self) -> tuple[Footprint, ...]:
        """The chosen pose's footprint, then the alternatives', in rank order."""
        return (self.footprint, *self.alternatives)

    def with_seen(self, seen: NDArray[np.float64]) -> StageContext:
        """This context with ``seen`` as the room's points."""
        return replace(self, seen=seen)
