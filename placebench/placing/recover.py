"""The plug-in point ``recover``: look at what was set down, and take it again where it tipped.

It runs after the place stage let the object go. The thesis leaves what it set down as it is
(``none``); a better robot program looks, and where the object does not stand as planned (it
tipped over onto another face), picks it up again from above
(:class:`~placebench.placing.pick_up_tipped.PickUpTipped`). Where it holds the object again, the
pipeline models it in the new grip, computes its stable poses there and places it once more;
the judge judges that last release. The face the object was seen resting on when it was taken
(:attr:`Recovery.rested_on`) is a face it stands on; the pose on that face is tried first
(:func:`rested_first`).
"""

from __future__ import annotations

import abc
import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.placing.placer import PlaceResult
from placebench.stable_pose.stable_pose import StablePose

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface


logger = logging.getLogger(__name__)

#: A stable pose whose normal is within this of :attr:`Recovery.rested_on` is on the face the
#: object rested on, radians.
RESTED_MATCH = math.radians(15.0)
#: Only Module 2's first this many poses are moved ahead for it: the face an object came to rest
#: on holds it at rest, not against a release's kick, and one Module 2 ranks further down
#: may not hold against it (stop 60, moving it ahead from any rank: of the 7 trials whose
#: outcome that changed, the 3 where Module 2 had ranked it 3rd or 4th were gained; the 4 where
#: it had ranked it 6th-11th, below a first face with a barrier of 6-9 mm, turned 11-24 deg).
RESTED_RANK = 4


@dataclass(frozen=True)
class Recovery:
    """What the recover stage did.

    Attributes:
        picked_up: Whether the gripper holds the object again (at ``carry``).
        carry: The holding arm's carrying joints, shape (7,), radians.
        as_planned: Whether the object was seen standing as planned (None: not looked at).
        message: What happened.
        moved_base: Whether the base moved (the pipeline then approaches the surface again).
        rested_on: Where the object is held again: the surface's normal (up) when it was taken,
            in the tool frame of the grasp, shape (3,) (None: not held again). It points into
            the face the object rested on, as a stable pose's normal does.
    """

    picked_up: bool
    carry: NDArray[np.float64]
    as_planned: bool | None = None
    message: str = ""
    moved_base: bool = False
    rested_on: NDArray[np.float64] | None = None


class Recoverer(abc.ABC):
    """Plug-in point ``recover``: after the release, leave the object or take it again."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(
        self,
        robot: RobotInterface,
        context: StageContext,
        surface: Surface,
        place: PlaceResult,
        model: ObjectModel,
        rng: np.random.Generator,
    ) -> Recovery:
        """Looks at (or leaves) the object the place stage let go.

        Args:
            robot: The robot, its arm back at its carrying joints, the gripper empty.
            context: The side that held the object, what has been seen.
            surface: The surface it was set down on.
            place: The place stage's result (released; its planned tool pose at the release).
            model: The modelled object (tool frame at the release).
            rng: The stage's generator.

        Returns:
            Whether the object is held again, and the arm's carrying joints.
        """


class LeaveIt(Recoverer):
    """The thesis's program: what was set down stays as it is."""

    name = "none"

    def run(
        self,
        robot: RobotInterface,
        context: StageContext,
        surface: Surface,
        place: PlaceResult,
        model: ObjectModel,
        rng: np.random.Generator,
    ) -> Recovery:
        """Leaves the object; nothing moves and nothing is drawn."""
        return Recovery(False, robot.arm(context.side).joint_positions(), None, "left as it was")


def rested_first(
    poses: list[StablePose],
    rested_on: NDArray[np.float64] | None,
    match: float = RESTED_MATCH,
    rank: int = RESTED_RANK,
) -> list[StablePose]:
    """``poses`` with those on the face the object was seen resting on first.

    Such an object settled on that face after it tipped, so it stands on it; Module 2 run again
    on the new grip's model may rank another face higher (``full`` 172, stop 60: a banana taken
    from its side was set down 33 deg from it, and tipped again).

    Args:
        poses: Module 2's poses for the new grip, best first.
        rested_on: The surface's normal in the new grip's tool frame, shape (3,) (None: the
            poses as they are).
        match: Largest angle between a pose's normal and ``rested_on``, radians.
        rank: Only the first ``rank`` poses are moved ahead.

    Returns:
        The poses among the first ``rank`` within ``match`` of ``rested_on``, nearest first, then
        the others in order.
    """
    if rested_on is None or not poses:
        return poses
    up = np.asarray(rested_on, dtype=float) / float(np.linalg.norm(rested_on))
    angles = [math.acos(float(np.clip(np.asarray(p.normal) @ up, -1.0, 1.0))) for p in poses[:rank]]
    on = sorted((i for i, a in enumerate(angles) if a <= match), key=lambda i: angles[i])
    if on:
        logger.info(
            "the face it rested on first: Module 2's pose %d of %d, %.1f deg from it (score %.4g; "
            "the first's %.4g)",
            on[0],
            len(poses),
            math.degrees(angles[on[0]]),
            poses[on[0]].score,
            poses[0].score,
        )
    else:
        logger.info(
            "no pose among Module 2's first %d within %.0f deg of the face it rested on",
            rank,
            math.degrees(match),
        )
    return [poses[i] for i in on] + [p for i, p in enumerate(poses) if i not in on]
