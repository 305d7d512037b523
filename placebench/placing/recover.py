"""The plug-in point ``recover``: look at what was set down, and take it again where it tipped.

It runs after the place stage let the object go. The thesis leaves what it set down as it is
(``none``); a better robot program looks, and where the object does not stand as planned (it
tipped over onto another face), picks it up again from above
(:class:`~placebench.placing.pick_up_tipped.PickUpTipped`). Where it holds the object again, the
pipeline models it in the new grip, computes its stable poses there and places it once more;
the judge judges that last release.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import NDArray

from placebench.perception.object_model import ObjectModel
from placebench.perception.surface import Surface
from placebench.placing.placer import PlaceResult

if TYPE_CHECKING:
    from placebench.perception.context import StageContext
    from placebench.robot.interface import RobotInterface


@dataclass(frozen=True)
class Recovery:
    """What the recover stage did.

    Attributes:
        picked_up: Whether the gripper holds the object again (at ``carry``).
        carry: The holding arm's carrying joints, shape (7,), radians.
        as_planned: Whether the object was seen standing as planned (None: not looked at).
        message: What happened.
        moved_base: Whether the base moved (the pipeline then approaches the surface again).
    """

    picked_up: bool
    carry: NDArray[np.float64]
    as_planned: bool | None = None
    message: str = ""
    moved_base: bool = False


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
