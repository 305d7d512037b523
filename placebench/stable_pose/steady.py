"""``thesis-steady``: the thesis's choice, unless its face would roll and another would not.

``tipping`` ranks every feasible face by its tipping barrier. Measured in the robot that ranking
costs more than it gains (README, placing-quality figures): on the boxes and cans the thesis
already places, a face with a higher barrier is often a smaller one that the release turns.
``thesis-steady`` keeps the thesis's order (largest feasible patch first, Algorithm 7) and
changes one thing: a face whose barrier (:func:`~placebench.stable_pose.tipping.tipping_barrier`,
the rise of the centre of mass it takes to roll or tip the object off, on the modelled hull) is
below :data:`~placebench.stable_pose.tipping.MIN_BARRIER` goes after every face that would not
roll. Where every feasible face would roll, the thesis's order stands. It never takes a face the
fingers cut (no drop), so the placer releases every face as the thesis's would.
"""

from __future__ import annotations

from placebench.perception.object_model import ObjectModel
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose
from placebench.stable_pose.thesis import MAX_CANDIDATES, RELAXATION, ThesisStablePose
from placebench.stable_pose.tipping import MIN_BARRIER, with_barriers


class SteadyStablePose(ThesisStablePose):
    """The thesis's feasible patches, largest first, those that would roll moved last.

    Args:
        relaxation: The patches' relaxation angle, radians (the thesis's 10 deg).
        min_barrier: A face with a smaller tipping barrier would roll, metres.
        seed: The RANSAC's seed.
    """

    name = "thesis-steady"

    def __init__(
        self, relaxation: float = RELAXATION, min_barrier: float = MIN_BARRIER, seed: int = 0
    ) -> None:
        super().__init__(relaxation, seed)
        self.min_barrier = min_barrier

    def compute(self, model: ObjectModel, gripper: GripperModel) -> list[StablePose]:
        """The thesis's order with the faces that would roll after the rest (score: the barrier).

        At most as many as the thesis returns (``MAX_CANDIDATES``), taken from every feasible
        patch, so a steady fourth patch comes before three that roll.
        """
        scored = with_barriers(self, model, gripper)
        steady = [p for p in scored if p.score >= self.min_barrier]
        rolling = [p for p in scored if p.score < self.min_barrier]
        return (steady + rolling)[:MAX_CANDIDATES]
