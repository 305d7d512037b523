"""Object definitions: the TOML files of objects/ and user mesh sidecars, read into dataclasses.

A named object (``objects/NAME.toml``)::

    name = "mug"
    generator = "mug"          # a generator of placebench.scene.generators
    class = "complex"          # "simple" (box, cylinder) or "complex"
    density = 1030.0           # kg/m^3 (or give `mass` in kg instead)
    reference_mass = 0.118     # kg, the YCB figure the test compares against
    friction = 0.9
    com_offset = [0, 0, 0]     # m, optional: centre-of-mass shift for non-uniform density
    [params]                   # the generator's shape parameters, metres
    radius = 0.04
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

from placebench.choices import parse_choice
from placebench.exceptions import InvalidChoiceError, PlacebenchError
from placebench.scene.generators import generator

#: Environment variable overriding where the named object definitions live.
OBJECTS_DIR_ENV = "PLACEBENCH_OBJECTS_DIR"


class ObjectClass(Enum):
    """The thesis's object classes: boxes and cylinders are simple, everything else complex."""

    SIMPLE = "simple"
    COMPLEX = "complex"

    @staticmethod
    def parse(value: str | ObjectClass) -> ObjectClass:
        """Parses ``"simple"`` or ``"complex"``.

        Raises:
            InvalidChoiceError: For any other value.
        """
        return parse_choice(ObjectClass, value, "object class")


class ObjectDefinitionError(PlacebenchError, ValueError):
    """An object definition file is malformed."""


@dataclass(frozen=True)
class ObjectDefinition:
    """Everything needed to build one object.

    Attributes:
        name: Unique object name.
        object_class: Simple or complex.
        generator: Generator name (for generated objects), or None for a user mesh.
        params: Shape parameters of the generator, metres.
        mesh_path: Path of a user mesh file (.obj/.stl/.ply), or None.
        scale: Uniform scale applied to a user mesh (e.g. 0.001 for millimetres).
        density: Density in kg/m^3 (used when ``mass`` is None).
        mass: Mass in kg, overriding density.
        reference_mass: The published mass the generated object should match, kg, if any.
        friction: Sliding friction coefficient.
        com_offset: Shift of the centre of mass from the uniform-density centroid, metres.
        source: File the definition was read from, for messages.
    """

    name: str
    object_class: ObjectClass
    generator: str | None = None
    params: Mapping[str, float] = field(default_factory=dict)
    mesh_path: Path | None = None
    scale: float = 1.0
    density: float = 500.0
    mass: float | None = None
    reference_mass: float | None = None
    friction: float = 0.8
    com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str = ""


_KEYS = {
    "name",
    "generator",
    "class",
    "density",
    "mass",
    "reference_mass",
    "friction",
    "com_offset",
    "params",
    "scale",
    "mesh",
    "provenance",
}


def parse_definition(data: Mapping[str, Any], source: str, base_dir: Path | None = None) -> ObjectDefinition:
    """Validates a parsed TOML table into an :class:`ObjectDefinition`.

    Args:
        data: The TOML table.
        source: Where it came from (file name), for error messages.
        base_dir: Directory relative mesh paths are resolved against.

    Raises:
        ObjectDefinitionError: With the file and the problem.
    """
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ObjectDefinitionError(
            f"{source}: unknown key(s) {unknown}; valid keys: {', '.join(sorted(_KEYS))}"
        )

    def number(key: str, default: float | None, positive: bool = True) -> float | None:
        value = data.get(key, default)
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ObjectDefinitionError(f"{source}: {key} must be a number, got {value!r}")
        if positive and value <= 0:
            raise ObjectDefinitionError(f"{source}: {key} must be > 0, got {value!r}")
        return float(value)

    name = data.get("name")
    if not isinstance(name, str) or not name or not name.replace("_", "").replace("-", "").isalnum():
        raise ObjectDefinitionError(f"{source}: name must be a non-empty identifier, got {name!r}")
    try:
        object_class = ObjectClass.parse(data.get("class", "complex"))
    except InvalidChoiceError as exc:
        raise ObjectDefinitionError(f"{source}: {exc}") from None
    gen = data.get("generator")
    mesh = data.get("mesh")
    if (gen is None) == (mesh is None):
        raise ObjectDefinitionError(f"{source}: give exactly one of 'generator' or 'mesh'")
    if not isinstance(data.get("provenance", {}), Mapping):
        raise ObjectDefinitionError(f"{source}: [provenance] must be a table")
    params = data.get("params", {})
    if not isinstance(params, Mapping):
        raise ObjectDefinitionError(f"{source}: [params] must be a table")
    if gen is not None:
        try:
            generator(str(gen)).params(params)
        except PlacebenchError as exc:
            raise ObjectDefinitionError(f"{source}: {exc}") from None
    com = data.get("com_offset", (0.0, 0.0, 0.0))
    if not (
        isinstance(com, list | tuple)
        and len(com) == 3
        and all(isinstance(c, int | float) and math.isfinite(c) for c in com)
    ):
        raise ObjectDefinitionError(f"{source}: com_offset must be three numbers, got {com!r}")
    mesh_path = None
    if mesh is not None:
        mesh_path = Path(str(mesh))
        if not mesh_path.is_absolute() and base_dir is not None:
            mesh_path = base_dir / mesh_path
    return ObjectDefinition(
        name=name,
        object_class=object_class,
        generator=None if gen is None else str(gen),
        params={k: float(v) for k, v in params.items()},
        mesh_path=mesh_path,
        scale=number("scale", 1.0) or 1.0,
        density=number("density", 500.0) or 500.0,
        mass=number("mass", None),
        reference_mass=number("reference_mass", None),
        friction=number("friction", 0.8) or 0.8,
        com_offset=(float(com[0]), float(com[1]), float(com[2])),
        source=source,
    )


def load_definition(path: Path) -> ObjectDefinition:
    """Reads one object TOML file.

    Raises:
        ObjectDefinitionError: If the file is not valid TOML or not a valid definition.
    """
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ObjectDefinitionError(f"{path}: malformed TOML: {exc}") from None
    return parse_definition(data, str(path), path.parent)


def objects_dir() -> Path:
    """The directory of the named object set (``objects/`` of the checkout)."""
    env = os.environ.get(OBJECTS_DIR_ENV)
    return Path(env) if env else Path(__file__).resolve().parents[2] / "objects"


def named_objects() -> dict[str, ObjectDefinition]:
    """Every named object definition of ``objects/*.toml``, by name (sorted).

    Raises:
        ObjectDefinitionError: If a file is malformed or two files share a name.
    """
    return _definitions(objects_dir())


def real_objects() -> dict[str, ObjectDefinition]:
    """The ``real`` set: scanned household objects of ``objects/real/*.toml``, by name (sorted).

    Built by ``scripts/build_real_set.py`` from LIBERO's MIT-licensed scans.

    Raises:
        ObjectDefinitionError: If a file is malformed or two files share a name.
    """
    return _definitions(objects_dir() / "real")


def _definitions(directory: Path) -> dict[str, ObjectDefinition]:
    found: dict[str, ObjectDefinition] = {}
    for path in sorted(directory.glob("*.toml")):
        definition = load_definition(path)
        if definition.name in found:
            raise ObjectDefinitionError(f"{path}: duplicate object name {definition.name!r}")
        found[definition.name] = definition
    return found


def named_object(name: str) -> ObjectDefinition:
    """One object of the named set, of the real set, or a procedural one (``procedural-SEED``).

    Raises:
        InvalidChoiceError: If there is no such object.
    """
    library = named_objects()
    if name in library:
        return library[name]
    real = real_objects()
    if name in real:
        return real[name]
    from placebench.scene.procedural_set import procedural_definition, seed_of  # it builds on this module

    seed = seed_of(name)
    if seed is None:
        raise InvalidChoiceError("object", name, [*sorted(library), *sorted(real), "procedural-SEED"])
    return procedural_definition(seed)
