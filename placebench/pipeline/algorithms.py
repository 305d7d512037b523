"""Which implementation each plug-in point uses: ``--algo stage=name``.

The plug-in points are the design's stages 1-5 plus two sub-points of ``place``: ``site`` (where
on the surface) and ``planner`` (the arm's motion planner). The registries are in
:mod:`placebench.pipeline.catalog`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields, replace

from placebench.exceptions import InvalidChoiceError, PlacebenchError
from placebench.pipeline.catalog import REGISTRIES, SUB_POINTS
from placebench.plugins import PluginError

#: What a row records for a sub-choice the chosen plug-in does not take.
NOT_USED = "-"


class AlgorithmSpecError(PlacebenchError):
    """A malformed ``stage=name`` selection."""


@dataclass(frozen=True)
class Algorithms:
    """The implementation chosen for every plug-in point (the thesis's by default).

    Attributes:
        model_object: Module 1.
        stable_pose: Module 2.
        regrasp: Between Modules 2 and 3: keep the grip (the thesis) or change it.
        find_surface: Module 3.
        approach: Module 4.
        place: Module 5.
        site: Module 5's site selection.
        planner: Module 5's arm planner.
        recover: After the release: leave the object (the thesis) or take it again where it
            tipped.
    """

    model_object: str = "multiview"
    stable_pose: str = "thesis"
    regrasp: str = "none"
    find_surface: str = "ransac"
    approach: str = "closest-point"
    place: str = "thesis"
    site: str = "any-reachable"
    planner: str = "rrt-connect"
    recover: str = "none"

    def as_dict(self) -> dict[str, str]:
        """``{stage: name}`` in pipeline order."""
        return dict(asdict(self))

    def validate(self) -> Algorithms:
        """Checks every name resolves to an implementation.

        Raises:
            InvalidChoiceError: Naming the stage and listing its valid names.
            PluginError: If a ``module:Class`` cannot be loaded, a plug-in's optional dependencies
                (its ``requires``) are not installed, or a sub-choice other than the
                default is made for a plug-in that does not take it (``--algo site=clearance``
                with a placer that takes no ``site``).
        """
        for stage, name in self.as_dict().items():
            REGISTRIES[stage].check_requirements(name)
        default = Algorithms()
        for point, subs in SUB_POINTS.items():
            for sub in subs:
                chosen = getattr(self, sub)
                if chosen != getattr(default, sub) and not REGISTRIES[point].takes(getattr(self, point), sub):
                    raise PluginError(
                        f"--algo {sub}={chosen} has no effect: {point} plug-in {getattr(self, point)!r} "
                        f"takes no {sub}"
                    )
        return self

    def takes(self, sub: str) -> bool:
        """Whether the chosen plug-in of the point that ``sub`` belongs to takes ``sub``."""
        point = next(p for p, subs in SUB_POINTS.items() if sub in subs)
        return REGISTRIES[point].takes(getattr(self, point), sub)

    def recorded(self) -> dict[str, str]:
        """``{stage: name}`` as the trial's row records it.

        A sub-choice the chosen plug-in does not take is ``"-"`` (it was not used), never the
        default it would have had.
        """
        names = self.as_dict()
        for subs in SUB_POINTS.values():
            for sub in subs:
                if not self.takes(sub):
                    names[sub] = NOT_USED
        return names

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
