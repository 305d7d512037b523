"""The plug-in point ``regrasp``: change the grip on the modelled object before placing it.

It runs after the stable pose (Module 2) and before the surface search (Module 3). The thesis
keeps the grasp it was given (``none``); a better robot program may hand the object to the other
gripper where the grasp covers the face the object would rest on best
(:class:`~placebench.placing.handover.HandOver`). Where the grip changes, the pipeline models the
object again in the new gripper and computes its stable poses there.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from placebench.perception.object_model import ObjectModel
from placebench.robot.interface import RobotInterface
from placebench.robot.names import Side
from placebench.stable_pose.gripper_model import GripperModel
from placebench.stable_pose.stable_pose import StablePose

#: The stable-pose plug-in on the modelled object, for a given gripper (the pipeline's).
Ranking = Callable[[GripperModel], list[StablePose]]


@dataclass(frozen=True)
class Regrasp:
    """What the regrasp stage did.

    Attributes:
        side: The gripper holding the object now.
        carry: The joint positions that arm carries the object at, shape (7,), radians.
        handed_over: Whether the object changed grippers.
        message: Why it changed grippers or not.
    """

    side: Side
    carry: NDArray[np.float64]
    handed_over: bool = False
    message: str = ""


class Regrasper(abc.ABC):
    """Plug-in point ``regrasp``: keep the grip, or change it, before the surface search."""

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def run(
        self,
        robot: RobotInterface,
        side: Side,
        carry: NDArray[np.float64],
        model: ObjectModel,
        poses: Sequence[StablePose],
        rank: Ranking,
        rng: np.random.Generator,
    ) -> Regrasp:
        """Keeps or changes the grip on the object held by ``side``.

        Args:
            robot: The robot.
            side: The holding gripper.
            carry: The holding arm's carrying joints, shape (7,), radians.
            model: The modelled object (``side``'s tool frame).
            poses: Module 2's ranked poses for the current grip.
            rank: Module 2's plug-in on ``model`` for any gripper
                (``GripperModel.none()``: the poses the object itself offers).
            rng: The stage's generator.

        Returns:
            The holding side and its carrying joints afterwards.

        Raises:
            ObjectDroppedError: If the object was lost while changing grippers.
        """


class KeepGrasp(Regrasper):
    """The thesis's program: the grasp it was given is the one it places with."""

    name = "none"

    def run(
        self,
        robot: RobotInterface,
        side: Side,
        carry: NDArray[np.float64],
        model: ObjectModel,
        poses: Sequence[StablePose],
        rank: Ranking,
        rng: np.random.Generator,
    ) -> Regrasp:
        """Keeps the grasp; nothing moves and nothing is drawn."""
        return Regrasp(side, carry, False, "the grasp is kept")
