"""Which implementation each plug-in point uses: ``--algo stage=name``.

The plug-in points are the design's stages 1-5 plus two sub-points of ``place``: ``site`` (where
on the surface) and ``planner`` (the arm's motion planner). Importing this module registers every
built-in.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from placebench.exceptions import InvalidChoiceError, PlacebenchError
from placebench.motion.approach import APPROACH
from placebench.motion.rrt import PLANNER
from placebench.perception.multiview import MODEL_OBJECT
from placebench.perception.surface import FIND_SURFACE
from placebench.perception.surface_freespace import RansacFreespaceFinder  # noqa: F401 (registers)
from placebench.pipeline.registry import Registry
from placebench.placing import PLACE, SITE
from placebench.stable_pose import STABLE_POSE

#: The registry of every plug-in point, in pipeline order.
REGISTRIES: dict[str, Registry[Any]] = {
    "model_object": MODEL_OBJECT,
    "stable_pose": STABLE_POSE,
    "find_surface": FIND_SURFACE,
    "approach": APPROACH,
    "place": PLACE,
    "site": SITE,
    "planner": PLANNER,
}


class AlgorithmSpecError(PlacebenchError):
    """A malformed ``stage=name`` selection."""


@dataclass(frozen=True)
class Algorithms:
    """The implementation chosen for every plug-in point (the thesis's by default).

    Attributes:
        model_object: Module 1.
        stable_pose: Module 2.
        find_surface: Module 3.
        approach: Module 4.
        place: Module 5.
        site: Module 5's site selection.
        planner: Module 5's arm planner.
    """

    model_object: str = "multiview"
    stable_pose: str = "thesis"
    find_surface: str = "ransac"
    approach: str = "closest-point"
    place: str = "thesis"
    site: str = "any-reachable"
    planner: str = "rrt-connect"

    def as_dict(self) -> dict[str, str]:
        """``{stage: name}`` in pipeline order."""
        return dict(asdict(self))

    def validate(self) -> Algorithms:
        """Checks every name resolves to an implementation.

        Raises:
            InvalidChoiceError: Naming the stage and listing its valid names.
            PluginError: If a ``module:Class`` cannot be loaded.
        """
        for stage, name in self.as_dict().items():
            REGISTRIES[stage].get(name)
        return self

    def with_choices(self, choices: Iterable[str]) -> Algorithms:
        """These algorithms with ``stage=name`` choices applied (each stage once).

        Raises:
            AlgorithmSpecError: If a choice is not ``stage=name``.
            InvalidChoiceError: If the stage or the name is unknown.
        """
        changes: dict[str, str] = {}
        for choice in choices:
            stage, name = parse_choice(choice)
            changes[stage] = name
        return replace(self, **changes).validate()


def parse_choice(choice: str) -> tuple[str, str]:
    """Splits ``stage=name`` and checks the stage (not yet the name).

    Raises:
        AlgorithmSpecError: If it is not ``stage=name``.
        InvalidChoiceError: If the stage is unknown.
    """
    stage, sep, name = choice.partition("=")
    stage, name = stage.strip().replace("-", "_"), name.strip()
    if not sep or not stage or not name:
        raise AlgorithmSpecError(
            f"--algo {choice!r} must be stage=name, e.g. stable_pose=thesis; stages: "
            + ", ".join(f.name for f in fields(Algorithms))
        )
    if stage not in REGISTRIES:
        raise InvalidChoiceError("stage", stage, list(REGISTRIES))
    return stage, name
