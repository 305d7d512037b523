"""Suite configuration: ``tasks/NAME.toml`` read into typed, frozen dataclasses.

Layer: above the robot (it names the robot's grasp modes and sides), below the scene.

Unknown keys and bad values are errors that name the file, the key and what is valid.
``key=value`` overrides (``surfaces.count=[1, 2]``, ``trials=10``) are applied before validation.
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from enum import Enum
from pathlib import Path
from typing import Any

from placebench.exceptions import InvalidChoiceError
from placebench.robot.depth_render import DepthBackend
from placebench.robot.grasp import GraspMode
from placebench.robot.names import Side
from placebench.suite_checks import ConfigError, validate

#: Environment variable overriding where suite files live.
TASKS_DIR_ENV = "PLACEBENCH_TASKS_DIR"


class SurfaceKind(Enum):
    """Furniture the robot may place on."""

    TABLE = "table"
    SHELF = "shelf"
    CABINET = "cabinet"
    DRUM = "drum"


class NonSurfaceKind(Enum):
    """Furniture that looks like a candidate but must be rejected."""

    RAMP = "ramp"
    CONE = "cone"
    SIGNAGE_DRUM = "signage_drum"


class ObjectSetKind(Enum):
    """Objects a suite draws from: the named set's classes, real, every, named, directory, procedural."""

    SIMPLE = "simple"
    COMPLEX = "complex"
    ALL = "all"
    NAMED = "named"
    DIRECTORY = "directory"
    REAL = "real"
    EVERY = "every"
    PROCEDURAL = "procedural"


class SceneMode(Enum):
    """Whether trials have the robot (full placing) or only an object on a plane."""

    ROBOT = "robot"
    ROBOT_FREE = "robot_free"


Range = tuple[float, float]


@dataclass(frozen=True)
class ObjectsConfig:
    """The held objects of a suite.

    Attributes:
        set: Which set: simple, complex, all (the parametric set), real (the scans), every
            (both), named (``names``) or directory (``directory``).
        names: Object names (of either set) for ``set = "named"``.
        directory: A user directory of meshes for ``set = "directory"``.
        scale: Range of a uniform random scale applied to each object (unseen size variants).
    """

    set: ObjectSetKind = ObjectSetKind.SIMPLE
    names: tuple[str, ...] = field(default=(), metadata={"item": str})
    directory: str = ""
    scale: Range = field(default=(1.0, 1.0), metadata={"item": float})


@dataclass(frozen=True)
class SurfacesConfig:
    """The furniture of a suite.

    Attributes:
        kinds: Placement surface kinds to draw from.
        count: Range of the number of placement surfaces (inclusive).
        none_probability: Probability that a trial has no placement surface at all.
        non_surfaces: Non-surface kinds to draw from.
        non_surface_count: Range of the number of non-surfaces (inclusive).
        distance: Range of the distance from the robot to each piece's centre, metres.
        bearing: Range of the bearing of each piece from the robot's heading, radians.
        table_height: Range of table top heights, metres.
        table_size: Range of table top side lengths, metres.
    """

    kinds: tuple[SurfaceKind, ...] = field(default=(SurfaceKind.TABLE,), metadata={"item": SurfaceKind})
    count: tuple[int, int] = field(default=(1, 1), metadata={"item": int})
    none_probability: float = 0.0
    non_surfaces: tuple[NonSurfaceKind, ...] = field(default=(), metadata={"item": NonSurfaceKind})
    non_surface_count: tuple[int, int] = field(default=(0, 0), metadata={"item": int})
    distance: Range = field(default=(1.2, 1.6), metadata={"item": float})
    bearing: Range = field(default=(-0.3, 0.3), metadata={"item": float})
    table_height: Range = field(default=(0.65, 0.8), metadata={"item": float})
    table_size: Range = field(default=(0.6, 1.2), metadata={"item": float})


@dataclass(frozen=True)
class ClutterConfig:
    """Clutter on the placement surfaces.

    Attributes:
        levels: Number of clutter objects per surface; trial ``i`` uses ``levels[i % len]``.
        set: Which objects clutter is drawn from.
    """

    levels: tuple[int, ...] = field(default=(0,), metadata={"item": int})
    set: ObjectSetKind = ObjectSetKind.ALL


@dataclass(frozen=True)
class RobotConfig:
    """Robot settings.

    Attributes:
        grasp_mode: How closed grippers hold objects.
        sides: Grippers the held object may be in.
    """

    grasp_mode: GraspMode = GraspMode.PHYSICAL
    sides: tuple[Side, ...] = field(default=(Side.RIGHT, Side.LEFT), metadata={"item": Side})


@dataclass(frozen=True)
class SensorsConfig:
    """How the robot's sensors are simulated.

    Attributes:
        depth: The head Kinect's depth backend: ``auto`` (rendered where OpenGL exists, else ray
            cast), ``render`` or ``raycast``; the one that ran is in each row's ``depth_backend``.
    """

    depth: DepthBackend = DepthBackend.AUTO


@dataclass(frozen=True)
class SuiteConfig:
    """A whole suite.

    Attributes:
        name: Suite name (the file's stem).
        description: One line.
        trials: Default number of trials.
        seed: Default master seed.
        mode: With the robot, or robot-free (stable-pose suite).
        objects: The held objects.
        surfaces: The furniture.
        clutter: Clutter.
        robot: Robot settings.
        sensors: Sensor simulation settings.
    """

    name: str
    description: str = ""
    trials: int = 20
    seed: int = 0
    mode: SceneMode = SceneMode.ROBOT
    objects: ObjectsConfig = field(default_factory=ObjectsConfig)
    surfaces: SurfacesConfig = field(default_factory=SurfacesConfig)
    clutter: ClutterConfig = field(default_factory=ClutterConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)


_SECTIONS: dict[str, type] = {
    "objects": ObjectsConfig,
    "surfaces": SurfacesConfig,
    "clutter": ClutterConfig,
    "robot": RobotConfig,
    "sensors": SensorsConfig,
}


def tasks_dir() -> Path:
    """Directory of the suite files (``tasks/`` of the checkout)."""
    env = os.environ.get(TASKS_DIR_ENV)
    return Path(env) if env else Path(__file__).resolve().parents[1] / "tasks"


def suite_names() -> list[str]:
    """Names of the suites in :func:`tasks_dir`, sorted."""
    return sorted(p.stem for p in tasks_dir().glob("*.toml"))


def _enum(enum: type[Enum], value: Any, where: str) -> Enum:
    for member in enum:
        if member.value == value:
            return member
    valid = ", ".join(str(m.value) for m in enum)
    raise ConfigError(f"{where}: {value!r} is not valid; valid: {valid}")


def _scalar(kind: type, value: Any, where: str) -> Any:
    """Converts a TOML scalar to ``kind`` (an Enum class, int, float, bool or str)."""
    if isinstance(kind, type) and issubclass(kind, Enum):
        return _enum(kind, value, where)
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if not isinstance(value, str):
        raise ConfigError(f"{where}: expected a string, got {value!r}")
    return value


def _build(cls: type, table: Mapping[str, Any], where: str) -> Any:
    """Builds dataclass ``cls`` from a TOML table, checking keys and value types."""
    by_name = {f.name: f for f in fields(cls)}
    unknown = sorted(set(table) - set(by_name))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid keys: {', '.join(by_name)}")
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        f = by_name[key]
        item = f.metadata.get("item")
        if item is not None:
            if not isinstance(value, list | tuple):
                raise ConfigError(f"{where}.{key}: expected a list, got {value!r}")
            kwargs[key] = tuple(_scalar(item, v, f"{where}.{key}") for v in value)
        else:
            kwargs[key] = _scalar(type(f.default), value, f"{where}.{key}")
    return cls(**kwargs)


def parse_suite(data: Mapping[str, Any], name: str, where: str) -> SuiteConfig:
    """Builds a suite from a parsed TOML table.

    Raises:
        ConfigError: With the location and the problem.
    """
    top_keys = {"description", "trials", "seed", "mode", *_SECTIONS}
    unknown = sorted(set(data) - top_keys)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; valid keys: {', '.join(sorted(top_keys))}")
    kwargs: dict[str, Any] = {"name": name}
    defaults = SuiteConfig(name)
    for key in ("description", "trials", "seed", "mode"):
        if key in data:
            kwargs[key] = _scalar(type(getattr(defaults, key)), data[key], f"{where}: {key}")
    for key, cls in _SECTIONS.items():
        if key in data:
            if not isinstance(data[key], Mapping):
                raise ConfigError(f"{where}: [{key}] must be a table")
            kwargs[key] = _build(cls, data[key], f"{where}: [{key}]")
    cfg = SuiteConfig(**kwargs)
    validate(cfg, where)
    return cfg


def _override_value(key: str, raw: str) -> Any:
    """The value of ``key=raw``: TOML, a bare word as a string, or a list of bare words.

    The shell strips the quotes of ``--set surfaces.kinds=['cabinet']`` unless the whole argument
    is quoted; ``[cabinet]`` is read as the list of strings it was meant to be.
    """
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        pass
    if raw.startswith("[") and raw.endswith("]"):
        items = [item.strip() for item in raw[1:-1].split(",") if item.strip()]
        out: list[Any] = []
        for item in items:
            try:
                out.append(tomllib.loads(f"v = {item}")["v"])
            except tomllib.TOMLDecodeError:
                if not item.replace("_", "").replace("-", "").isalnum():
                    raise ConfigError(
                        f"override {key}={raw}: {item!r} is neither a TOML value nor a bare word; "
                        f"quote the whole argument for the shell, e.g. --set '{key}=[\"{item}\"]'"
                    ) from None
                out.append(item)
        return out
    if raw.startswith(("[", "{", '"', "'")):
        raise ConfigError(
            f"override {key}={raw} is not valid TOML; quote the whole argument for the shell, "
            f'e.g. --set \'{key}=["a", "b"]\''
        )
    return raw  # a bare string


def apply_overrides(data: dict[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """Applies ``key=value`` overrides (values in TOML syntax, dotted keys) to a TOML table.

    Raises:
        ConfigError: If an override is not ``key=value`` or its value is not valid TOML.
    """
    out: dict[str, Any] = {k: dict(v) if isinstance(v, Mapping) else v for k, v in data.items()}
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"override {item!r} must be key=value, e.g. trials=10 or clutter.levels=[0, 4]")
        key, raw = (s.strip() for s in item.split("=", 1))
        value = _override_value(key, raw)
        parts = key.split(".")
        if len(parts) > 2 or not all(parts):
            raise ConfigError(f"override key {key!r} must be KEY or SECTION.KEY")
        if len(parts) == 1:
            out[parts[0]] = value
        else:
            section = out.setdefault(parts[0], {})
            if not isinstance(section, dict):
                raise ConfigError(f"override {key!r}: {parts[0]} is not a section")
            section[parts[1]] = value
    return out


def load_suite(name: str, overrides: Sequence[str] = ()) -> SuiteConfig:
    """Loads ``tasks/NAME.toml`` with overrides.

    Raises:
        InvalidChoiceError: If there is no such suite.
        ConfigError: If the file or an override is malformed.
    """
    if not name or "/" in name or "\\" in name or name.startswith(".") or name.endswith(".toml"):
        raise ConfigError(
            f"--suite takes a suite name from {tasks_dir()} (one of {', '.join(suite_names())}), "
            f"got {name!r}; for a suite file elsewhere use --suite-file PATH"
        )
    path = tasks_dir() / f"{name}.toml"
    if not path.is_file():
        raise InvalidChoiceError("suite", name, suite_names())
    return load_suite_file(path, overrides)


def load_suite_file(path: Path, overrides: Sequence[str] = ()) -> SuiteConfig:
    """Loads a suite from any TOML file (its stem is the suite name).

    Raises:
        ConfigError: If the file cannot be read, is not TOML, or holds a bad value (with
            ``--set`` named when an override is involved).
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such suite file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read the suite file: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: malformed TOML: {exc}") from None
    where = str(path) + (f" with --set {' '.join(overrides)}" if overrides else "")
    if not path.stem or not path.stem.replace("_", "").replace("-", "").isalnum():
        raise ConfigError(f"{path}: a suite's file name must be a plain name (letters, digits, - and _)")
    return parse_suite(apply_overrides(data, overrides), path.stem, where)


def _toml_value(value: Any) -> str:
    if isinstance(value, Enum):
        return json.dumps(value.value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if math.isfinite(float(value)) else ("inf" if value > 0 else "-inf")
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ConfigError(f"cannot write {value!r} as TOML")


def suite_to_toml(cfg: SuiteConfig) -> str:
    """The fully resolved suite as TOML (``load_suite_file`` reads it back to an equal suite)."""
    lines = [f"# suite {cfg.name}, fully resolved"]
    for key in ("description", "trials", "seed", "mode"):
        lines.append(f"{key} = {_toml_value(getattr(cfg, key))}")
    for section in _SECTIONS:
        lines.append(f"\n[{section}]")
        value = getattr(cfg, section)
        for f in fields(value):
            lines.append(f"{f.name} = {_toml_value(getattr(value, f.name))}")
    return "\n".join(lines) + "\n"
