"""The plug-in point ``place``: set the held object down on the found surface.

A :class:`Placer` gets the robot, the stage context (the holding side, the footprint, what has
been seen), the surface, the stable pose and the modelled object, and returns a
:class:`PlaceResult`. The thesis's placer is :class:`~placebench.placing.thesis_placer.ThesisPlacer`.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from placebench.geometry.pose import Pose
from placebench.outcomes import FailureReason
from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.placing.site_selection import PlacementSite
from placebench.stable_pose.stable_pose import StablePose

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface


@dataclass(frozen=True)
class PlaceResult:
    """Outcome of the place stage.

    Attributes:
        released: Whether the object was set down and let go.
        site: The site used (None if none).
        roll: The roll angle used, radians.
        tool_pose: The planned tool pose at release, world frame (None if not released).
        release_time: Simulated time the fingers opened, seconds.
        candidates: Candidates (site x roll) tried.
        failures: Count of each candidate failure reason.
        failure: The stage's failure reason (None when released).
        message: What happened.
        descent_blocked: Whether the descent stopped early (the object touched).
        pose_rank: Which stable pose was used: 0 the best-ranked, k the k-th alternative.
    """

    released: bool
    site: PlacementSite | None
    roll: float | None
    tool_pose: Pose | None
    release_time: float | None
    candidates: int
    failures: dict[str, int] = field(default_factory=dict)
    failure: FailureReason | None = None
    message: str = ""
    descent_blocked: bool = False
    pose_rank: int = 0

    @staticmethod
    def not_released(
        candidates: int, failures: dict[str, int], reason: FailureReason, message: str
    ) -> PlaceResult:
        """The outcome when no candidate got as far as being executed."""
        return PlaceResult(False, None, None, None, None, candidates, failures, reason, message)


class Placer(abc.ABC):
    """Plug-in point ``place``: set the held object down on the surface in the stable pose."""

    name: ClassVar[str] = ""

    @property
    def pose_fallbacks(self) -> int:
        """How many of the ``alternatives`` handed to :meth:`run` it may fall back on, best first.

        The pipeline hands their footprints to the earlier stages
        (:attr:`StageContext.alternatives <placebench.perception.context.StageContext.alternatives>`),
        so an approach looks for room only for poses the placer will try. None by default.
        """
        return 0

    @abc.abstractmethod
    def run(
        self,
        robot: RobotInterface,
        context: StageContext,
        surface: Surface,
        pose: StablePose,
        model: ObjectModel,
        rng: np.random.Generator,
        alternatives: Sequence[StablePose] = (),
    ) -> PlaceResult:
        """Places the object held by ``context.side`` (the base already stands at the surface).

        Args:
            robot: The robot.
            context: The holding side, the object's footprint, what has been seen.
            surface: The found surface.
            pose: The stable pose to set the object down in (tool frame).
            model: The modelled object (tool frame).
            rng: The stage's generator (IK restarts, planner).
            alternatives: The next-ranked stable poses, best first, for a placer that may fall
                back on one where its site selection finds no place for ``pose``.
        """
