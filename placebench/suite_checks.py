"""The ranges a suite's values must lie in: what the scene generator and the robot can honour.

Layer: beside :mod:`placebench.config`, which calls :func:`validate` on every suite it reads (the
file, then each ``--set`` override). A value outside its range is a :class:`ConfigError` naming
the file, the key, the value and the valid range, raised before the first trial, never an
exception deep inside a trial or a scene that silently differs from what was asked for. The
capacity of a floor plan (how many pieces fit in the distance and bearing ranges) needs the
furniture's sizes and is checked one layer up, by :mod:`placebench.scene.layout_capacity`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from placebench.exceptions import PlacebenchError


class ConfigError(PlacebenchError, ValueError):
    """A suite file, an override or a command-line value is malformed or out of range."""


@dataclass(frozen=True)
class Limits:
    """Closed interval ``[low, high]`` a value (or both ends of a range) must lie in.

    Attributes:
        low: Smallest value.
        high: Largest value.
        unit: Unit shown in messages.
        why: What the bounds come from, shown in messages.
    """

    low: float
    high: float
    unit: str = ""
    why: str = ""

    def describe(self) -> str:
        """``[low, high] unit (why)``."""
        unit = f" {self.unit}" if self.unit else ""
        return f"[{_number(self.low)}, {_number(self.high)}]{unit}" + (f" ({self.why})" if self.why else "")


def _number(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:.4g}"


#: Trials of one run.
TRIALS = Limits(1, 10**7)
#: Master seeds (NumPy's SeedSequence takes any non-negative integer; TOML stores 64 bits).
SEED = Limits(0, 2**63 - 1)
#: Placement surfaces, and non-surfaces, per trial.
PIECES = Limits(0, 8, "", "pieces of furniture in one room")
#: Distance of a piece's centre from the robot, metres: the Kinect's normal range ends at 4 m.
DISTANCE = Limits(0.5, 4.0, "m", "the head Kinect sees 0.8-4 m")
#: Bearing of a piece from the robot's heading, radians.
BEARING = Limits(-math.pi - 1e-6, math.pi + 1e-6, "rad", "a full turn")
#: Table top heights, metres: the PR2 reaches tops from 0.3 m to about 1.1 m (torso up).
TABLE_HEIGHT = Limits(0.3, 1.1, "m", "what the PR2's arms reach")
#: Table top side lengths, metres (the depth is capped at 1.0 m by the generator).
TABLE_SIZE = Limits(0.3, 2.0, "m", "tables the room holds")
#: Uniform random scale of held objects.
OBJECT_SCALE = Limits(0.1, 2.0, "", "objects the 9 cm gripper can still hold")
#: Clutter objects per surface.
CLUTTER_LEVEL = Limits(0, 30, "objects", "more do not fit on a table")
#: Probability of a trial without a placement surface.
PROBABILITY = Limits(0.0, 1.0)


def _check_value(value: float, limits: Limits, label: str, where: str) -> None:
    if not limits.low <= value <= limits.high:
        raise ConfigError(f"{where}: {label} = {value!r} is out of range; valid: {limits.describe()}")


def _check_range(r: Sequence[float], limits: Limits, label: str, where: str) -> None:
    valid = f"[min, max] with min <= max, both in {limits.describe()}"
    if len(r) != 2:
        raise ConfigError(f"{where}: {label} must be two numbers {valid}, got {list(r)}")
    if r[0] > r[1] or not all(limits.low <= v <= limits.high for v in r):
        raise ConfigError(f"{where}: {label} = {list(r)} is not valid; expected {valid}")


def validate(cfg: Any, where: str) -> None:
    """Checks every value of a suite against its range and the combinations that must agree.

    Args:
        cfg: The suite (a :class:`placebench.config.SuiteConfig`; this module sits below it).
        where: The file (and overrides) it came from, for messages.

    Raises:
        ConfigError: Naming ``where``, the key, the value and what is valid.
    """
    _check_value(cfg.trials, TRIALS, "trials", where)
    _check_value(cfg.seed, SEED, "seed", where)
    s = cfg.surfaces
    _check_range(s.count, PIECES, "surfaces.count", where)
    _check_range(s.non_surface_count, PIECES, "surfaces.non_surface_count", where)
    _check_range(s.distance, DISTANCE, "surfaces.distance", where)
    _check_range(s.bearing, BEARING, "surfaces.bearing", where)
    _check_range(s.table_height, TABLE_HEIGHT, "surfaces.table_height", where)
    _check_range(s.table_size, TABLE_SIZE, "surfaces.table_size", where)
    _check_range(cfg.objects.scale, OBJECT_SCALE, "objects.scale", where)
    _check_value(s.none_probability, PROBABILITY, "surfaces.none_probability", where)
    if s.count[1] > 0 and not s.kinds:
        raise ConfigError(f"{where}: surfaces.kinds is empty but surfaces.count = {list(s.count)} > 0")
    if s.non_surface_count[1] > 0 and not s.non_surfaces:
        raise ConfigError(
            f"{where}: surfaces.non_surfaces is empty but surfaces.non_surface_count = "
            f"{list(s.non_surface_count)} > 0"
        )
    if not cfg.clutter.levels:
        raise ConfigError(f"{where}: clutter.levels must be a non-empty list of counts, e.g. [0, 4]")
    for level in cfg.clutter.levels:
        _check_value(level, CLUTTER_LEVEL, "a clutter.levels entry", where)
    if cfg.clutter.set.value not in ("simple", "complex", "all"):
        raise ConfigError(
            f"{where}: clutter.set = {cfg.clutter.set.value!r} is not valid; clutter is drawn from the "
            "named set: simple, complex or all"
        )
    if cfg.objects.set.value == "named" and not cfg.objects.names:
        raise ConfigError(f"{where}: objects.set = 'named' needs objects.names")
    if cfg.objects.names and cfg.objects.set.value != "named":
        raise ConfigError(
            f"{where}: objects.names is set but objects.set = {cfg.objects.set.value!r}; "
            "set objects.set = 'named' to use the names"
        )
    if cfg.objects.set.value == "directory" and not cfg.objects.directory:
        raise ConfigError(f"{where}: objects.set = 'directory' needs objects.directory (or --objects)")
    if not cfg.robot.sides or len(set(cfg.robot.sides)) != len(cfg.robot.sides):
        raise ConfigError(
            f"{where}: robot.sides must be a non-empty subset of ['left', 'right'] without repeats"
        )
