"""Which objects a suite draws from: the named set by class, the real set, names, or a user directory."""

from __future__ import annotations

from placebench.config import ObjectSetKind, SuiteConfig
from placebench.scene.object_definition import (
    ObjectClass,
    ObjectDefinition,
    named_object,
    named_objects,
    real_objects,
)


def object_pool(
    kind: ObjectSetKind, names: tuple[str, ...] = (), directory: str = ""
) -> list[ObjectDefinition]:
    """The object definitions of a set, in a fixed (sorted) order.

    Raises:
        InvalidChoiceError: If a named object does not exist.
        UserObjectError: If a user directory holds a broken mesh.
    """
    if kind is ObjectSetKind.DIRECTORY:
        from placebench.scene.user_objects import UserObjectError, directory_definitions

        definitions, problems = directory_definitions(directory)  # meshes checked before the run
        if problems:
            raise UserObjectError("; ".join(problems))
        return definitions
    if kind is ObjectSetKind.REAL:
        return list(real_objects().values())
    library = named_objects()
    if kind is ObjectSetKind.EVERY:
        return list(library.values()) + list(real_objects().values())
    if kind is ObjectSetKind.PROCEDURAL:
        return []  # drawn per trial (scene_builder), nothing to list or prepare
    if kind is ObjectSetKind.NAMED:
        return [named_object(n) for n in names]
    if kind is ObjectSetKind.ALL:
        return list(library.values())
    wanted = ObjectClass.SIMPLE if kind is ObjectSetKind.SIMPLE else ObjectClass.COMPLEX
    return [d for d in library.values() if d.object_class is wanted]


def held_pool(cfg: SuiteConfig, objects_dir: str | None = None) -> list[ObjectDefinition]:
    """The objects a suite's trials hold: a user directory (``--objects DIR``) or the suite's set.

    Raises:
        InvalidChoiceError: If a named object does not exist.
        UserObjectError: If a user directory holds a broken mesh.
    """
    if objects_dir:
        return object_pool(ObjectSetKind.DIRECTORY, directory=objects_dir)
    return object_pool(cfg.objects.set, cfg.objects.names, cfg.objects.directory)
