"""A generated trial scene and its ground truth (the judge's; never a stage's)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import numpy as np
from numpy.typing import NDArray

from placebench.config import SuiteConfig
from placebench.exceptions import PlacebenchError
from placebench.geometry.pose import Pose
from placebench.robot.names import Side
from placebench.scene.furniture import Furniture, PlacementSurface
from placebench.scene.object_definition import ObjectClass, ObjectDefinition
from placebench.scene.physical_object import PhysicalObject
from placebench.seeding import trial_seed

#: Body name of the held object.
HELD_BODY = "held_object"
#: Name of the keyframe every trial starts from.
START_KEYFRAME = "start"
#: Seconds of settling allowed during generation.
SETTLE_TIMEOUT = 3.0


def write_start(start: mujoco.MjsKey, model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Writes ``data``'s state as the start keyframe, into the spec's ``start`` and into ``model``.

    ``model`` is the spec compiled with ``start`` already in it: writing the state into both
    gives the model that compiling the spec again would, byte for byte, one compile less
    (30-50 ms of a clutter scene).
    """
    start.qpos, start.ctrl = data.qpos.tolist(), data.ctrl.tolist()
    key = model.key(START_KEYFRAME).id
    model.key_qpos[key], model.key_ctrl[key] = data.qpos, data.ctrl


class SceneGenerationError(PlacebenchError):
    """A trial scene could not be generated (e.g. no grasp or no layout found)."""


@dataclass(frozen=True)
class ClutterItem:
    """One clutter object (ground truth).

    Attributes:
        body: Body name.
        object_name: Library object name.
        surface: Body name of the surface it rests on.
        position: Initial (settled) world position, shape (3,).
        quaternion: Initial (settled) world orientation, shape (4,).
    """

    body: str
    object_name: str
    surface: str
    position: NDArray[np.float64]
    quaternion: NDArray[np.float64]


@dataclass(frozen=True)
class SceneTruth:
    """Everything about a trial scene that only the judge and ``oracle`` stages may know.

    Attributes:
        suite: Suite name.
        trial: Trial index.
        master_seed: Master seed of the run.
        seed: The trial's derived seed.
        held_object: Library name of the held object ("" for none).
        object_class: Its class.
        side: Gripper holding it.
        grasp: The object's pose in the tool frame at generation.
        scale: Uniform scale applied to the held object.
        surfaces: Placement surfaces.
        non_surfaces: Names of the non-surface furniture bodies.
        furniture: Every piece of furniture.
        clutter: Clutter objects.
        clutter_level: Requested clutter objects per surface.
        clutter_coverage: Fraction of the most crowded surface's top the clutter covers.
    """

    suite: str
    trial: int
    master_seed: int
    seed: int
    held_object: str
    object_class: ObjectClass | None
    side: Side | None
    grasp: Pose | None
    scale: float
    surfaces: tuple[PlacementSurface, ...]
    non_surfaces: tuple[str, ...]
    furniture: tuple[Furniture, ...]
    clutter: tuple[ClutterItem, ...] = field(default=())
    clutter_level: int = 0
    clutter_coverage: float = 0.0


@dataclass(frozen=True)
class TrialScene:
    """A generated trial scene.

    Attributes:
        spec: The spec the model was compiled from (with the ``start`` keyframe); not changed
            after generation.
        model: The compiled model.
        truth: Ground truth for the judge.
        held: The held object's physical model (None in robot-free suites without one).
    """

    spec: mujoco.MjSpec = field(repr=False)
    model: mujoco.MjModel
    truth: SceneTruth
    held: PhysicalObject | None

    @cached_property
    def xml(self) -> str:
        """The scene's MJCF, with the ``start`` keyframe (deterministic text).

        Written on first use only: a trial never needs it (``placebench scene`` and the tests
        do), and writing it costs about 60 ms of a robot trial's 2-3 s.
        """
        return str(self.spec.to_xml())


def scene_truth(
    cfg: SuiteConfig, trial: int, seed0: int, definition: ObjectDefinition, scale: float, **rest: object
) -> SceneTruth:
    """The scene truth with the fields every suite mode shares filled in."""
    return SceneTruth(
        suite=cfg.name,
        trial=trial,
        master_seed=seed0,
        seed=trial_seed(seed0, cfg.name, trial),
        held_object=definition.name,
        object_class=definition.object_class,
        scale=scale,
        **rest,  # type: ignore[arg-type]
    )
